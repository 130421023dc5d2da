// kinefit's own solver for the KinePose losses: Levenberg-Marquardt on the least-squares form of
// the link-direction terms (link_residuals.hpp), joint ranges as an active set, analytic
// Jacobians from MuJoCo, and for sequences a temporal term (squared change of every variable
// between neighbouring frames) solved over overlapping windows as one block-tridiagonal system,
// so that a frame sees the frames after it as well as before (the twist of an extended limb
// comes from the nearest bent frames on either side) and cost grows linearly with length.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "block_tridiagonal.hpp"
#include "keypoints.hpp"
#include "link_loss.hpp"
#include "link_residuals.hpp"
#include "model.hpp"
#include "trajectory.hpp"
#include "workspace.hpp"

namespace kinefit {

struct FastFitOptions {
  ResidualOptions residual;
  double lambda = -1;        // temporal weight (per squared radian of change); < 0: autoLambda
  // Change of one variable between neighbouring frames [rad] beyond which the temporal term
  // grows linearly instead of quadratically (Huber): a knee snapping straight in one frame then
  // costs in proportion to the jump, and is not spread over its neighbours, while smooth motion
  // stays in the quadratic part that interpolates an unseen twist. < 0: autoTemporalHuber;
  // 0: quadratic everywhere.
  double temporal_huber = -1;
  int window = 96;           // frames solved jointly
  int lookahead = 16;        // frames a window solves past the ones it keeps
  int max_iterations = 30;   // Levenberg-Marquardt iterations per frame or window
  // The iterations end when the cost falls by less than tolerance * cost + cost_tolerance, or
  // no variable moves by step_tolerance [rad]. On exact data the cost falls towards rounding
  // level (1e-31) and a relative test alone never fires; 1e-14 is a mean link angle of about
  // 1e-7 rad, far below anything the keypoints resolve.
  double tolerance = 1e-10;
  double cost_tolerance = 1e-14;
  double step_tolerance = 1e-10;
  // Frame by frame: weight (per squared radian) of a pull towards the frame's start, the
  // previous frame's result. It holds what the keypoints cannot see (an extended limb's twist)
  // where the last frame left it instead of leaving it to the Levenberg-Marquardt damping, whose
  // effect depends on how many iterations ran, and it gives every direction some curvature, so
  // that Gauss-Newton converges in a few iterations instead of creeping along weakly seen
  // directions. 3e-6 is about 1/20000 of one link's weight. On the paper's protocol (seeds 1-3)
  // it lowered E of both modes, and the link errors on real data did not change; the price is a
  // lag in weakly seen joints of smooth motion (the humanoid's lumbar/thorax split: about 1 deg
  // on its own synthetic motion, 1e-5 doubled that).
  double start_pull = 3e-6;
};

// Everything the solver writes while it works, allocated once for a model.
struct FastScratch {
  FastScratch(const Model& model, const FitColumns& columns, int window);
  ResidualBuffers residuals;
  BlockTridiagonal system;
  std::vector<Eigen::MatrixXd> hessian;   // per window frame: data J^T J
  std::vector<Eigen::VectorXd> gradient;  // per window frame: data + temporal gradient
  std::vector<Eigen::MatrixXd> trial_hessian;   // the same at a window's trial point
  std::vector<Eigen::VectorXd> trial_gradient;
  std::vector<double> data_cost;
  // Per window frame f: IRLS weight of each variable's temporal term between frames f-1 and f
  // (frame 0: the fixed frame before the window), at the current and at the trial point.
  std::vector<Eigen::VectorXd> temporal_weight, trial_temporal_weight;
  std::vector<FrameTargets> targets;
  QposTrajectory trial;
  Eigen::VectorXd step, change, qpos;
  Eigen::VectorXd start;                  // a frame's starting qpos
  Eigen::MatrixXd frame_matrix;            // one frame's damped normal equations, then their factor
  std::vector<char> fixed;                // per window frame x column: held at a bound
  // Per column, the nearest column whose dof is an ancestor of its dof (-1: none); tree_sparse
  // when every link's columns lie along one chain, so that a frame's system has the tree's
  // sparsity and is factorised without fill-in.
  std::vector<int> column_parent;
  bool tree_sparse = false;
};

struct FastFrameResult {
  int iterations = 0;
  bool converged = false;
  double data_cost = 0;  // the link terms' cost at the solution, without the pull to the start
};

// The link terms' least-squares cost of one frame at qpos (runs mj_kinematics in ws).
double frameDataCost(const Model& model, Workspace& ws, const FrameTargets& targets, const FitColumns& columns,
                     const FastFitOptions& options, FastScratch& scratch, const double* qpos);

// Fits one frame from *qpos (in place): Levenberg-Marquardt with bounds.
FastFrameResult solveFrameFast(const Model& model, Workspace& ws, const FrameTargets& targets,
                               const FitColumns& columns, const FastFitOptions& options, FastScratch& scratch,
                               Eigen::VectorXd* qpos);

// Refines rows of *qpos (a frame-by-frame result) with the temporal term, window by window;
// iterations[f] receives the iterations of the window that committed frame f.
void refineSequenceFast(const Model& model, Workspace& ws, const KeypointSequence& keypoints,
                        const FitColumns& columns, const FastFitOptions& options, double lambda, double huber,
                        FastScratch& scratch, QposTrajectory* qpos, std::vector<int>* iterations);

// What autoLambda and autoTemporalHuber read from the keypoints: the median change of an
// observed local link direction per frame (central difference) and the noise of one direction
// from its fourth differences [rad]; samples = how many 5-frame stretches had the link.
struct MotionStatistics {
  double step = 0;
  double noise = 0;
  size_t samples = 0;
};
MotionStatistics measureMotion(const Model& model, const KeypointSequence& keypoints);

// The temporal weight from the data (see the README, "Automatic temporal weight"): a MAP
// reading of the least-squares problem, lambda = c * s_noise^2 / s_step^2, where s_step is the
// median change of the observed link directions from one frame to the next (the motion per
// frame: at a higher frame rate it is smaller and lambda larger), s_noise the noise of one
// direction estimated from its fourth differences (white noise has 70 times its variance there,
// smooth motion almost nothing), and c the mean weight of one link; clamped to [3e-3, 10].
double autoLambda(const Model& model, const KeypointSequence& keypoints);

// The Huber threshold of the temporal term (FastFitOptions::temporal_huber) from the data: four
// times the median link step plus three times the noise, at least 0.02 rad. Joints move
// about as fast as the link directions they turn, so ordinary motion, noise included, stays
// quadratic, and a change several times the typical one (a limb snapping straight, a
// phase change) counts linearly.
double autoTemporalHuber(const Model& model, const KeypointSequence& keypoints);

}  // namespace kinefit
