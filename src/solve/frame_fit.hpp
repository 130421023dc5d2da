// Fitting one frame: minimise the link-direction loss over the root orientation and the joint
// angles, bounded by the joint ranges, with NLopt's SLSQP and analytic gradients.
#pragma once

#include <Eigen/Core>
#include <string>

#include "solve/link_loss.hpp"
#include "model/model.hpp"
#include "model/workspace.hpp"

namespace kinefit::internal {

struct FrameFitOptions {
  int max_evaluations = 400;
  double ftol_abs = 1e-10;   // stop when the loss changes less than this [rad]
  double xtol_abs = 1e-7;    // ... or every variable less than this [rad]
  // Weight of a mild pull of every scalar joint towards qpos0 (mean of squared deviations,
  // rad^-2). It only decides joints the keypoints cannot see (forearm twist without a hand
  // keypoint, how a bend splits between pelvis and lumbar spine); the angle loss's slope
  // outweighs it wherever keypoints constrain a joint.
  double neutral_weight = 1e-3;
  // Smoothing of each link angle where it vanishes (see linkDirectionLoss) [rad].
  double angle_smoothing = 1e-3;
};

struct FrameFitResult {
  double loss = 0;            // objective at the solution [rad]
  double mean_angle = 0;      // mean link angle over present links [rad]
  int evaluations = 0;        // objective evaluations (SLSQP iterations plus line searches)
  std::string status;         // NLopt's result, or "empty" when the frame had no links
};

// The objective the frame fit minimises, at variables x measured from ws.qpos_start; with grad
// non-null also its gradient (variableCount entries). Leaves ws.qpos and the kinematics at x.
double frameObjective(const Model& model, Workspace& ws, const FrameTargets& targets,
                      const FrameFitOptions& options, const double* x, double* grad);

// Fits one frame starting from qpos_start; writes the solution into qpos_out (root translation
// copied from the start: the caller places the body). An empty frame returns the start.
FrameFitResult fitFrame(const Model& model, Workspace& ws, const FrameTargets& targets,
                        const Eigen::VectorXd& qpos_start, const FrameFitOptions& options,
                        Eigen::VectorXd* qpos_out);

}  // namespace kinefit::internal
