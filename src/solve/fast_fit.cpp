#include "solve/fast_fit.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "kinefit/interrupt.hpp"
#include "model/so3.hpp"

namespace kinefit::internal {

FastScratch::FastScratch(const Model& model, const FitColumns& columns, int window)
    : residuals(model, columns),
      system(window, columns.size()),
      hessian(window, Eigen::MatrixXd::Zero(columns.size(), columns.size())),
      gradient(window, Eigen::VectorXd::Zero(columns.size())),
      trial_hessian(window, Eigen::MatrixXd::Zero(columns.size(), columns.size())),
      trial_gradient(window, Eigen::VectorXd::Zero(columns.size())),
      data_cost(window, 0.0),
      temporal_weight(window, Eigen::VectorXd::Ones(columns.size())),
      trial_temporal_weight(window, Eigen::VectorXd::Ones(columns.size())),
      acceleration_weight(window, Eigen::VectorXd::Ones(columns.size())),
      trial_acceleration_weight(window, Eigen::VectorXd::Ones(columns.size())),
      bend_column(Eigen::VectorXd::Zero(columns.size())),
      targets(window),
      trial(window, model.mj->nq),
      step(Eigen::VectorXd::Zero(columns.size())),
      change(Eigen::VectorXd::Zero(columns.size())),
      earlier_change(Eigen::VectorXd::Zero(columns.size())),
      qpos(Eigen::VectorXd::Zero(model.mj->nq)),
      start(Eigen::VectorXd::Zero(model.mj->nq)),
      frame_matrix(Eigen::MatrixXd::Zero(columns.size(), columns.size())),
      fixed(static_cast<size_t>(window) * columns.size(), 0) {
  for (int c = 0; c < columns.size(); ++c) {
    for (const ScalarJoint& joint : model.scalar_joints) {
      if (joint.bend && joint.qpos == columns.qpos[c]) bend_column[c] = 1;
    }
  }
  const std::vector<int>& column_parent = residuals.column_parent;
  tree_sparse = true;
  for (int c = 0; c < columns.size(); ++c) {
    if (column_parent[c] >= c) tree_sparse = false;  // the factorisation needs parents first
  }
  // A link's columns lie along one chain when all of them are ancestors of its last one.
  std::vector<char> on_chain(columns.size());
  for (const auto* link_columns : {&residuals.local_columns, &residuals.global_columns}) {
    for (const std::vector<int>& touched : *link_columns) {
      if (touched.empty() || !tree_sparse) continue;
      std::fill(on_chain.begin(), on_chain.end(), 0);
      const int last = *std::max_element(touched.begin(), touched.end());
      for (int c = last; c >= 0; c = column_parent[c]) on_chain[c] = 1;
      for (int c : touched) tree_sparse = tree_sparse && on_chain[c];
    }
  }
}

double frameDataCost(const Model& model, Workspace& ws, const FrameTargets& targets, const FitColumns& columns,
                     const FastFitOptions& options, FastScratch& scratch, const double* qpos) {
  ws.qpos = Eigen::Map<const Eigen::VectorXd>(qpos, model.mj->nq);
  updateLinkSitePositions(model, ws);
  return linkNormalEquations(model, ws, targets, columns, options.residual, &scratch.residuals, nullptr, nullptr);
}

namespace {

// The frame's J^T J and J^T r at the pose of the last frameDataCost, without redoing its
// kinematics (the link terms' Jacobians come from the joints' axes that it left in ws).
void frameNormalEquations(const Model& model, Workspace& ws, const FrameTargets& targets, const FitColumns& columns,
                          const FastFitOptions& options, FastScratch& scratch, Eigen::MatrixXd* hessian,
                          Eigen::VectorXd* gradient) {
  linkNormalEquations(model, ws, targets, columns, options.residual, &scratch.residuals, hessian, gradient);
}



// The damped normal equations of one frame, with every variable held at a bound removed (its
// row and column replaced by the identity, its right-hand side zero), factorised in place.
bool factorFrameSystem(const FitColumns& columns, const FastScratch& scratch, const double* qpos,
                       const Eigen::MatrixXd& hessian, const Eigen::VectorXd& gradient, double damping,
                       Eigen::MatrixXd* a, Eigen::VectorXd* rhs) {
  *a = hessian;
  a->diagonal().array() += damping;
  *rhs = -gradient;
  for (int c = 0; c < columns.size(); ++c) {
    if (!heldAtBound(columns, qpos, c, gradient[c])) continue;
    a->row(c).setZero();
    a->col(c).setZero();
    (*a)(c, c) = 1;
    (*rhs)[c] = 0;
  }
  return scratch.tree_sparse ? treeFactorInPlace(scratch.residuals.column_parent, a) : choleskyInPlace(a);
}

// Solves the system factorised by factorFrameSystem.
void solveFrameSystem(const FastScratch& scratch, const Eigen::MatrixXd& factor, Eigen::VectorXd* x) {
  if (scratch.tree_sparse) {
    treeSolveInPlace(scratch.residuals.column_parent, factor, x);
  } else {
    choleskySolveInPlace(factor, x);
  }
}

}  // namespace

FastFrameResult solveFrameFast(const Model& model, Workspace& ws, const FrameTargets& targets,
                               const FitColumns& columns, const FastFitOptions& options, FastScratch& scratch,
                               Eigen::VectorXd* qpos) {
  FastFrameResult result;
  if (targets.empty()) {
    result.converged = true;
    return result;
  }
  Eigen::MatrixXd& hessian = scratch.hessian[0];
  Eigen::VectorXd& gradient = scratch.gradient[0];
  Eigen::VectorXd& step = scratch.step;
  scratch.start = *qpos;
  const double pull_weight = options.start_pull;
  // The pull towards the start: 0.5 w |change|^2, gradient w change, curvature w.
  auto pullCost = [&](const double* q) {
    columnChange(model, columns, scratch.start.data(), q, scratch.change.data());
    return 0.5 * pull_weight * scratch.change.squaredNorm();
  };
  auto equations = [&] {
    frameNormalEquations(model, ws, targets, columns, options, scratch, &hessian, &gradient);
    hessian.diagonal().array() += pull_weight;
    gradient += pull_weight * scratch.change;  // change of the last pullCost, at this pose
  };
  double cost = frameDataCost(model, ws, targets, columns, options, scratch, qpos->data()) + pullCost(qpos->data());
  equations();
  double damping = 1e-9;
  for (result.iterations = 0; result.iterations < options.max_iterations;) {
    ++result.iterations;
    const bool factored = factorFrameSystem(columns, scratch, qpos->data(), hessian, gradient, damping,
                                            &scratch.frame_matrix, &step);
    bool accepted = false;
    if (factored) solveFrameSystem(scratch, scratch.frame_matrix, &step);
    if (factored && step.lpNorm<Eigen::Infinity>() > options.max_step && damping < 1e8) {
      // Outside the trust region: damp and solve again, without counting an iteration.
      damping *= 10;
      --result.iterations;
      continue;
    }
    if (factored) {
      scratch.qpos = *qpos;
      applyColumnStep(model, columns, step.data(), scratch.qpos.data());
      const double trial_cost = frameDataCost(model, ws, targets, columns, options, scratch, scratch.qpos.data()) +
                                pullCost(scratch.qpos.data());
      accepted = trial_cost < cost;
      if (accepted) {
        const double decrease = cost - trial_cost;
        *qpos = scratch.qpos;
        cost = trial_cost;
        damping = std::max(damping * 0.3, 1e-12);
        if (decrease <= options.tolerance * cost + options.cost_tolerance ||
            step.lpNorm<Eigen::Infinity>() < options.step_tolerance) {
          result.converged = true;
          break;
        }
        equations();  // ws still holds the accepted pose's kinematics
      }
    }
    if (!accepted) {
      damping *= 10;
      if (damping > 1e8 || (factored && step.lpNorm<Eigen::Infinity>() < 1e-12)) {
        result.converged = true;  // no step improves: a minimum to working precision
        break;
      }
    }
  }
  result.data_cost = cost - pullCost(qpos->data());
  return result;
}

namespace {

// Where evaluateWindow writes the normal equations of each frame: data J^T J, and data +
// temporal gradient.
struct WindowEquations {
  std::vector<Eigen::MatrixXd>* hessian;
  std::vector<Eigen::VectorXd>* gradient;
  std::vector<Eigen::VectorXd>* temporal_weight;
  std::vector<Eigen::VectorXd>* acceleration_weight;
};

// The committed frames just before a window, which its temporal terms reach (null: none).
struct FixedFrames {
  const double* previous = nullptr;  // frame -1
  const double* earlier = nullptr;   // frame -2
};

// rho of one change d with threshold h (TemporalPenalty): Huber's, d^2 up to h and 2 h |d| - h^2
// beyond, or Cauchy's, h^2 log(1 + d^2 / h^2) (close to d^2 for |d| << h); h = 0: d^2. *weight
// gets the IRLS weight rho'(d) / 2d. Both weights lie at or below 1 and rho(sqrt(t)) is concave in t,
// so the weighted quadratic bounds rho from above: each IRLS step is a descent step.
double penaltyTerm(TemporalPenalty penalty, double change, double threshold, double* weight) {
  if (threshold <= 0) {
    *weight = 1;
    return change * change;
  }
  if (penalty == TemporalPenalty::Cauchy) {
    const double t = (change / threshold) * (change / threshold);
    *weight = 1 / (1 + t);
    return threshold * threshold * std::log1p(t);
  }
  const double size = std::abs(change);
  if (size <= threshold) {
    *weight = 1;
    return change * change;
  }
  *weight = threshold / size;
  return 2 * threshold * size - threshold * threshold;
}

// Sum of rho over the entries of *changes; with weights non-null, also stores each entry's IRLS
// weight there and scales *changes by it (to rho'(change) / 2, the gradient's factor).
double penaltyTerms(TemporalPenalty penalty, double threshold, Eigen::VectorXd* changes, Eigen::VectorXd* weights) {
  double weight = 1, sum = 0;
  for (Eigen::Index c = 0; c < changes->size(); ++c) {
    sum += penaltyTerm(penalty, (*changes)[c], threshold, &weight);
    if (!weights) continue;
    (*weights)[c] = weight;
    (*changes)[c] *= weight;
  }
  return sum;
}

// Cost of a window: data terms of every frame, 0.5 lambda rho(change) of every variable between
// neighbours and from the fixed frame before the window, and 0.5 mu rho(second difference) over
// every three consecutive frames that reach at least one window frame. With equations non-null,
// also fills them.
double evaluateWindow(const Model& model, Workspace& ws, const FitColumns& columns, const FastFitOptions& options,
                      const TemporalTerms& temporal_term, FastScratch& scratch, const QposTrajectory& qpos, int frames,
                      const FixedFrames& fixed_frames, const WindowEquations* equations) {
  const double* previous = fixed_frames.previous;
  const double lambda = temporal_term.lambda;
  double cost = 0;
  for (int f = 0; f < frames; ++f) {
    scratch.data_cost[f] = frameDataCost(model, ws, scratch.targets[f], columns, options, scratch, qpos.row(f).data());
    cost += scratch.data_cost[f];
    if (equations) {
      frameNormalEquations(model, ws, scratch.targets[f], columns, options, scratch, &(*equations->hessian)[f],
                           &(*equations->gradient)[f]);
    }
  }
  Eigen::VectorXd& change = scratch.change;
  auto temporal = [&](const double* a, const double* b, int frame_a, int frame_b) {
    columnChange(model, columns, a, b, change.data());
    cost += 0.5 * lambda *
            penaltyTerms(temporal_term.penalty, temporal_term.threshold, &change, equations ? &(*equations->temporal_weight)[frame_b] : nullptr);
    if (!equations) return;
    if (frame_a >= 0) (*equations->gradient)[frame_a] -= lambda * change;
    (*equations->gradient)[frame_b] += lambda * change;
  };
  if (previous) temporal(previous, qpos.row(0).data(), -1, 0);
  for (int f = 0; f + 1 < frames; ++f) temporal(qpos.row(f).data(), qpos.row(f + 1).data(), f, f + 1);
  if (temporal_term.acceleration <= 0) return cost;
  // Second differences (x_{k-2} - 2 x_{k-1} + x_k), filed under their last frame k; frames
  // before the window are fixed.
  const double mu = temporal_term.acceleration;
  auto row = [&](int k) -> const double* {
    return k >= 0 ? qpos.row(k).data() : k == -1 ? fixed_frames.previous : fixed_frames.earlier;
  };
  Eigen::VectorXd& earlier = scratch.earlier_change;
  for (int k = 0; k < frames; ++k) {
    const double *a = row(k - 2), *b = row(k - 1), *c = row(k);
    if (!a || !b) continue;
    columnChange(model, columns, a, b, earlier.data());
    columnChange(model, columns, b, c, change.data());
    change -= earlier;
    if (!options.bend_acceleration) change.array() *= 1 - scratch.bend_column.array();
    cost += 0.5 * mu *
            penaltyTerms(temporal_term.penalty, temporal_term.acceleration_threshold, &change,
                       equations ? &(*equations->acceleration_weight)[k] : nullptr);
    if (!equations) continue;
    (*equations->gradient)[k] += mu * change;
    if (k >= 1) (*equations->gradient)[k - 1] -= 2 * mu * change;
    if (k >= 2) (*equations->gradient)[k - 2] += mu * change;
  }
  return cost;
}

// The window's Gauss-Newton system in scratch.system, variables held at a bound removed. The
// temporal terms enter with their IRLS weights: a robust term's curvature w lambda lies below its
// quadratic bound's, which keeps every step a descent direction.
void buildWindowSystem(const FitColumns& columns, const FastFitOptions& options, const TemporalTerms& temporal,
                       FastScratch& scratch, const QposTrajectory& qpos, int frames,
                       const FixedFrames& fixed_frames) {
  const int n = columns.size();
  const double lambda = temporal.lambda;
  const bool has_previous = fixed_frames.previous != nullptr;
  BlockPentadiagonal& system = scratch.system;
  for (int f = 0; f < frames; ++f) {
    char* fixed = &scratch.fixed[static_cast<size_t>(f) * n];
    for (int c = 0; c < n; ++c) fixed[c] = heldAtBound(columns, qpos.row(f).data(), c, scratch.gradient[f][c]);
  }
  for (int f = 0; f < frames; ++f) {
    Eigen::MatrixXd& a = system.diagonal[f];
    a = scratch.hessian[f];
    // A ridge far below any curvature that matters keeps a window that is extended throughout
    // (no frame pins the twist) solvable.
    a.diagonal().array() += 1e-12;
    if (f > 0 || has_previous) a.diagonal() += lambda * scratch.temporal_weight[f];
    if (f + 1 < frames) a.diagonal() += lambda * scratch.temporal_weight[f + 1];
    system.rhs[f] = -scratch.gradient[f];
    system.near[f].setZero();
    system.far[f].setZero();
    if (f + 1 < frames) system.near[f] = -lambda * scratch.temporal_weight[f + 1];
  }
  if (temporal.acceleration > 0) {
    // v (x_i - 2 x_j + x_l)^2 / 2 for the frames (i, j, l) = (k-2, k-1, k) that lie in the window.
    for (int k = 0; k < frames; ++k) {
      if (k < 2 && !(k == 1 ? has_previous : fixed_frames.earlier != nullptr)) continue;
      for (int c = 0; c < n; ++c) {
        if (!options.bend_acceleration && scratch.bend_column[c] != 0) continue;
        const double v = temporal.acceleration * scratch.acceleration_weight[k][c];
        system.diagonal[k](c, c) += v;
        if (k >= 1) {
          system.diagonal[k - 1](c, c) += 4 * v;
          system.near[k - 1][c] -= 2 * v;
        }
        if (k >= 2) {
          system.diagonal[k - 2](c, c) += v;
          system.near[k - 2][c] -= 2 * v;
          system.far[k - 2][c] += v;
        }
      }
    }
  }
  for (int f = 0; f < frames; ++f) {
    const char* fixed = &scratch.fixed[static_cast<size_t>(f) * n];
    const char* next = f + 1 < frames ? &scratch.fixed[static_cast<size_t>(f + 1) * n] : nullptr;
    const char* after_next = f + 2 < frames ? &scratch.fixed[static_cast<size_t>(f + 2) * n] : nullptr;
    Eigen::MatrixXd& a = system.diagonal[f];
    for (int c = 0; c < n; ++c) {
      if (!next || next[c]) system.near[f][c] = 0;
      if (!after_next || after_next[c]) system.far[f][c] = 0;
      if (!fixed[c]) continue;
      system.near[f][c] = 0;
      system.far[f][c] = 0;
      a.row(c).setZero();
      a.col(c).setZero();
      a(c, c) = 1;
      system.rhs[f][c] = 0;
    }
  }
}

// Gauss-Newton with a backtracking line search over a window, in place. No Levenberg damping:
// in an extended limb's twist only the temporal term gives curvature (lambda, maybe 1e-7), and
// any damping larger than that would freeze the twist instead of carrying it over from the bent
// frames; the temporal term keeps the system positive definite wherever a frame is bent.
int solveWindow(const Model& model, Workspace& ws, const FitColumns& columns, const FastFitOptions& options,
                const TemporalTerms& temporal, FastScratch& scratch, QposTrajectory& qpos, int frames,
                const FixedFrames& fixed_frames) {
  const WindowEquations current{&scratch.hessian, &scratch.gradient, &scratch.temporal_weight,
                                &scratch.acceleration_weight};
  const WindowEquations trial{&scratch.trial_hessian, &scratch.trial_gradient, &scratch.trial_temporal_weight,
                              &scratch.trial_acceleration_weight};
  double cost = evaluateWindow(model, ws, columns, options, temporal, scratch, qpos, frames, fixed_frames, &current);
  int iterations = 0;
  BlockPentadiagonal& system = scratch.system;
  while (iterations < options.max_iterations) {
    ++iterations;
    buildWindowSystem(columns, options, temporal, scratch, qpos, frames, fixed_frames);
    // A strong acceleration term leaves the gradients' preconditioner far from the system.
    const bool exactly =
        (options.exact_acceleration_solve || temporal.acceleration_everywhere) && temporal.acceleration > 0;
    if ((exactly ? system.solveExactly(frames)
                 : system.solve(frames, options.linear_iterations, options.linear_tolerance)) < 0) {
      break;
    }
    double largest = 0;
    for (int f = 0; f < frames; ++f) largest = std::max(largest, system.solution[f].lpNorm<Eigen::Infinity>());
    if (largest < 1e-12) break;
    // A step this small is the last: its point needs no normal equations.
    const bool last = largest < options.step_tolerance;
    bool accepted = false, have_equations = false;
    double decrease = 0;
    for (double t = 1.0; t > 1e-3; t *= 0.5) {
      for (int f = 0; f < frames; ++f) {
        scratch.trial.row(f) = qpos.row(f);
        scratch.step = t * system.solution[f];
        applyColumnStep(model, columns, scratch.step.data(), scratch.trial.row(f).data());
      }
      // The full step is usually taken: assemble its normal equations while its kinematics are
      // at hand rather than running them again after the step is accepted.
      have_equations = t == 1.0 && !last;
      const double trial_cost = evaluateWindow(model, ws, columns, options, temporal, scratch, scratch.trial, frames,
                                               fixed_frames, have_equations ? &trial : nullptr);
      if (trial_cost < cost) {
        decrease = cost - trial_cost;
        cost = trial_cost;
        accepted = true;
        break;
      }
    }
    if (!accepted) break;
    qpos.topRows(frames) = scratch.trial.topRows(frames);
    if (last || decrease <= options.tolerance * cost + options.window_cost_tolerance * frames) break;
    if (have_equations) {
      for (int f = 0; f < frames; ++f) {
        scratch.hessian[f].swap(scratch.trial_hessian[f]);
        scratch.gradient[f].swap(scratch.trial_gradient[f]);
        scratch.temporal_weight[f].swap(scratch.trial_temporal_weight[f]);
        scratch.acceleration_weight[f].swap(scratch.trial_acceleration_weight[f]);
      }
    } else {
      cost = evaluateWindow(model, ws, columns, options, temporal, scratch, qpos, frames, fixed_frames, &current);
    }
  }
  return iterations;
}

}  // namespace

double windowCost(const Model& model, Workspace& ws, const FitColumns& columns, const FastFitOptions& options,
                  const TemporalTerms& temporal, FastScratch& scratch, const QposTrajectory& qpos, int frames,
                  const double* previous, const double* earlier, bool with_gradient) {
  const FixedFrames fixed{previous, earlier};
  const WindowEquations equations{&scratch.hessian, &scratch.gradient, &scratch.temporal_weight,
                                  &scratch.acceleration_weight};
  return evaluateWindow(model, ws, columns, options, temporal, scratch, qpos, frames, fixed,
                        with_gradient ? &equations : nullptr);
}

namespace {

// Some bend joint (a knee, an elbow) lies within straight of zero in some frame of qpos.
bool anyLimbStraight(const Model& model, const QposTrajectory& qpos, int frames, double straight) {
  for (const ScalarJoint& joint : model.scalar_joints) {
    if (!joint.bend) continue;
    for (int f = 0; f < frames; ++f) {
      if (std::abs(qpos(f, joint.qpos)) < straight) return true;
    }
  }
  return false;
}

}  // namespace

int refineSequenceFast(const Model& model, Workspace& ws, const KeypointSequence& keypoints,
                       const FitColumns& columns, const FastFitOptions& options, const TemporalTerms& temporal,
                       FastScratch& scratch, QposTrajectory* qpos, std::vector<int>* iterations,
                       Progress* progress) {
  int with_acceleration = 0;
  const int total = static_cast<int>(qpos->rows());
  const int window = std::min<int>(options.window, static_cast<int>(scratch.targets.size()));
  const int lookahead = std::min(options.lookahead, window - 1);
  Eigen::VectorXd previous, earlier;
  QposTrajectory block;
  for (int start = 0; start < total;) {
    throwIfStopRequested();  // a window takes milliseconds; a sequence of them, minutes
    const int end = std::min(total, start + window);
    const int frames = end - start;
    const int keep = end == total ? frames : std::max(1, frames - lookahead);
    for (int k = 0; k < frames; ++k) {
      observedTargets(model, keypoints, start + k, &scratch.targets[k], options.bridges);
    }
    block = qpos->middleRows(start, frames);
    FixedFrames fixed;
    if (start > 0) fixed.previous = previous.data();
    if (start > 1) fixed.earlier = earlier.data();
    // Second differences only where a limb is straight (in the window's start: the frame pass,
    // or the previous window's result for the frames it looked ahead at): only there does a
    // twist go unseen for frames on end. Elsewhere the first differences smooth as well, and
    // the conjugate gradients would only add time
    // (docs/decisions/2026-12-15-second-differences-near-straight-limbs.md).
    TemporalTerms window_terms = temporal;
    if (!temporal.acceleration_everywhere && !anyLimbStraight(model, block, frames, options.straight_bend)) {
      window_terms.acceleration = 0;
    }
    with_acceleration += window_terms.acceleration > 0;
    const int used = solveWindow(model, ws, columns, options, window_terms, scratch, block, frames, fixed);
    // The frames past keep are solved again by the next window: start it from this window's
    // solution for them, which is already close, rather than from the frame-by-frame result.
    qpos->middleRows(start, frames) = block;
    for (int k = 0; k < keep; ++k) (*iterations)[start + k] = used;
    previous = qpos->row(start + keep - 1).transpose();
    if (start + keep >= 2) earlier = qpos->row(start + keep - 2).transpose();
    start += keep;
    if (progress) progress->update(start);
  }
  return with_acceleration;
}

}  // namespace kinefit::internal
