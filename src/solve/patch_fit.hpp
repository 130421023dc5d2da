// Fitting a patch of M consecutive frames jointly (KinePose algorithm 2_M): the mean over the
// patch of the frame losses plus lambda times the temporal term, stitched to the frame before
// the patch, with NLopt's SLSQP and analytic gradients.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "solve/frame_fit.hpp"
#include "solve/link_loss.hpp"
#include "model/model.hpp"
#include "kinefit/trajectory.hpp"
#include "model/workspace.hpp"

namespace kinefit::internal {

struct PatchFitOptions {
  FrameFitOptions frame;           // per-frame terms (neutral pull, angle smoothing)
  // Temporal weight per turn of change (the term adds lambda * T / (2 pi) with T in radians); the
  // paper: 0.7 slow, 0.5 medium, 0.3 fast motion.
  double lambda = 0.5;
  double temporal_smoothing = 1e-3;  // smoothing of the absolute changes [rad]
  int max_evaluations = 3000;
  // How a patch is solved (all SLSQP, all on the patch objective; see fitPatch). NLopt's SLSQP
  // spends most of a patch in its dense QP subproblem, O((M n)^3) per iteration, and needs many
  // iterations from the 1b start. So first block_sweeps passes of SLSQP over one variable block
  // at a time (blocks of patchVariableBlocks across all M frames, 10-45 variables, so each
  // iteration is far cheaper), then SLSQP over the whole patch, which then reaches about the
  // same objective in far fewer iterations (docs/decisions/2026-12-15-patch-fit-block-sweeps.md).
  int block_sweeps = 3;
  double block_ftol_abs = 1e-7;  // stop of each block solve and of the sweeps [rad]
  // Stop of the joint solve when the patch objective changes less than this [rad]. After the
  // block sweeps the patch is near its minimum and 1e-6 loses nothing measurable; without the
  // sweeps it stops some patches early.
  double ftol_abs = 1e-6;
  // The joint solve starts its BFGS matrix at the identity, so its first step is minus the
  // gradient, which near the block solution is tiny and ends the solve at once by ftol_abs.
  // The objective is handed to SLSQP multiplied by initial_step / max|gradient at the start|, so
  // that the first step moves the largest variable by about this much [rad] (same minimiser).
  double initial_step = 0.01;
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

// Groups of per-frame variable indices (0..variableCount-1) that partition them: first the
// trunk (the root rotation and every joint whose body's subtree branches, e.g. pelvis and
// spine), then the other joints, grouped so that no link direction depends on joints of two
// groups (e.g. each leg; both arms together when a link joins the shoulders). Given the trunk,
// the groups' terms of the patch objective are independent.
std::vector<std::vector<int>> patchVariableBlocks(const Model& model);

// Fits rows of start (M frames, the starting poses, e.g. the 1b result) jointly; previous is the
// final pose of the frame before the patch (null for the first). Writes the M solved poses into
// solved (root translations copied from start).
PatchFitResult fitPatch(const Model& model, Workspace& ws, const std::vector<FrameTargets>& targets,
                        const QposTrajectory& start, const Eigen::VectorXd* previous, const PatchFitOptions& options,
                        QposTrajectory* solved);

}  // namespace kinefit::internal
