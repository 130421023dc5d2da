// kinefit's own solver for the KinePose losses: Levenberg-Marquardt on the least-squares form of
// the link-direction terms (link_residuals.hpp), joint ranges as an active set, analytic
// Jacobians from MuJoCo, and for sequences temporal terms (temporal_terms.hpp: first and second
// differences of every variable between frames) solved over overlapping windows as one banded
// system (block_pentadiagonal.hpp), so that a frame sees the frames after it as well as before
// (the twist of an extended limb comes from the nearest bent frames on either side) and cost
// grows linearly with length.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "solve/block_pentadiagonal.hpp"
#include "kinefit/keypoints.hpp"
#include "solve/link_loss.hpp"
#include "solve/link_residuals.hpp"
#include "model/model.hpp"
#include "solve/temporal_terms.hpp"
#include "kinefit/trajectory.hpp"
#include "model/workspace.hpp"
#include "util/progress.hpp"

namespace kinefit::internal {

struct FastFitOptions {
  ResidualOptions residual;
  double lambda = -1;        // temporal weight (per squared radian of change); < 0: automatic
  // Change of one variable between neighbouring frames [rad] beyond which the temporal term
  // grows linearly instead of quadratically (Huber): a knee snapping straight in one frame then
  // costs in proportion to the jump, and is not spread over its neighbours, while smooth motion
  // stays in the quadratic part that interpolates an unseen twist. < 0: automatic (a Cauchy
  // penalty, autoTemporalTerms in motion_statistics.hpp); 0: quadratic everywhere.
  double temporal_huber = -1;
  int window = 96;           // frames solved jointly
  int lookahead = 16;        // frames a window solves past the ones it keeps
  int max_iterations = 30;   // Levenberg-Marquardt iterations per frame or window
  // The iterations end when the cost falls by less than tolerance * cost + cost_tolerance
  // (a window's: window_cost_tolerance per frame), or no variable moves by step_tolerance [rad].
  // On exact data the cost falls towards rounding level (1e-31) and a relative test alone never
  // fires; 1e-14 is a mean link angle of about 1e-7 rad, 1e-12 one of 1.4e-6 rad, both far below
  // anything the keypoints resolve. The windows stop at 1e-12: their last iterations only creep
  // along what the keypoints barely see (the head's roll against the neck, the lumbar twist),
  // and a looser test would move the bent frames of the limbs. The frame solver keeps 1e-14,
  // since its frames start the windows (docs/decisions/2026-12-15-window-cost-tolerance.md).
  double tolerance = 1e-10;
  double cost_tolerance = 1e-14;
  double window_cost_tolerance = 1e-12;
  double step_tolerance = 1e-10;
  // The sequence mode raises window_cost_tolerance with the keypoints' noise sigma to
  // noise_stop_share sigma^2, at most noise_stop_cap per frame (windowStopCost,
  // motion_statistics.hpp); a share of 0 never raises it. Its frame and backward passes, which
  // only start the windows, raise cost_tolerance the same way with frame_noise_stop_share (a
  // hundredth of the windows' share: their frames start the windows); frame mode, whose frame
  // pass is its result, keeps cost_tolerance.
  double noise_stop_share = 0.1;
  double frame_noise_stop_share = 0.001;
  double noise_stop_cap = 1e-6;
  // The sequence mode's backward pass stops once an iteration gains less than this share of the
  // cost (in place of tolerance): it keeps a new solution only where it fits within 5% of the
  // old one, so a solve within 1e-4 of its minimum decides as well as a converged one, and on
  // a lifter's output (misfit far above its noise) the last iterations creep at 1e-6 of the cost.
  double backward_tolerance = 1e-4;
  // Frame by frame: weight (per squared radian) of a pull towards the frame's start, the
  // previous frame's result. It holds what the keypoints cannot see (an extended limb's twist)
  // where the last frame left it instead of leaving it to the Levenberg-Marquardt damping, whose
  // effect depends on how many iterations ran, and it gives every direction some curvature, so
  // that Gauss-Newton converges in a few iterations instead of creeping along weakly seen
  // directions. 3e-6 is about 1/20000 of one link's weight; the price is a small lag in weakly
  // seen joints of smooth motion, which grows with the weight
  // (docs/decisions/2026-12-15-frame-start-pull.md).
  double start_pull = 3e-6;
  // Frame by frame: the largest change of any variable in one Levenberg-Marquardt step [rad]
  // (a trust region; a longer step is damped until it fits). Between neighbouring frames a
  // joint rarely turns by half a radian; a longer Gauss-Newton step comes from a direction the
  // keypoints barely see, such as a shoulder near gimbal lock, a limb's twist as it straightens,
  // where the linearisation does not hold, and it can carry a limb into another basin of the
  // same fit (a straightening arm turned about itself into its joint limits). From rest, the
  // first frame takes a few more iterations under it
  // (docs/decisions/2026-12-15-frame-trust-region.md).
  double max_step = 0.5;
  // Weight (per squared radian) of the second difference of every variable over three frames
  // (with the first differences' penalty and threshold); < 0: automatic, 0: none. Applied in the windows
  // where some bend joint starts within straight_bend [rad] of straight (the automatic term under
  // noise: in every window, TemporalTerms::acceleration_everywhere).
  double acceleration = -1;
  double straight_bend = 0.1;
  // The second differences also on the bend joints (knees, elbows). Off for the automatic term,
  // which carries a straight limb's unseen twist: a bend angle is seen whenever its limb's
  // keypoints are, and the term would round a knee snapping straight into a ramp over the
  // frames where a keypoint is missing. The jitter cap, which smooths everything, turns it on.
  bool bend_acceleration = false;
  // The window's linear solve (block_pentadiagonal.hpp): conjugate-gradient iterations at most,
  // and the residual reduction that ends them. Where no keypoint sees a joint the iterations
  // converge slowly and stop at the cap: the step is still a descent direction (it starts from
  // the majorant's solution and only improves on it), so a low cap costs no accuracy; a much
  // lower one costs Gauss-Newton iterations (docs/decisions/2026-12-15-window-cg-iterations.md).
  int linear_iterations = 10;
  double linear_tolerance = 1e-8;
  // The windows' systems with second differences solved exactly (BlockPentadiagonal::
  // solveExactly) instead of by linear_iterations of conjugate gradients: the jitter cap's
  // strong prior leaves the gradients' preconditioner far from the system, and their inexact
  // steps cost the windows five times the iterations.
  bool exact_acceleration_solve = false;
  // Where the frame, backward and window passes take a bridge as a target (link_loss.hpp); the
  // sequence mode chooses EveryFrame under noise (bridgesEveryFrame, motion_statistics.hpp).
  BridgeUse bridges = BridgeUse::OverMissing;
};

// Everything the solver writes while it works, allocated once for a model.
struct FastScratch {
  FastScratch(const Model& model, const FitColumns& columns, int window);
  ResidualBuffers residuals;
  BlockPentadiagonal system;
  std::vector<Eigen::MatrixXd> hessian;   // per window frame: data J^T J
  std::vector<Eigen::VectorXd> gradient;  // per window frame: data + temporal gradient
  std::vector<Eigen::MatrixXd> trial_hessian;   // the same at a window's trial point
  std::vector<Eigen::VectorXd> trial_gradient;
  std::vector<double> data_cost;
  // Per window frame f: IRLS weight of each variable's temporal term between frames f-1 and f
  // (frame 0: the fixed frame before the window), at the current and at the trial point.
  std::vector<Eigen::VectorXd> temporal_weight, trial_temporal_weight;
  // Per window frame k: IRLS weight of each variable's second difference over frames k-2..k.
  std::vector<Eigen::VectorXd> acceleration_weight, trial_acceleration_weight;
  Eigen::VectorXd bend_column;  // per column: 1 for a bend joint (knee, elbow), else 0
  std::vector<FrameTargets> targets;
  QposTrajectory trial;
  Eigen::VectorXd step, change, earlier_change, qpos;
  Eigen::VectorXd start;                  // a frame's starting qpos
  Eigen::MatrixXd frame_matrix;            // one frame's damped normal equations, then their factor
  std::vector<char> fixed;                // per window frame x column: held at a bound
  // Every link's columns lie along one chain of the column tree (residuals.column_parent), so
  // that a frame's system has the tree's sparsity and is factorised without fill-in.
  bool tree_sparse = false;
};

struct FastFrameResult {
  int iterations = 0;
  bool converged = false;
  double data_cost = 0;  // the link terms' cost at the solution, without the pull to the start
};

// The link terms' least-squares cost of one frame at qpos. Places only what the link terms
// read in ws (updateLinkSitePositions): other sites, geoms and inertial frames are stale.
double frameDataCost(const Model& model, Workspace& ws, const FrameTargets& targets, const FitColumns& columns,
                     const FastFitOptions& options, FastScratch& scratch, const double* qpos);

// Fits one frame from *qpos (in place): Levenberg-Marquardt with bounds.
FastFrameResult solveFrameFast(const Model& model, Workspace& ws, const FrameTargets& targets,
                               const FitColumns& columns, const FastFitOptions& options, FastScratch& scratch,
                               Eigen::VectorXd* qpos);

// The cost the windows minimise over frames 0..frames-1 of qpos, with the link targets in
// scratch.targets and the committed frames before the window (previous = frame -1, earlier =
// frame -2; null: none); with_gradient also fills scratch.gradient (per frame, per column, for
// steps as applyColumnStep takes them) and scratch.hessian (the link terms' J^T J).
double windowCost(const Model& model, Workspace& ws, const FitColumns& columns, const FastFitOptions& options,
                  const TemporalTerms& temporal, FastScratch& scratch, const QposTrajectory& qpos, int frames,
                  const double* previous, const double* earlier, bool with_gradient);

// Refines rows of *qpos (a frame-by-frame result) with the temporal terms, window by window;
// iterations[f] receives the iterations of the window that committed frame f; progress (if
// given) hears of the frames committed after each window. Returns how many windows used the
// second differences (see FastFitOptions::straight_bend).
int refineSequenceFast(const Model& model, Workspace& ws, const KeypointSequence& keypoints,
                       const FitColumns& columns, const FastFitOptions& options, const TemporalTerms& temporal,
                       FastScratch& scratch, QposTrajectory* qpos, std::vector<int>* iterations,
                       Progress* progress = nullptr);

}  // namespace kinefit::internal
