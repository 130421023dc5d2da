#include "model/virtual_keypoints.hpp"

#include <algorithm>
#include <limits>
#include <string>

#include "kinefit/error.hpp"

namespace kinefit::internal {
namespace {

void requireKeypointCount(const Layout& layout, const KeypointSequence& sequence, int expected) {
  const size_t values = static_cast<size_t>(sequence.frames) * sequence.keypoints * 3;
  if (sequence.keypoints != expected || sequence.xyz.size() != values) {
    throw Error(sequence.source + ": holds " + std::to_string(sequence.keypoints) +
                " keypoints per frame; layout '" + layout.name + "' expects " + std::to_string(expected) + " (" +
                std::to_string(layout.input_keypoints) + " read from files, " +
                std::to_string(layout.virtual_keypoints.size()) + " virtual)");
  }
  if (!sequence.confidence.empty() &&
      sequence.confidence.size() != static_cast<size_t>(sequence.frames) * sequence.keypoints) {
    throw Error(sequence.source + ": holds " + std::to_string(sequence.confidence.size()) +
                " confidences; expected frames x keypoints = " +
                std::to_string(static_cast<size_t>(sequence.frames) * sequence.keypoints));
  }
}

// Copies keypoints [0, keep) of every frame into a sequence with `total` keypoints per frame;
// the rest start missing, with confidence 0.
void resizeKeypoints(KeypointSequence& sequence, int keep, int total) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const size_t frames = static_cast<size_t>(sequence.frames);
  std::vector<double> xyz(frames * total * 3, nan);
  std::vector<double> confidence(sequence.confidence.empty() ? 0 : frames * total, 0.0);
  for (size_t f = 0; f < frames; ++f) {
    std::copy_n(&sequence.xyz[f * sequence.keypoints * 3], keep * 3, &xyz[f * total * 3]);
    if (!confidence.empty())
      std::copy_n(&sequence.confidence[f * sequence.keypoints], keep, &confidence[f * total]);
  }
  sequence.xyz = std::move(xyz);
  sequence.confidence = std::move(confidence);
  sequence.keypoints = total;
}

}  // namespace

void addVirtualKeypoints(const Layout& layout, KeypointSequence& sequence) {
  requireKeypointCount(layout, sequence, layout.input_keypoints);
  if (layout.virtual_keypoints.empty()) return;
  const int total = static_cast<int>(layout.keypoints.size());
  resizeKeypoints(sequence, layout.input_keypoints, total);
  const bool has_confidence = !sequence.confidence.empty();
  // Declaration order is dependency order: a virtual keypoint's sources come before it.
  for (int f = 0; f < sequence.frames; ++f) {
    for (const VirtualKeypoint& v : layout.virtual_keypoints) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      double confidence = std::numeric_limits<double>::infinity();
      bool present = true;
      for (size_t i = 0; i < v.sources.size() && present; ++i) {
        present = sequence.present(f, v.sources[i]);
        sum += v.weights[i] * sequence.point(f, v.sources[i]);
        if (has_confidence)
          confidence = std::min(confidence, sequence.confidence[static_cast<size_t>(f) * total + v.sources[i]]);
      }
      if (!present) continue;  // stays NaN, confidence 0
      sequence.point(f, v.keypoint) = sum;
      if (has_confidence) sequence.confidence[static_cast<size_t>(f) * total + v.keypoint] = confidence;
    }
  }
}

void dropVirtualKeypoints(const Layout& layout, KeypointSequence& sequence) {
  requireKeypointCount(layout, sequence, static_cast<int>(layout.keypoints.size()));
  if (layout.virtual_keypoints.empty()) return;
  resizeKeypoints(sequence, layout.input_keypoints, layout.input_keypoints);
}

}  // namespace kinefit::internal
