#include "patch_fit.hpp"

#include <nlopt.hpp>

#include <cmath>

#include "fit_variables.hpp"
#include "temporal_term.hpp"

namespace kinefit {

double patchObjective(const Model& model, Workspace& ws, const std::vector<FrameTargets>& targets,
                      const Eigen::VectorXd& reference, const PatchFitOptions& options, const double* x,
                      const double* previous_x, double* grad) {
  const int frames = static_cast<int>(targets.size());
  const int n = model.variableCount();
  const double scale = 1.0 / frames;
  ws.qpos_start = reference;
  double f = 0;
  for (int k = 0; k < frames; ++k) {
    double* g = grad ? grad + k * n : nullptr;
    f += scale * frameObjective(model, ws, targets[k], options.frame, x + k * n, g);
    if (g) {
      for (int i = 0; i < n; ++i) g[i] *= scale;
    }
  }
  // The paper gives lambda (0.3-0.7) without units; measured on its protocol, lambda per radian
  // makes 2_M far worse than 1b (E 0.20-0.32 rad), while the reference tool's convention,
  // changes in turns (radians / 2 pi), reproduces the paper's figures and ordering.
  const double weight = options.lambda / (2 * M_PI);
  f += weight * temporalTerm(x, frames, n, previous_x, options.temporal_smoothing, weight, grad);
  return f;
}

namespace {

struct PatchContext {
  const Model* model;
  Workspace* ws;
  const std::vector<FrameTargets>* targets;
  const Eigen::VectorXd* reference;
  const PatchFitOptions* options;
  const double* previous_x;
  int evaluations = 0;
};

double nloptPatchObjective(unsigned, const double* x, double* grad, void* data) {
  auto* c = static_cast<PatchContext*>(data);
  ++c->evaluations;
  return patchObjective(*c->model, *c->ws, *c->targets, *c->reference, *c->options, x, c->previous_x, grad);
}

}  // namespace

PatchFitResult fitPatch(const Model& model, Workspace& ws, const std::vector<FrameTargets>& targets,
                        const QposTrajectory& start, const Eigen::VectorXd* previous, const PatchFitOptions& options,
                        QposTrajectory* solved) {
  const int frames = static_cast<int>(targets.size());
  const int n = model.variableCount();
  // One reference orientation for the whole patch, so that differences of the root rotation
  // vectors between frames are (to first order) the root's change of orientation.
  const Eigen::VectorXd reference = previous ? *previous : Eigen::VectorXd(start.row(0).transpose());
  std::vector<double> x(frames * n), lower(frames * n), upper(frames * n), previous_x;
  for (int k = 0; k < frames; ++k) {
    qposToVariablesAround(model, start.row(k).transpose(), reference, x.data() + k * n);
    variableBounds(model, lower.data() + k * n, upper.data() + k * n);
  }
  if (previous) {
    previous_x.resize(n);
    qposToVariablesAround(model, *previous, reference, previous_x.data());
  }

  nlopt::opt solver(nlopt::LD_SLSQP, frames * n);
  PatchContext context{&model, &ws, &targets, &reference, &options, previous ? previous_x.data() : nullptr};
  solver.set_min_objective(nloptPatchObjective, &context);
  solver.set_lower_bounds(lower);
  solver.set_upper_bounds(upper);
  solver.set_ftol_abs(options.ftol_abs);
  solver.set_xtol_abs(options.frame.xtol_abs);
  solver.set_maxeval(options.max_evaluations);

  PatchFitResult result;
  double f = 0;
  try {
    const nlopt::result r = solver.optimize(x, f);
    result.status = r == nlopt::MAXEVAL_REACHED ? "maxeval_reached" : r == nlopt::XTOL_REACHED ? "xtol_reached"
                    : r == nlopt::FTOL_REACHED  ? "ftol_reached"    : "success";
  } catch (const nlopt::roundoff_limited&) {
    result.status = "roundoff_limited";
  } catch (const std::exception&) {
    result.status = "failure";
  }
  result.evaluations = context.evaluations;
  result.objective = patchObjective(model, ws, targets, reference, options, x.data(),
                                    previous ? previous_x.data() : nullptr, nullptr);
  solved->resize(frames, model.mj->nq);
  Eigen::VectorXd q;
  for (int k = 0; k < frames; ++k) {
    variablesToQpos(model, reference, x.data() + k * n, &q);
    q.segment<3>(model.root_qpos) = start.row(k).segment<3>(model.root_qpos).transpose();
    solved->row(k) = q.transpose();
  }
  return result;
}

}  // namespace kinefit
