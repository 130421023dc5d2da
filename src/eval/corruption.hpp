// Keypoint corruptions that imitate a 3D pose estimator's errors, for the robustness benchmark:
// Gaussian position noise, one-frame outliers, missing keypoints, and bone lengths that change from frame to frame
// (monocular lifters do not keep a subject's limb lengths). Each is seeded and reproducible
// across platforms: the random numbers come from std::mt19937_64 through our own conversions,
// not std::*_distribution, whose output the C++ standard leaves to the library.
#pragma once

#include <cstdint>
#include <vector>

#include "kinefit/keypoints.hpp"
#include "model/model.hpp"

namespace kinefit::internal {

// Adds independent Gaussian noise of standard deviation sigma [keypoint units, m] to every
// coordinate of every present keypoint (missing ones stay missing). sigma = 0 changes nothing.
void addKeypointNoise(KeypointSequence& keypoints, double sigma, uint64_t seed);

// Makes each present keypoint missing (NaN, confidence 0 when there are confidences) with
// probability share, independently per frame and keypoint. Returns how many were dropped.
long dropKeypoints(KeypointSequence& keypoints, double share, uint64_t seed);

// With probability share per frame and present keypoint, moves the keypoint by a distance drawn
// uniformly from [min_offset, max_offset] [m] in a uniformly random direction, for that frame
// only: a pose estimator's one-frame glitch. Returns how many were moved.
long addSingleFrameOutliers(KeypointSequence& keypoints, double share, double min_offset, double max_offset,
                            uint64_t seed);

// The keypoint tree the bone-length corruption walks: parent[k] = the keypoint_from of the bone
// (SiteLink::bone) that ends at k, -1 for the root keypoint and for keypoints no bone reaches; order lists every keypoint with a parent after that parent.
struct KeypointTree {
  std::vector<int> parent;  // per keypoint
  std::vector<int> order;   // keypoints with a parent, parents first
};
KeypointTree keypointTree(const Model& model);

// Per frame, scales every link vector (parent keypoint -> keypoint, as in keypointTree) by its
// own factor drawn uniformly from [1 - spread, 1 + spread], about the parent's new position, so
// a change propagates down the chain (a longer thigh moves knee and ankle; the shin keeps its
// own factor). Directions are unchanged. A keypoint whose parent is missing in a frame keeps its
// position. factors, when given, receives (frames x keypoints) factors, 1 where none was drawn.
void varyBoneLengths(const Model& model, KeypointSequence& keypoints, double spread, uint64_t seed,
                     std::vector<double>* factors = nullptr);

}  // namespace kinefit::internal
