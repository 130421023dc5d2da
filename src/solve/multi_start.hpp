// Fitting a frame that has no estimate of its own pose (the first frame of 1b, frame and
// sequence; every frame of 1a): from the rest pose it can settle in a local minimum (an arm
// raised overhead stuck on its shoulder's bounds, an arm twisted half a turn), so it is also
// solved from other starts, each turned to face the keypoints, and the clearly best kept.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "kinefit/keypoints.hpp"
#include "model/model.hpp"
#include "model/workspace.hpp"
#include "solve/link_loss.hpp"

namespace kinefit::internal {

// Fits a frame from *qpos in place and returns the loss it reached.
using FrameSolve = std::function<double(Eigen::VectorXd*)>;

// The starts, rest pose first: qpos0, the model's keyframes and six poses that redraw the limbs'
// seen joints inside 60% of their ranges (fixed seed). Only the limbs are drawn: the trunk is
// decided by the root alignment, and drawing it would leave a random split of a bend between
// pelvis and spine, which the keypoints cannot see.
std::vector<Eigen::VectorXd> frameStarts(const Model& model);

// Solves the frame from each start (joints clamped into their ranges, root turned to face the
// keypoints by alignRootOrientation) and returns the solution with clearly the lowest loss: a
// later start must beat an earlier one by 1e-4 and by 3% of its loss, so where several reach
// the same fit, or fits the keypoints' noise cannot tell apart, the rest pose's solution, which
// leaves unseen joints nearest to rest, is kept. With incumbent non-null
// (a solution already found, its loss in *incumbent_loss) that solution competes first.
Eigen::VectorXd bestOfStarts(const Model& model, Workspace& ws, const KeypointSequence& keypoints, int frame,
                             const std::vector<Eigen::VectorXd>& starts, const FrameSolve& solve,
                             const Eigen::VectorXd* incumbent = nullptr, double incumbent_loss = 0);

// Whether some limb (findLimbs) of the frame's solution, at ws's kinematics, misses its
// keypoints by more than kStuckLimbAngle: the sign of a wrong basin on clean keypoints.
bool someLimbOff(const Model& model, const Workspace& ws, const FrameTargets& targets);

}  // namespace kinefit::internal
