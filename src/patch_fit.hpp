// Fitting a patch of M consecutive frames jointly (KinePose algorithm 2_M): the mean over the
// patch of the frame losses plus lambda times the temporal term, stitched to the frame before
// the patch, with NLopt's SLSQP and analytic gradients.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "frame_fit.hpp"
#include "link_loss.hpp"
#include "model.hpp"
#include "trajectory.hpp"
#include "workspace.hpp"

namespace kinefit {

struct PatchFitOptions {
  FrameFitOptions frame;           // per-frame terms (neutral pull, angle smoothing)
  // Temporal weight per turn of change (the term adds lambda * T / (2 pi) with T in radians); the
  // paper: 0.7 slow, 0.5 medium, 0.3 fast motion.
  double lambda = 0.5;
  double temporal_smoothing = 1e-3;  // smoothing of the absolute changes [rad]
  int max_evaluations = 3000;
  // Stop when the patch objective changes less than this; SLSQP's subproblem costs O((M n)^3)
  // per iteration, so a patch is not polished to the last digit [rad].
  double ftol_abs = 1e-7;
};

struct PatchFitResult {
  double objective = 0;
  int evaluations = 0;
  std::string status;
};

// The patch objective at variables X (frames x variableCount, each frame's root rotation measured
// from reference); with grad non-null also its gradient. previous_x: variables of the frame before
// the patch, or null for the first patch.
double patchObjective(const Model& model, Workspace& ws, const std::vector<FrameTargets>& targets,
                      const Eigen::VectorXd& reference, const PatchFitOptions& options, const double* x,
                      const double* previous_x, double* grad);

// Fits rows of start (M frames, the starting poses, e.g. the 1b result) jointly; previous is the
// final pose of the frame before the patch (null for the first). Writes the M solved poses into
// solved (root translations copied from start).
PatchFitResult fitPatch(const Model& model, Workspace& ws, const std::vector<FrameTargets>& targets,
                        const QposTrajectory& start, const Eigen::VectorXd* previous, const PatchFitOptions& options,
                        QposTrajectory* solved);

}  // namespace kinefit
