// "No added jitter": a fit whose mapped sites accelerate more than the keypoints they follow
// (both at model scale) has turned the keypoints' inconsistencies into motion. A monocular
// lifter moves an elbow along the depth while keeping the wrist steady and lets bone lengths
// vary by 10-20%; a rigid model that follows every link direction exactly then swings the
// forearm. This is the measure; the sequence fit's jitter cap (SequenceFitOptions::jitter_cap)
// raises its acceleration prior until the measure is met.
#pragma once

#include <Eigen/Core>
#include <algorithm>

#include "kinefit/keypoints.hpp"
#include "kinefit/trajectory.hpp"
#include "model/model.hpp"
#include "model/workspace.hpp"

namespace kinefit::internal {

// Column k of *sites: the position in d of keypoint k's site (keypoints without a site keep
// whatever the column held).
void keypointSites(const Model& model, const mjData* d, Eigen::Matrix3Xd* sites);

// For frame f (1 <= f < frames - 1): the mean |x(f+1) - 2 x(f) + x(f-1)| over the keypoints
// that map onto a site and are present in the three frames, of their sites (columns k of
// before, middle, after: frames f-1, f, f+1) and of the keypoints times scale. False, and
// nothing written, when no keypoint qualifies. The physics checks' jitter is this times fps^2.
bool meanAccelerations(const Model& model, const KeypointSequence& keypoints, int f, double scale,
                       const Eigen::Matrix3Xd& before, const Eigen::Matrix3Xd& middle,
                       const Eigen::Matrix3Xd& after, double* sites, double* points);

// Sums over frames of meanAccelerations. ratio(floor) is the physics checks' jitter ratio
// (validate --keypoints): the keypoints' mean counted as at least floor [m/frame^2], so that a
// subject standing still, whose keypoints barely accelerate, is not judged by their noise.
struct Roughness {
  double sites = 0, points = 0;
  int frames = 0;  // frames measured
  double ratio(double floor = 0) const {
    const double yardstick = std::max(points, floor * frames);
    return yardstick > 0 ? sites / yardstick : 0.0;
  }
};
Roughness measureRoughness(const Model& model, Workspace& ws, const KeypointSequence& keypoints,
                           const QposTrajectory& qpos, double scale);

// What the jitter cap did: the cap (0: none), the roughness ratio before and after, and the
// acceleration weight of the windows that met it (0: the fit met the cap as it was); the frames
// of the stretches the weight was searched on (0: the whole sequence), the runs of the windows
// on them and on the whole sequence.
struct JitterCap {
  double target = 0;
  double before = 0, after = 0;
  double acceleration = 0;
  int stretch_frames = 0, stretch_runs = 0, whole_runs = 0;
};

}  // namespace kinefit::internal
