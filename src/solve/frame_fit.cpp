#include "solve/frame_fit.hpp"

#include <nlopt.hpp>

#include <vector>

#include "solve/fit_variables.hpp"

namespace kinefit::internal {

double frameObjective(const Model& model, Workspace& ws, const FrameTargets& targets,
                      const FrameFitOptions& options, const double* x, double* grad) {
  variablesToQpos(model, ws.qpos_start, x, &ws.qpos);
  updateKinematics(model, ws);
  if (grad) {
    updateLinkJacobians(model, ws);
    ws.grad_dof.setZero();
  }
  double f = linkDirectionLoss(model, ws, targets, options.angle_smoothing, grad ? &ws.grad_dof : nullptr);

  const mjModel* m = model.mj.get();
  const size_t n_joints = model.scalar_joints.size();
  if (options.neutral_weight > 0 && n_joints > 0) {
    const double w = options.neutral_weight / n_joints;
    for (const ScalarJoint& sj : model.scalar_joints) {
      const double d = ws.qpos[sj.qpos] - m->qpos0[sj.qpos];
      f += w * d * d;
      if (grad) ws.grad_dof[sj.dof] += 2 * w * d;
    }
  }
  if (grad) tangentToVariableGradient(model, x, ws.grad_dof, grad);
  return f;
}

namespace {

struct ObjectiveContext {
  const Model* model;
  Workspace* ws;
  const FrameTargets* targets;
  const FrameFitOptions* options;
  int evaluations = 0;
};

double nloptObjective(unsigned n, const double* x, double* grad, void* data) {
  (void)n;
  auto* context = static_cast<ObjectiveContext*>(data);
  ++context->evaluations;
  return frameObjective(*context->model, *context->ws, *context->targets, *context->options, x, grad);
}

const char* resultName(nlopt::result result) {
  switch (result) {
    case nlopt::SUCCESS: return "success";
    case nlopt::STOPVAL_REACHED: return "stopval_reached";
    case nlopt::FTOL_REACHED: return "ftol_reached";
    case nlopt::XTOL_REACHED: return "xtol_reached";
    case nlopt::MAXEVAL_REACHED: return "maxeval_reached";
    case nlopt::MAXTIME_REACHED: return "maxtime_reached";
    default: return "failure";
  }
}

}  // namespace

FrameFitResult fitFrame(const Model& model, Workspace& ws, const FrameTargets& targets,
                        const Eigen::VectorXd& qpos_start, const FrameFitOptions& options,
                        Eigen::VectorXd* qpos_out) {
  FrameFitResult result;
  ws.qpos_start = qpos_start;
  if (targets.empty()) {
    *qpos_out = qpos_start;
    ws.qpos = qpos_start;
    updateKinematics(model, ws);
    result.status = "empty";
    return result;
  }
  const int n = model.variableCount();
  std::vector<double> x(n), lower(n), upper(n);
  qposToVariables(model, qpos_start, x.data());
  variableBounds(model, lower.data(), upper.data());

  nlopt::opt solver(nlopt::LD_SLSQP, n);
  ObjectiveContext context{&model, &ws, &targets, &options};
  solver.set_min_objective(nloptObjective, &context);
  solver.set_lower_bounds(lower);
  solver.set_upper_bounds(upper);
  solver.set_ftol_abs(options.ftol_abs);
  solver.set_xtol_abs(options.xtol_abs);
  solver.set_maxeval(options.max_evaluations);

  double f = 0;
  try {
    result.status = resultName(solver.optimize(x, f));
  } catch (const nlopt::roundoff_limited&) {
    // SLSQP reports this when the loss cannot decrease further in floating point: x is the best
    // point found, which is what we want.
    result.status = "roundoff_limited";
  } catch (const std::exception&) {
    result.status = "failure";
  }
  result.evaluations = context.evaluations;
  result.loss = frameObjective(model, ws, targets, options, x.data(), nullptr);
  result.mean_angle = meanLinkAngle(model, ws, targets);
  *qpos_out = ws.qpos;
  return result;
}

}  // namespace kinefit::internal
