// The link-direction loss as least squares, for the Gauss-Newton solver: per present link the
// residual e = u - v (model unit link vector minus observed one, 3 values, |e| = 2 sin(a/2) for
// link angle a), weighted like the paper's means (1 / links of its term), with a Huber loss that
// keeps single-frame outliers from pulling the fit; plus a weak pull of each fitted joint towards
// qpos0. Only the columns of the fitted variables are assembled.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "solve/link_loss.hpp"
#include "model/model.hpp"
#include "model/workspace.hpp"

namespace kinefit::internal {

// How far keypoint directions stray from a rigid model where no noise explains it [rad]: fits of
// real recordings leave mean link angles of 2.6-3.7 deg (0.045-0.065 rad).
inline constexpr double kRigidMismatch = 0.05;

// The variables a Gauss-Newton solver moves: first the root's rotation (3 body-frame tangent
// columns), then scalar qpos entries: the joints that some link can see for the fit (the others
// keep their value), also the root position and every joint for the contact stage.
struct FitColumns {
  std::vector<int> dofs;             // Jacobian column (dof) of each variable
  std::vector<int> qpos;             // qpos address, -1 for the root rotation
  std::vector<double> lower, upper;  // bounds; +-inf for the root rotation and position
  int size() const { return static_cast<int>(dofs.size()); }
};

// Columns for model: root rotation, then every observable scalar joint (observableJoints).
FitColumns fitColumns(const Model& model);

// qpos moved by step (one value per column): the root turned in its body frame, the other
// columns moved and clamped into their bounds.
void applyColumnStep(const Model& model, const FitColumns& columns, const double* step, double* qpos);

// Change from configuration a to b per column: the root's relative rotation (in a's body frame),
// then differences.
void columnChange(const Model& model, const FitColumns& columns, const double* a, const double* b, double* change);

// Column c sits at a bound and its gradient points out of the range: a solver holds it there.
bool heldAtBound(const FitColumns& columns, const double* qpos, int c, double gradient);

struct ResidualOptions {
  // Chord length beyond which a residual counts linearly (0 = plain least squares). Off by
  // default: a genuine jump of a limb (an elbow snapping straight) looks like an outlier to a
  // frame started from the previous pose, and the weaker pull can leave it half followed.
  double huber = 0;
  // Weight of (q - qpos0)^2 per fitted joint. The temporal term already decides what the
  // keypoints leave open; a pull towards rest would bias weakly seen joints (the spine).
  double neutral_weight = 0;
  // Weight of the links that are not bones (SiteLink::bone) relative to the bones. 1 for rigid
  // input; unsteadyLinkWeight lowers it when the keypoints' bone lengths wobble.
  double unsteady_link_weight = 1;
  // A pull of single joints towards a target, 0.5 prior_weight[a] (q_a - prior_target[a])^2 per
  // qpos address a of a fitted joint (both of size nq, or empty: none): for example the humanoid's
  // toes, which trade against the ankle for the same heel and toe keypoints, held at their
  // springref as far as the keypoints' noise leaves them undecided (setJointPrior).
  Eigen::VectorXd prior_weight, prior_target;
  // Per local / global link, a factor on its weight (empty: 1 for every link): see
  // setLinkLengthWeights.
  std::vector<double> local_link_weight, global_link_weight;
};

// options->local_link_weight and global_link_weight for link directions of noise `noise` [rad]
// on a link of the mean model length: inverse-variance weights, 1 / (m^2 + (noise Lmean / L)^2)
// per link of model length L at qpos0 (at least Lmean / 5), normalised to a mean of 1 per set.
// Position noise turns a short link (pelvis to hip, neck to head) further than a long one, so
// under noise it says less about its direction; m = 0.05 rad is the disagreement with a rigid
// model that no noise explains, so that exact or nearly exact keypoints weigh every link alike
// (docs/decisions/2026-12-23-cauchy-temporal-penalty-and-link-weights.md).
// Runs forward kinematics at qpos0 in ws.
void setLinkLengthWeights(const Model& model, Workspace& ws, double noise, ResidualOptions* options);

// options->prior_weight and prior_target: a MAP prior on single joints, read like the temporal
// terms (motion_statistics.hpp). Link directions of noise `noise` [rad] weigh c/2 |e|^2 each
// (c = 1 / local links), so a joint believed within s of a target is pulled there with weight
// c noise^2 / s^2:
// - a joint with an MJCF stiffness k [N m/rad, N/m for slides] within 1 / sqrt(k) of its
//   springref (k = 10: 18 deg): the humanoid's toes;
// - any other limited joint but a bend joint (ScalarJoint::bend) within half its range of the
//   rest pose (qpos0). The joints that the keypoints barely see otherwise take up their noise and
//   sit at a limit: 2 cm of noise held the paper's +-3 deg spine joints there. Knees and elbows
//   are seen whenever their limb is and get none.
// Exact keypoints leave every joint wholly to them; noisy ones move it only as far as they agree
// on it. The residuals apply the pull in a frame only where a present local link turns or moves
// the joint: a joint that no keypoint of the frame shows (an arm without its elbow keypoint) is
// left to the temporal terms and the frame's start, which carry it from the frames that do.
// Both are left empty when no joint qualifies.
void setJointPrior(const Model& model, double noise, ResidualOptions* options);

// Preallocated buffers: rows = 3 * links + twice the fitted joints (the neutral pull, the prior).
struct ResidualBuffers {
  ResidualBuffers(const Model& model, const FitColumns& columns);
  Eigen::VectorXd r;      // residuals, already multiplied by sqrt(weight)
  Eigen::MatrixXd J;      // rows x columns, same weighting
  int rows = 0;           // rows used
  Eigen::MatrixXd link_jac;  // 3 x columns scratch
  // Per local / global link: the columns whose dof moves either of its sites (the others have
  // a zero Jacobian there).
  std::vector<std::vector<int>> local_columns, global_columns;
  static constexpr char kMovesTo = 1, kMovesFrom = 2;
  // Per local link, per entry of local_columns: whether that column turns or moves the link. A
  // hinge through the only site of the link that it carries does not (a shoulder joint and the
  // thorax-to-shoulder link).
  std::vector<std::vector<char>> local_sees;
  std::vector<char> seen;  // per column, scratch: seen by a present local link in this frame
  // The same split for linkNormalEquations' assembly: the columns that move both sites of a
  // link are a chain of the column tree (those above both sites' bodies), named by its deepest
  // column (-1: none), summed in its tree pass; the rest move one site. Where the columns are
  // not in parent-first order there is no chain, and every column is in single.
  struct LinkSplit {
    int shared_last = -1;
    std::vector<int> single;         // ascending
    std::vector<char> single_moves;  // which sites each moves (kMovesTo, kMovesFrom or both)
  };
  std::vector<LinkSplit> local_split, global_split;
  // Per column, the nearest column whose dof is an ancestor of its dof (-1: none); also the
  // fast solver's tree-sparse factorisation follows it.
  std::vector<int> column_parent;
  Eigen::Matrix3Xd link_rows;  // 3 x columns scratch: one link's weighted Jacobian, touched columns
  // Per column: whether its dof turns, and at the pose its world axis and anchor (motion_axes.hpp).
  std::vector<char> column_turns;
  Eigen::Matrix3Xd column_axis, column_anchor;
  // Per column, summed over the links whose shared chain ends at or below it: the 3 x 3 metric
  // w^2 (I - u u^T) (w: a link's row weight) and the gradient vector of the tree pass.
  std::vector<Eigen::Matrix3d> subtree_metric;
  Eigen::Matrix3Xd subtree_gradient;
};

// Cost 0.5 * sum_k c_k rho(|e_k|) + 0.5 * w_n sum_j (q_j - q0_j)^2 + the prior (prior_weight) at
// ws's kinematics; with buffers non-null fills the IRLS-weighted residuals and their Jacobian (needs
// updateLinkJacobians). Huber rho(s) = s^2 for s <= d, 2 d s - d^2 beyond.
double linkResiduals(const Model& model, const Workspace& ws, const FrameTargets& targets, const FitColumns& columns,
                     const ResidualOptions& options, ResidualBuffers* buffers);

// The same cost as linkResiduals, and with hessian and gradient non-null (n x n and n, n =
// columns.size()) the Gauss-Newton normal equations J^T J and J^T r of its weighted residuals,
// overwritten. Assembled link by link from the few columns each link touches, without forming J
// (buffers gives those columns and scratch space), from the columns' motion axes at ws's
// kinematics (motion_axes.hpp): needs no Jacobians, and no mj_comPos.
double linkNormalEquations(const Model& model, const Workspace& ws, const FrameTargets& targets,
                           const FitColumns& columns, const ResidualOptions& options, ResidualBuffers* buffers,
                           Eigen::MatrixXd* hessian, Eigen::VectorXd* gradient);

}  // namespace kinefit::internal
