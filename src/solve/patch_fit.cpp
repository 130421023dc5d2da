#include "solve/patch_fit.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "solve/fit_variables.hpp"
#include "solve/temporal_term.hpp"

namespace kinefit::internal {

double patchObjective(const Model& model, Workspace& ws, const std::vector<FrameTargets>& targets,
                      const Eigen::VectorXd& reference, const PatchFitOptions& options, const double* x,
                      const double* previous_x, const double* next_x, double* grad) {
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
  // The paper gives lambda (0.3-0.7) without units. Per radian it makes 2_M far worse than 1b
  // on the paper's protocol; the reference tool's convention, changes in turns (radians / 2 pi),
  // reproduces the paper's figures and ordering (docs/decisions/2026-12-14-2m-lambda-per-turn.md).
  const double weight = options.lambda / (2 * M_PI);
  f += weight * temporalTerm(x, frames, n, previous_x, next_x, options.temporal_smoothing, weight, grad);
  return f;
}

namespace {

// SLSQP's view of the patch: the entries idx of the full variables x (all of them for the joint
// solve, one block for a block solve), the objective multiplied by scale.
struct PatchContext {
  const Model* model;
  Workspace* ws;
  const std::vector<FrameTargets>* targets;
  const Eigen::VectorXd* reference;
  const PatchFitOptions* options;
  const double* previous_x;
  const double* next_x;
  std::vector<double>* x;
  const std::vector<int>* idx;  // null: y is x itself
  double scale = 1;
  std::vector<double> grad;     // full gradient scratch for block solves
  int evaluations = 0;
};

double nloptPatchObjective(unsigned, const double* y, double* g, void* data) {
  auto* c = static_cast<PatchContext*>(data);
  ++c->evaluations;
  if (!c->idx) {
    const double f =
        patchObjective(*c->model, *c->ws, *c->targets, *c->reference, *c->options, y, c->previous_x, c->next_x, g);
    if (g && c->scale != 1) {
      for (size_t i = 0; i < c->x->size(); ++i) g[i] *= c->scale;
    }
    return c->scale * f;
  }
  const std::vector<int>& idx = *c->idx;
  for (size_t i = 0; i < idx.size(); ++i) (*c->x)[idx[i]] = y[i];
  const double f = patchObjective(*c->model, *c->ws, *c->targets, *c->reference, *c->options, c->x->data(),
                                  c->previous_x, c->next_x, g ? c->grad.data() : nullptr);
  if (g) {
    for (size_t i = 0; i < idx.size(); ++i) g[i] = c->scale * c->grad[idx[i]];
  }
  return c->scale * f;
}

// Runs SLSQP on the entries idx of x (all of x when idx is null) within [lower, upper]; returns
// NLopt's result as text and adds the evaluations to *evaluations.
std::string solveSlsqp(PatchContext& context, const std::vector<double>& lower, const std::vector<double>& upper,
                       double ftol_abs, int* evaluations) {
  std::vector<double>& x = *context.x;
  std::vector<double> y, lo, up;
  if (context.idx) {
    for (int i : *context.idx) {
      y.push_back(x[i]);
      lo.push_back(lower[i]);
      up.push_back(upper[i]);
    }
    context.grad.resize(x.size());
  } else {
    y = x;
    lo = lower;
    up = upper;
  }
  nlopt::opt solver(nlopt::LD_SLSQP, static_cast<unsigned>(y.size()));
  solver.set_min_objective(nloptPatchObjective, &context);
  solver.set_lower_bounds(lo);
  solver.set_upper_bounds(up);
  solver.set_ftol_abs(ftol_abs * context.scale);
  solver.set_xtol_abs(context.options->frame.xtol_abs);
  solver.set_maxeval(context.options->max_evaluations);
  std::string status;
  double f = 0;
  try {
    const nlopt::result r = solver.optimize(y, f);
    status = r == nlopt::MAXEVAL_REACHED ? "maxeval_reached" : r == nlopt::XTOL_REACHED ? "xtol_reached"
             : r == nlopt::FTOL_REACHED  ? "ftol_reached"    : "success";
  } catch (const nlopt::roundoff_limited&) {
    status = "roundoff_limited";
  } catch (const std::exception&) {
    status = "failure";
  }
  // NLopt leaves its best point in y.
  if (context.idx) {
    for (size_t i = 0; i < y.size(); ++i) x[(*context.idx)[i]] = y[i];
  } else {
    x = y;
  }
  *evaluations += context.evaluations;
  context.evaluations = 0;
  return status;
}

}  // namespace

std::vector<std::vector<int>> patchVariableBlocks(const Model& model) {
  const mjModel* m = model.mj.get();
  const int n = model.variableCount();
  std::vector<int> body(n, model.root_body);
  for (size_t j = 0; j < model.scalar_joints.size(); ++j) body[3 + j] = m->jnt_bodyid[model.scalar_joints[j].joint];
  // Leaf bodies below each body: a subtree with more than one leaf branches.
  std::vector<int> children(m->nbody, 0), leaves(m->nbody, 0);
  for (int b = 1; b < m->nbody; ++b) ++children[m->body_parentid[b]];
  for (int b = m->nbody - 1; b >= 1; --b) {  // MuJoCo orders parents before children
    if (children[b] == 0) leaves[b] = 1;
    leaves[m->body_parentid[b]] += leaves[b];
  }
  std::vector<char> trunk(n);
  for (int i = 0; i < n; ++i) trunk[i] = i < 3 || body[i] == model.root_body || leaves[body[i]] > 1;
  // Union of the non-trunk joints that move a common link (a joint moves a link when either end
  // lies in the joint's subtree).
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  for (const std::vector<SiteLink>* links : {&model.local_links, &model.global_links}) {
    for (const SiteLink& link : *links) {
      int first = -1;
      for (int i = 0; i < n; ++i) {
        if (trunk[i]) continue;
        if (!inBodySubtree(m, m->site_bodyid[link.site_from], body[i]) &&
            !inBodySubtree(m, m->site_bodyid[link.site_to], body[i])) {
          continue;
        }
        if (first < 0) first = i;
        parent[find(i)] = find(first);
      }
    }
  }
  std::vector<std::vector<int>> blocks(1);
  std::vector<int> block_of_root(n, -1);
  for (int i = 0; i < n; ++i) {
    if (trunk[i]) {
      blocks[0].push_back(i);
      continue;
    }
    int& b = block_of_root[find(i)];
    if (b < 0) {
      b = static_cast<int>(blocks.size());
      blocks.emplace_back();
    }
    blocks[b].push_back(i);
  }
  return blocks;
}

PatchFitResult fitPatch(const Model& model, Workspace& ws, const std::vector<FrameTargets>& targets,
                        const QposTrajectory& start, const Eigen::VectorXd* previous, const Eigen::VectorXd* next,
                        const PatchFitOptions& options, QposTrajectory* solved) {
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
  std::vector<double> next_x;
  if (next) {
    next_x.resize(n);
    qposToVariablesAround(model, *next, reference, next_x.data());
  }
  const double* nx = next ? next_x.data() : nullptr;

  const double* px = previous ? previous_x.data() : nullptr;
  PatchFitResult result;
  PatchContext context{&model, &ws, &targets, &reference, &options, px, nx, &x, nullptr, 1.0, {}, 0};

  // Block sweeps: SLSQP over one block of variables (in every frame of the patch) at a time, the
  // others held, until a sweep lowers the objective by less than block_ftol_abs.
  if (options.block_sweeps > 0) {
    std::vector<std::vector<int>> blocks;
    for (const std::vector<int>& frame_block : patchVariableBlocks(model)) {
      blocks.emplace_back();
      for (int k = 0; k < frames; ++k) {
        for (int i : frame_block) blocks.back().push_back(k * n + i);
      }
    }
    double before = patchObjective(model, ws, targets, reference, options, x.data(), px, nx, nullptr);
    for (int sweep = 0; sweep < options.block_sweeps; ++sweep) {
      for (const std::vector<int>& block : blocks) {
        context.idx = &block;
        solveSlsqp(context, lower, upper, options.block_ftol_abs, &result.evaluations);
      }
      const double after = patchObjective(model, ws, targets, reference, options, x.data(), px, nx, nullptr);
      const bool settled = before - after < options.block_ftol_abs;
      before = after;
      if (settled) break;
    }
    context.idx = nullptr;
  }

  // The joint solve, its objective scaled so that the first (steepest-descent) step is about
  // initial_step long.
  if (options.initial_step > 0) {
    std::vector<double> g(frames * n);
    patchObjective(model, ws, targets, reference, options, x.data(), px, nx, g.data());
    double largest = 0;
    for (double v : g) largest = std::max(largest, std::abs(v));
    if (largest > 0) context.scale = options.initial_step / largest;
  }
  result.status = solveSlsqp(context, lower, upper, options.ftol_abs, &result.evaluations);
  result.objective = patchObjective(model, ws, targets, reference, options, x.data(), px, nx, nullptr);
  solved->resize(frames, model.mj->nq);
  Eigen::VectorXd q;
  for (int k = 0; k < frames; ++k) {
    variablesToQpos(model, reference, x.data() + k * n, &q);
    q.segment<3>(model.root_qpos) = start.row(k).segment<3>(model.root_qpos).transpose();
    solved->row(k) = q.transpose();
  }
  return result;
}

}  // namespace kinefit::internal
