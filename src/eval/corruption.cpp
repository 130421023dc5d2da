#include "eval/corruption.hpp"

#include <cmath>
#include <limits>
#include <random>

namespace kinefit::internal {
namespace {

// A uniform double in [0, 1) from the top 53 bits.
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// A standard normal by Box-Muller (one of the pair; simplicity beats the wasted draw here).
double standardNormal(std::mt19937_64& rng) {
  const double u1 = 1.0 - uniform01(rng);  // (0, 1]: log stays finite
  const double u2 = uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

}  // namespace

void addKeypointNoise(KeypointSequence& keypoints, double sigma, uint64_t seed) {
  if (sigma == 0) return;
  std::mt19937_64 rng(seed);
  for (int f = 0; f < keypoints.frames; ++f) {
    for (int k = 0; k < keypoints.keypoints; ++k) {
      // Draw for missing keypoints too, so that which keypoints are missing does not shift the
      // noise of the others.
      const Eigen::Vector3d noise(standardNormal(rng), standardNormal(rng), standardNormal(rng));
      if (keypoints.present(f, k)) keypoints.point(f, k) += sigma * noise;
    }
  }
}

long addSingleFrameOutliers(KeypointSequence& keypoints, double share, double min_offset, double max_offset,
                            uint64_t seed) {
  std::mt19937_64 rng(seed);
  long moved = 0;
  for (int f = 0; f < keypoints.frames; ++f) {
    for (int k = 0; k < keypoints.keypoints; ++k) {
      // Every draw is made for every keypoint, so that which ones are missing or moved does not
      // shift the others' streams.
      const bool move = uniform01(rng) < share;
      const double distance = min_offset + (max_offset - min_offset) * uniform01(rng);
      Eigen::Vector3d direction(standardNormal(rng), standardNormal(rng), standardNormal(rng));
      if (!move || !keypoints.present(f, k) || direction.norm() == 0) continue;
      keypoints.point(f, k) += distance * direction.normalized();
      ++moved;
    }
  }
  return moved;
}

long dropKeypoints(KeypointSequence& keypoints, double share, uint64_t seed) {
  std::mt19937_64 rng(seed);
  long dropped = 0;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int f = 0; f < keypoints.frames; ++f) {
    for (int k = 0; k < keypoints.keypoints; ++k) {
      const bool drop = uniform01(rng) < share;
      if (!drop || !keypoints.present(f, k)) continue;
      keypoints.point(f, k).setConstant(nan);
      if (!keypoints.confidence.empty()) keypoints.confidence[static_cast<size_t>(f) * keypoints.keypoints + k] = 0;
      ++dropped;
    }
  }
  return dropped;
}

KeypointTree keypointTree(const Model& model) {
  const int count = static_cast<int>(model.layout.keypoints.size());
  KeypointTree tree;
  tree.parent.assign(count, -1);
  for (const SiteLink& link : model.local_links) {
    if (link.bone) tree.parent[link.keypoint_to] = link.keypoint_from;
  }
  // Parents first: repeatedly take keypoints whose parent is already placed (or has none). A
  // cycle in a hand-written layout leaves its members out rather than looping.
  std::vector<char> placed(count, 0);
  for (int k = 0; k < count; ++k) placed[k] = tree.parent[k] < 0;
  for (bool progress = true; progress;) {
    progress = false;
    for (int k = 0; k < count; ++k) {
      if (!placed[k] && placed[tree.parent[k]]) {
        placed[k] = 1;
        tree.order.push_back(k);
        progress = true;
      }
    }
  }
  return tree;
}

void varyBoneLengths(const Model& model, KeypointSequence& keypoints, double spread, uint64_t seed,
                     std::vector<double>* factors) {
  const KeypointTree tree = keypointTree(model);
  std::mt19937_64 rng(seed);
  if (factors) factors->assign(static_cast<size_t>(keypoints.frames) * keypoints.keypoints, 1.0);
  std::vector<Eigen::Vector3d> original(keypoints.keypoints);
  for (int f = 0; f < keypoints.frames; ++f) {
    for (int k = 0; k < keypoints.keypoints; ++k) original[k] = keypoints.point(f, k);
    for (int k : tree.order) {
      const double factor = 1.0 + spread * (2.0 * uniform01(rng) - 1.0);  // drawn always: stable streams
      const int p = tree.parent[k];
      if (!keypoints.present(f, k) || !keypoints.present(f, p)) continue;
      // The parent has already moved (parents come first); keep the original link's direction.
      keypoints.point(f, k) = keypoints.point(f, p) + factor * (original[k] - original[p]);
      if (factors) (*factors)[static_cast<size_t>(f) * keypoints.keypoints + k] = factor;
    }
  }
}

}  // namespace kinefit::internal
