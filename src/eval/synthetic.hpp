// Synthetic keypoint sequences made with the model's own forward kinematics: hidden ground-truth
// qpos, and the keypoints a perfect estimator would report (the mapped sites).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "kinefit/keypoints.hpp"
#include "model/model.hpp"
#include "model/observable_joints.hpp"
#include "solve/sequence_fit.hpp"

namespace kinefit::internal {

struct SyntheticOptions {
  int frames = 60;
  double fps = 30;
  uint64_t seed = 1;
  // Largest change of any joint angle from one frame to the next [rad].
  double max_step = M_PI / 100;
  // Bend joints (ScalarJoint::bend: knees, elbows) stay at least this far from zero, so limbs are
  // bent and every limb's twist is visible in the keypoints [rad].
  double min_bend = 0.35;
  // No joint oscillates faster than one period in this many frames [frames].
  double min_period_frames = 20;
  // Share of each range the motion may use, centred in the range (keeps clear of the limits).
  double range_share = 0.6;
  // A one-leg stance: this body (a foot, e.g. "foot_r") stays flat and still where it stands at
  // rest, turned by the first frame's heading; the root moves to keep it there. The joints from
  // the root to it move within stance_share of each range, the part nearest rest; the joints
  // below it (the toes) stay at their springref. Empty: no stance.
  std::string planted_foot;
  double stance_share = 0.3;
};

struct SyntheticMotion {
  KeypointSequence keypoints;  // frames x layout keypoints; unmapped keypoints are NaN
  QposTrajectory qpos;         // frames x nq, the hidden truth
  std::vector<int> moving_joints;  // indices into model.scalar_joints that move
};

// Smooth motion (a sum of two sinusoids per joint with random phases) of the observable joints
// inside their ranges, a slowly turning and walking root, keypoints from the mapped sites.
SyntheticMotion synthesizeMotion(const Model& model, const SyntheticOptions& options);

// Keypoints of one configuration: the world position of every mapped site, NaN for the rest.
void keypointsAt(const Model& model, Workspace& ws, const Eigen::VectorXd& qpos, double* xyz);

}  // namespace kinefit::internal
