#include "solve/spike_filter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "util/median.hpp"
#include "model/virtual_keypoints.hpp"

namespace kinefit::internal {

namespace {

// The median over frames of the largest distance between two present keypoints of a frame.
double bodySize(const KeypointSequence& keypoints) {
  std::vector<double> sizes;
  for (int f = 0; f < keypoints.frames; ++f) {
    double largest = 0;
    for (int a = 0; a < keypoints.keypoints; ++a) {
      if (!keypoints.present(f, a)) continue;
      for (int b = a + 1; b < keypoints.keypoints; ++b) {
        if (keypoints.present(f, b)) largest = std::max(largest, (keypoints.point(f, a) - keypoints.point(f, b)).norm());
      }
    }
    if (largest > 0) sizes.push_back(largest);
  }
  return upperMedian(sizes);
}

}  // namespace

std::vector<Spike> findSingleFrameSpikes(const KeypointSequence& keypoints, const SpikeOptions& options,
                                         int tracks) {
  std::vector<Spike> spikes;
  if (keypoints.frames < 3) return spikes;
  const int searched = tracks < 0 ? keypoints.keypoints : std::min(tracks, keypoints.keypoints);
  const double floor = options.min_body_fraction * bodySize(keypoints);
  const double unjudged = std::numeric_limits<double>::quiet_NaN();
  std::vector<Eigen::Vector3d> off_track(keypoints.frames);
  std::vector<double> judged;
  for (int k = 0; k < searched; ++k) {
    judged.clear();
    for (int f = 0; f < keypoints.frames; ++f) {
      off_track[f].setConstant(unjudged);
      if (f == 0 || f + 1 == keypoints.frames) continue;
      if (!keypoints.present(f - 1, k) || !keypoints.present(f, k) || !keypoints.present(f + 1, k)) continue;
      off_track[f] = keypoints.point(f, k) - 0.5 * (keypoints.point(f - 1, k) + keypoints.point(f + 1, k));
      judged.push_back(off_track[f].norm());
    }
    const double threshold = std::max(floor, options.scale_multiple * 1.4826 * upperMedian(judged));
    for (int f = 2; f + 2 < keypoints.frames; ++f) {
      const Eigen::Vector3d& e = off_track[f];
      const double size = e.norm();
      if (!(size > threshold)) continue;  // also skips unjudged frames
      // Both neighbours must be judged and must show the leap's own echo, -e/2: a kink of the
      // track (a limb snapping straight and moving on) stands out in one frame too, with
      // neighbours near zero, and a step gives +-D/2 in the two frames around it.
      bool echoed = true;
      for (int n : {f - 1, f + 1}) {
        echoed = echoed && (off_track[n] + 0.5 * e).norm() <= options.echo_tolerance * size;
      }
      if (echoed) spikes.push_back({f, k, size});
    }
  }
  std::sort(spikes.begin(), spikes.end(), [](const Spike& a, const Spike& b) {
    return a.frame != b.frame ? a.frame < b.frame : a.keypoint < b.keypoint;
  });
  return spikes;
}

void dropSpikes(const std::vector<Spike>& spikes, KeypointSequence* keypoints) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const Spike& spike : spikes) {
    keypoints->point(spike.frame, spike.keypoint).setConstant(nan);
    if (!keypoints->confidence.empty()) {
      keypoints->confidence[static_cast<size_t>(spike.frame) * keypoints->keypoints + spike.keypoint] = 0;
    }
  }
}

KeypointSequence withoutSpikes(const Layout& layout, const KeypointSequence& keypoints,
                               const std::vector<Spike>& spikes) {
  KeypointSequence cleaned = keypoints;
  dropSpikes(spikes, &cleaned);
  if (static_cast<int>(layout.keypoints.size()) > layout.input_keypoints) {
    dropVirtualKeypoints(layout, cleaned);
    addVirtualKeypoints(layout, cleaned);
  }
  return cleaned;
}

}  // namespace kinefit::internal
