// Accuracy metrics for fitted trajectories against a ground truth of the same model.
#pragma once

#include <vector>

#include "model/model.hpp"
#include "solve/sequence_fit.hpp"

namespace kinefit::internal {

// Bodies whose orientation the model's joints change on their own: every body that carries a
// joint (the paper's "reoriented joints"; 14 on the IMVIP22 chain, pelvis included).
std::vector<int> rotatingBodies(const Model& model);

// Per body (in the order given): the mean over frames of the angle between predicted and true
// global orientation, acos((trace(R_pred^T R_true) - 1) / 2) [rad]. Both trajectories must have
// the same frames and nq.
std::vector<double> meanBodyAngleErrors(const Model& model, const QposTrajectory& predicted,
                                        const QposTrajectory& truth, const std::vector<int>& bodies);

// MPJAS: the mean of meanBodyAngleErrors over the bodies [rad].
double mpjas(const Model& model, const QposTrajectory& predicted, const QposTrajectory& truth,
             const std::vector<int>& bodies);

}  // namespace kinefit::internal
