// The link-direction losses of KinePose (SPEC.md, "Losses"): the angle between each model link
// vector (site to site, world frame) and the matching keypoint vector, averaged over the local
// links plus the same average over the root-to-limb (global) links.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "kinefit/keypoints.hpp"
#include "model/model.hpp"
#include "model/workspace.hpp"

namespace kinefit::internal {

// Where a bridge (SiteLink::over) is a target. OverMissing: only in frames that miss every
// keypoint it spans, where it stands in for the bones. EveryFrame: wherever its two keypoints are
// seen, as well; under noise its longer baseline points more steadily than the bones it spans.
// There it adds to the frame's mean instead of sharing it (FrameTargets::local_count counts it
// only where it stands in for bones): the bones keep their weight against the temporal terms.
enum class BridgeUse { OverMissing, EveryFrame };

// Observed unit link vectors of one frame; a link whose keypoints are missing (or coincide) is
// absent and drops out of the means.
struct FrameTargets {
  std::vector<Eigen::Vector3d> local, global;  // unit vectors, zero where absent
  std::vector<char> local_present, global_present;
  int local_count = 0;   // the local links the frame's mean divides by
  int global_count = 0;
  bool empty() const { return local_count + global_count == 0; }
};

// The model's unit link vector (site_from to site_to, world frame) at ws's kinematics and its
// length [m]; false when the two sites coincide and the link has no direction.
bool modelLinkVector(const Workspace& ws, const SiteLink& link, Eigen::Vector3d* unit, double* length);

// Fills targets for one frame (reuses the vectors' storage).
void observedTargets(const Model& model, const KeypointSequence& keypoints, int frame, FrameTargets* targets,
                     BridgeUse bridges = BridgeUse::OverMissing);

// L_frame = mean local angle + mean global angle [rad], at ws's current kinematics. With
// grad_dof non-null, adds dL/dv (nv, MuJoCo tangent coordinates) into it; needs
// updateLinkJacobians. The angle's gradient is -(v - cos(a) u) / (sin(a) |m|) with u the model's
// unit link vector, v the observed one and m the model link. The angle is not differentiable
// where it vanishes, which stalls quasi-Newton solvers on exact data; smoothing e > 0 [rad]
// replaces each angle a by sqrt(a^2 + e^2) - e, close to a - e for a >> e and to a^2 / 2e
// near zero, with the same minimiser when the data are consistent. With e = 0 the exact angle
// and a zero subgradient at a = 0 are used.
double linkDirectionLoss(const Model& model, Workspace& ws, const FrameTargets& targets, double smoothing,
                         Eigen::VectorXd* grad_dof);

// Mean angle over every present link (local and global together) [rad], of targets filled with
// BridgeUse::OverMissing (each present link counted once).
double meanLinkAngle(const Model& model, const Workspace& ws, const FrameTargets& targets);

}  // namespace kinefit::internal
