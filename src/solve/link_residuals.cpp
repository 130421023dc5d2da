#include "solve/link_residuals.hpp"

#include "model/motion_axes.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "model/so3.hpp"
#include "model/observable_joints.hpp"
#include "model/workspace.hpp"

namespace kinefit::internal {

FitColumns fitColumns(const Model& model) {
  FitColumns columns;
  const double inf = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    columns.dofs.push_back(model.root_dof + 3 + k);
    columns.qpos.push_back(-1);
    columns.lower.push_back(-inf);
    columns.upper.push_back(inf);
  }
  for (int j : model.observable_joints) {
    const ScalarJoint& sj = model.scalar_joints[j];
    columns.dofs.push_back(sj.dof);
    columns.qpos.push_back(sj.qpos);
    columns.lower.push_back(sj.lower);
    columns.upper.push_back(sj.upper);
  }
  return columns;
}

void applyColumnStep(const Model& model, const FitColumns& columns, const double* step, double* qpos) {
  const Eigen::Quaterniond root = quaternionFromWxyz(qpos + model.root_qpos + 3);
  quaternionToWxyz((root * expQuaternion(Eigen::Vector3d(step[0], step[1], step[2]))).normalized(),
                   qpos + model.root_qpos + 3);
  for (int c = 3; c < columns.size(); ++c) {
    double& q = qpos[columns.qpos[c]];
    q = std::clamp(q + step[c], columns.lower[c], columns.upper[c]);
  }
}

void columnChange(const Model& model, const FitColumns& columns, const double* a, const double* b, double* change) {
  const Eigen::Quaterniond qa = quaternionFromWxyz(a + model.root_qpos + 3);
  const Eigen::Quaterniond qb = quaternionFromWxyz(b + model.root_qpos + 3);
  const Eigen::Vector3d rotation = logQuaternion(qa.conjugate() * qb);
  for (int k = 0; k < 3; ++k) change[k] = rotation[k];
  for (int c = 3; c < columns.size(); ++c) change[c] = b[columns.qpos[c]] - a[columns.qpos[c]];
}

bool heldAtBound(const FitColumns& columns, const double* qpos, int c, double gradient) {
  if (c < 3) return false;
  const double q = qpos[columns.qpos[c]];
  return (q <= columns.lower[c] + 1e-12 && gradient > 0) || (q >= columns.upper[c] - 1e-12 && gradient < 0);
}

ResidualBuffers::ResidualBuffers(const Model& model, const FitColumns& columns) {
  const int links = static_cast<int>(model.local_links.size() + model.global_links.size());
  const int max_rows = 3 * links + 2 * columns.size();  // links, the neutral pull, the prior
  r = Eigen::VectorXd::Zero(max_rows);
  J = Eigen::MatrixXd::Zero(max_rows, columns.size());
  link_jac = Eigen::MatrixXd::Zero(3, columns.size());
  link_rows = Eigen::Matrix3Xd::Zero(3, columns.size());
  const mjModel* m = model.mj.get();
  // A dof moves a site when its body is the site's body or one of its ancestors.
  auto moves = [m](int dof, int site) {
    for (int body = m->site_bodyid[site]; body > 0; body = m->body_parentid[body]) {
      if (m->dof_bodyid[dof] == body) return true;
    }
    return false;
  };
  auto touched = [&](const std::vector<SiteLink>& links, std::vector<std::vector<int>>* out,
                     std::vector<std::vector<char>>* which) {
    out->resize(links.size());
    which->resize(links.size());
    for (size_t i = 0; i < links.size(); ++i) {
      for (int c = 0; c < columns.size(); ++c) {
        const char sites = (moves(columns.dofs[c], links[i].site_to) ? kMovesTo : 0) |
                           (moves(columns.dofs[c], links[i].site_from) ? kMovesFrom : 0);
        if (!sites) continue;
        (*out)[i].push_back(c);
        (*which)[i].push_back(sites);
      }
    }
  };
  // Which sites each touched column moves (kMovesTo | kMovesFrom), for the split below.
  std::vector<std::vector<char>> local_moves, global_moves;
  touched(model.local_links, &local_columns, &local_moves);
  touched(model.global_links, &global_columns, &global_moves);
  local_sees.resize(model.local_links.size());
  for (size_t i = 0; i < model.local_links.size(); ++i) {
    for (size_t k = 0; k < local_columns[i].size(); ++k) {
      const char sites = local_moves[i][k];
      const int jnt = m->dof_jntid[columns.dofs[local_columns[i][k]]];
      const int site = sites == kMovesTo ? model.local_links[i].site_to : model.local_links[i].site_from;
      const bool through_site = sites != (kMovesTo | kMovesFrom) && m->jnt_type[jnt] == mjJNT_HINGE &&
                                m->site_bodyid[site] == m->jnt_bodyid[jnt] &&
                                (Eigen::Map<const Eigen::Vector3d>(m->site_pos + 3 * site) -
                                 Eigen::Map<const Eigen::Vector3d>(m->jnt_pos + 3 * jnt)).norm() < 1e-9;
      local_sees[i].push_back(!through_site);
    }
  }
  seen.assign(columns.size(), 0);
  std::vector<int> column_of_dof(m->nv, -1);
  for (int c = 0; c < columns.size(); ++c) column_of_dof[columns.dofs[c]] = c;
  column_parent.assign(columns.size(), -1);
  bool parents_first = true;
  for (int c = 0; c < columns.size(); ++c) {
    for (int dof = m->dof_parentid[columns.dofs[c]]; dof >= 0; dof = m->dof_parentid[dof]) {
      if (column_of_dof[dof] < 0) continue;
      column_parent[c] = column_of_dof[dof];
      break;
    }
    parents_first = parents_first && column_parent[c] < c;
  }
  // A link's shared columns go to the tree pass only when they are exactly the chain above the
  // deepest of them (always, for columns in MuJoCo's dof order); otherwise (the contact stage's
  // columns put the root translation after its rotation) they stay with the link, where each
  // turns the link vector itself.
  auto split = [&](const std::vector<std::vector<int>>& link_columns, const std::vector<std::vector<char>>& moves,
                   std::vector<LinkSplit>* out) {
    out->resize(link_columns.size());
    for (size_t i = 0; i < link_columns.size(); ++i) {
      LinkSplit& ls = (*out)[i];
      std::vector<int> shared;
      for (size_t a = 0; a < link_columns[i].size(); ++a) {
        if (moves[i][a] == (kMovesTo | kMovesFrom)) shared.push_back(link_columns[i][a]);
      }
      std::vector<int> chain;
      if (!shared.empty()) {
        for (int c = shared.back(); c >= 0; c = column_parent[c]) chain.push_back(c);
        std::reverse(chain.begin(), chain.end());
      }
      const bool tree = parents_first && chain == shared;
      if (tree && !shared.empty()) ls.shared_last = shared.back();
      for (size_t a = 0; a < link_columns[i].size(); ++a) {
        if (tree && moves[i][a] == (kMovesTo | kMovesFrom)) continue;
        ls.single.push_back(link_columns[i][a]);
        ls.single_moves.push_back(moves[i][a]);
      }
    }
  };
  split(local_columns, local_moves, &local_split);
  split(global_columns, global_moves, &global_split);
  subtree_metric.assign(columns.size(), Eigen::Matrix3d::Zero());
  subtree_gradient = Eigen::Matrix3Xd::Zero(3, columns.size());
  column_turns.resize(columns.size());
  for (int c = 0; c < columns.size(); ++c) column_turns[c] = dofTurns(m, columns.dofs[c]);
  column_axis = Eigen::Matrix3Xd::Zero(3, columns.size());
  column_anchor = Eigen::Matrix3Xd::Zero(3, columns.size());
}

namespace {

// One link's residual e = u - v at ws's kinematics, its Huber cost and its IRLS row weight;
// false when the link has no direction (its sites coincide).
struct LinkResidual {
  Eigen::Vector3d u, e;  // the model's unit link vector; u minus the observed one
  double length = 0;     // |m|, the model link's length
  double cost = 0;       // 0.5 * weight * rho(|e|)
  double row_weight = 0; // sqrt of the weight of the quadratic model at e
};

bool linkResidual(const Workspace& ws, const SiteLink& link, const Eigen::Vector3d& target, double weight,
                  double huber, LinkResidual* r) {
  if (!modelLinkVector(ws, link, &r->u, &r->length)) return false;
  r->e = r->u - target;
  const double s = r->e.norm();
  const bool outlier = huber > 0 && s > huber;
  r->cost = 0.5 * weight * (outlier ? 2 * huber * s - huber * huber : s * s);
  // Iteratively reweighted least squares: beyond the Huber threshold the residual's weight
  // falls as huber / s, which makes the quadratic model match rho's slope.
  r->row_weight = std::sqrt(weight * (outlier ? huber / s : 1.0));
  return true;
}

// Link i's weight in its term set: the set's, times the link's factor (link_weight, empty: 1),
// lowered for a link that is not a bone.
double linkWeight(const std::vector<SiteLink>& links, const std::vector<double>& link_weight, size_t i,
                  double weight, const ResidualOptions& options) {
  if (!link_weight.empty()) weight *= link_weight[i];
  return links[i].bone ? weight : weight * options.unsteady_link_weight;
}

double addLinks(const std::vector<SiteLink>& links, const std::vector<double>& link_weight,
                const std::vector<Eigen::Vector3d>& targets, const std::vector<char>& present, double weight,
                const Workspace& ws, const FitColumns& columns, const ResidualOptions& options,
                ResidualBuffers* buffers) {
  double cost = 0;
  LinkResidual lr;
  for (size_t i = 0; i < links.size(); ++i) {
    if (!present[i]) continue;
    const SiteLink& link = links[i];
    const double w = linkWeight(links, link_weight, i, weight, options);
    if (!linkResidual(ws, link, targets[i], w, options.huber, &lr)) continue;
    cost += lr.cost;
    if (!buffers) continue;
    const Eigen::Vector3d& u = lr.u;
    const double row_weight = lr.row_weight, length = lr.length;
    const int row = buffers->rows;
    buffers->r.segment<3>(row) = row_weight * lr.e;
    const auto& jac_to = ws.site_jac[link.site_to];
    const auto& jac_from = ws.site_jac[link.site_from];
    for (int c = 0; c < columns.size(); ++c) {
      buffers->link_jac.col(c) = jac_to.col(columns.dofs[c]) - jac_from.col(columns.dofs[c]);
    }
    // du/dm = (I - u u^T) / |m|
    const Eigen::Matrix3d projector = (Eigen::Matrix3d::Identity() - u * u.transpose()) * (row_weight / length);
    buffers->J.middleRows<3>(row).noalias() = projector * buffers->link_jac;
    buffers->rows += 3;
  }
  return cost;
}

// One set of links' share of the normal equations (lower triangle of hessian only). With w a
// link's row weight: a column that turns both of a link's sites turns the link vector m
// itself, its Jacobian row is (w / |m|) (a x m), already orthogonal to u, and two such columns
// c, d give w^2 (a_c . a_d - (a_c . u)(a_d . u)) = a_c^T w^2 (I - u u^T) a_d. Those pairs are
// summed over links once, in linkNormalEquations' tree pass, from each link's metric
// w^2 (I - u u^T) filed under the deepest column of its shared chain; only the other columns
// (those that move one site, below the sites' common ancestor) are assembled here, pair by pair.
double addLinkNormalEquations(const std::vector<SiteLink>& links, const std::vector<double>& link_weight,
                              const std::vector<ResidualBuffers::LinkSplit>& splits,
                              const std::vector<Eigen::Vector3d>& targets, const std::vector<char>& present,
                              double weight, const Workspace& ws, const ResidualOptions& options,
                              ResidualBuffers& buffers, Eigen::MatrixXd* hessian, Eigen::VectorXd* gradient) {
  double cost = 0;
  LinkResidual lr;
  Eigen::Matrix3Xd& rows = buffers.link_rows;
  for (size_t i = 0; i < links.size(); ++i) {
    if (!present[i]) continue;
    const SiteLink& link = links[i];
    const double w = linkWeight(links, link_weight, i, weight, options);
    if (!linkResidual(ws, link, targets[i], w, options.huber, &lr)) continue;
    cost += lr.cost;
    if (!hessian) continue;
    const Eigen::Vector3d& u = lr.u;
    const double scale = lr.row_weight / lr.length;
    const Eigen::Vector3d residual = lr.row_weight * lr.e;
    const Eigen::Vector3d m = lr.length * u;
    const ResidualBuffers::LinkSplit& split = splits[i];
    if (split.shared_last >= 0) {
      buffers.subtree_metric[split.shared_last] +=
          (lr.row_weight * lr.row_weight) * (Eigen::Matrix3d::Identity() - u * u.transpose());
      buffers.subtree_gradient.col(split.shared_last) += scale * m.cross(residual);
    }
    // The columns assembled here: dm/dq = +-(a x (p - anchor)) for a rotation that moves one
    // site, +-a for a translation; a x m and 0 for one that moves both (left out of the tree
    // pass); Jacobian rows (w / |m|) (I - u u^T) dm/dq.
    const Eigen::Map<const Eigen::Vector3d> to(ws.data->site_xpos + 3 * link.site_to);
    const Eigen::Map<const Eigen::Vector3d> from(ws.data->site_xpos + 3 * link.site_from);
    const int k = static_cast<int>(split.single.size());
    for (int a = 0; a < k; ++a) {
      const int c = split.single[a];
      const auto axis = buffers.column_axis.col(c);
      const char sites = split.single_moves[a];
      Eigen::Vector3d dm;
      if (sites == (ResidualBuffers::kMovesTo | ResidualBuffers::kMovesFrom)) {
        if (buffers.column_turns[c]) dm = axis.cross(m);
        else dm.setZero();
      } else {
        const bool moves_to = sites == ResidualBuffers::kMovesTo;
        dm = buffers.column_turns[c] ? Eigen::Vector3d(axis.cross((moves_to ? to : from) - buffers.column_anchor.col(c)))
                                     : Eigen::Vector3d(axis);
        if (!moves_to) dm = -dm;
      }
      rows.col(a) = scale * (dm - u * u.dot(dm));
    }
    for (int a = 0; a < k; ++a) {
      const int ca = split.single[a];
      const Eigen::Vector3d row_a = rows.col(a);
      (*gradient)[ca] += row_a.dot(residual);
      for (int b = 0; b <= a; ++b) (*hessian)(ca, split.single[b]) += row_a.dot(rows.col(b));
      // With a shared column d: row_a . (w / |m|)(a_d x m) = a_d . (w / |m|)(m x row_a). The
      // shared chain lies above every single column, so (ca, d) is in the lower triangle.
      if (split.shared_last < 0) continue;
      const Eigen::Vector3d q = scale * m.cross(row_a);
      for (int d = split.shared_last; d >= 0; d = buffers.column_parent[d]) {
        if (buffers.column_turns[d]) (*hessian)(ca, d) += buffers.column_axis.col(d).dot(q);
      }
    }
  }
  return cost;
}

// The shared columns' pairs, summed over links: for d on the chain above c (and d = c),
// H(c, d) += a_c^T M(c) a_d with M(c) the metric of every link whose shared chain ends at or
// below c, and g(c) += a_c . t(c) likewise. Children come after their parents, so a backward
// sweep completes each column's sums before handing them to its parent.
void addSharedColumns(ResidualBuffers& buffers, Eigen::MatrixXd* hessian, Eigen::VectorXd* gradient) {
  const int n = static_cast<int>(buffers.column_parent.size());
  for (int c = n - 1; c >= 0; --c) {
    const int parent = buffers.column_parent[c];
    if (buffers.column_turns[c]) {
      const auto axis = buffers.column_axis.col(c);
      const Eigen::Vector3d v = buffers.subtree_metric[c] * axis;
      (*gradient)[c] += axis.dot(buffers.subtree_gradient.col(c));
      for (int d = c; d >= 0; d = buffers.column_parent[d]) {
        if (buffers.column_turns[d]) (*hessian)(c, d) += v.dot(buffers.column_axis.col(d));
      }
    }
    if (parent >= 0) {
      buffers.subtree_metric[parent] += buffers.subtree_metric[c];
      buffers.subtree_gradient.col(parent) += buffers.subtree_gradient.col(c);
    }
  }
}

// The prior's terms 0.5 w_a (q_a - target_a)^2 of the fitted joints: one call per term with the
// column, sqrt(w) and the weighted residual sqrt(w) d, after adding the cost. Only the columns
// that a present local link of targets sees (buffers.local_sees) get the prior.
template <typename AddTerm>
double priorTerms(const ResidualOptions& options, const FitColumns& columns, const Eigen::VectorXd& qpos,
                  const FrameTargets& targets, ResidualBuffers* buffers, AddTerm add_term) {
  double cost = 0;
  if (options.prior_weight.size() == 0) return cost;
  std::vector<char>& seen = buffers->seen;
  std::fill(seen.begin(), seen.end(), 0);
  for (size_t i = 0; i < buffers->local_columns.size() && i < targets.local_present.size(); ++i) {
    if (!targets.local_present[i]) continue;
    for (size_t k = 0; k < buffers->local_columns[i].size(); ++k) {
      if (buffers->local_sees[i][k]) seen[buffers->local_columns[i][k]] = 1;
    }
  }
  for (int c = 3; c < columns.size(); ++c) {
    const int a = columns.qpos[c];
    const double w = options.prior_weight[a];
    if (!(w > 0) || !seen[c]) continue;
    const double d = qpos[a] - options.prior_target[a];
    cost += 0.5 * w * d * d;
    add_term(c, std::sqrt(w), std::sqrt(w) * d);
  }
  return cost;
}

}  // namespace

double linkNormalEquations(const Model& model, const Workspace& ws, const FrameTargets& targets,
                           const FitColumns& columns, const ResidualOptions& options, ResidualBuffers* buffers,
                           Eigen::MatrixXd* hessian, Eigen::VectorXd* gradient) {
  if (hessian) {
    // Only the lower triangle is accumulated; the upper one is copied from it at the end.
    for (int c = 0; c < columns.size(); ++c) hessian->col(c).tail(columns.size() - c).setZero();
    gradient->setZero();
  }
  if (hessian) {
    dofMotionAxes(model.mj.get(), ws.data.get(), columns.dofs, &buffers->column_axis, &buffers->column_anchor);
    for (Eigen::Matrix3d& metric : buffers->subtree_metric) metric.setZero();
    buffers->subtree_gradient.setZero();
  }
  double cost = 0;
  if (targets.local_count > 0) {
    cost += addLinkNormalEquations(model.local_links, options.local_link_weight, buffers->local_split, targets.local,
                                   targets.local_present, 1.0 / targets.local_count, ws, options, *buffers, hessian,
                                   gradient);
  }
  if (targets.global_count > 0) {
    cost += addLinkNormalEquations(model.global_links, options.global_link_weight, buffers->global_split,
                                   targets.global, targets.global_present, 1.0 / targets.global_count, ws, options,
                                   *buffers, hessian, gradient);
  }
  if (hessian) addSharedColumns(*buffers, hessian, gradient);
  if (options.neutral_weight > 0) {
    const mjModel* m = model.mj.get();
    for (int c = 3; c < columns.size(); ++c) {
      const double d = ws.qpos[columns.qpos[c]] - m->qpos0[columns.qpos[c]];
      cost += 0.5 * options.neutral_weight * d * d;
      if (!hessian) continue;
      (*hessian)(c, c) += options.neutral_weight;
      (*gradient)[c] += options.neutral_weight * d;
    }
  }
  cost += priorTerms(options, columns, ws.qpos, targets, buffers, [&](int c, double root_w, double r) {
    if (!hessian) return;
    (*hessian)(c, c) += root_w * root_w;
    (*gradient)[c] += root_w * r;
  });
  if (hessian) {
    for (int a = 0; a < columns.size(); ++a) {
      for (int b = 0; b < a; ++b) (*hessian)(b, a) = (*hessian)(a, b);
    }
  }
  return cost;
}

double linkResiduals(const Model& model, const Workspace& ws, const FrameTargets& targets, const FitColumns& columns,
                     const ResidualOptions& options, ResidualBuffers* buffers) {
  if (buffers) buffers->rows = 0;
  double cost = 0;
  if (targets.local_count > 0) {
    cost += addLinks(model.local_links, options.local_link_weight, targets.local, targets.local_present,
                     1.0 / targets.local_count, ws, columns, options, buffers);
  }
  if (targets.global_count > 0) {
    cost += addLinks(model.global_links, options.global_link_weight, targets.global, targets.global_present,
                     1.0 / targets.global_count, ws, columns, options, buffers);
  }
  if (options.neutral_weight > 0) {
    const mjModel* m = model.mj.get();
    const double w = std::sqrt(options.neutral_weight);
    for (int c = 3; c < columns.size(); ++c) {
      const double d = ws.qpos[columns.qpos[c]] - m->qpos0[columns.qpos[c]];
      cost += 0.5 * options.neutral_weight * d * d;
      if (!buffers) continue;
      const int row = buffers->rows++;
      buffers->r[row] = w * d;
      buffers->J.row(row).setZero();
      buffers->J(row, c) = w;
    }
  }
  // Without buffers (a cost alone) the prior still needs to know which columns the frame sees.
  std::unique_ptr<ResidualBuffers> own;
  if (!buffers && options.prior_weight.size() > 0) own = std::make_unique<ResidualBuffers>(model, columns);
  cost += priorTerms(options, columns, ws.qpos, targets, buffers ? buffers : own.get(), [&](int c, double root_w, double r) {
    if (!buffers) return;
    const int row = buffers->rows++;
    buffers->r[row] = r;
    buffers->J.row(row).setZero();
    buffers->J(row, c) = root_w;
  });
  return cost;
}

void setJointPrior(const Model& model, double noise, ResidualOptions* options) {
  const mjModel* m = model.mj.get();
  const double link_weight = 1.0 / std::max<size_t>(model.layout_local_links, 1);
  options->prior_weight.resize(0);
  options->prior_target.resize(0);
  for (const ScalarJoint& joint : model.scalar_joints) {
    const double stiffness = m->jnt_stiffness[joint.joint];
    const double half_range = 0.5 * (joint.upper - joint.lower);  // inf when not limited
    double belief = 0, target = 0;  // within belief of target
    if (stiffness > 0) {
      belief = 1 / std::sqrt(stiffness);
      target = m->qpos_spring[joint.qpos];
    } else if (!joint.bend && std::isfinite(half_range) && half_range > 0) {
      belief = half_range;
      target = m->qpos0[joint.qpos];
    } else {
      continue;
    }
    if (options->prior_weight.size() == 0) {
      options->prior_weight = Eigen::VectorXd::Zero(m->nq);
      options->prior_target = Eigen::Map<const Eigen::VectorXd>(m->qpos0, m->nq);
    }
    options->prior_weight[joint.qpos] = link_weight * noise * noise / (belief * belief);
    options->prior_target[joint.qpos] = target;
  }
}

void setLinkLengthWeights(const Model& model, Workspace& ws, double noise, ResidualOptions* options) {
  const mjModel* m = model.mj.get();
  ws.qpos = Eigen::Map<const Eigen::VectorXd>(m->qpos0, m->nq);
  updateSitePositions(model, ws);
  // The mean length and the normalisation count the layout's links (the first `own`); bridges
  // are weighed on the same scale.
  auto weigh = [&](const std::vector<SiteLink>& links, size_t own, std::vector<double>* weights) {
    weights->assign(links.size(), 1.0);
    double sum = 0;
    Eigen::Vector3d unit;
    for (size_t i = 0; i < links.size(); ++i) {
      modelLinkVector(ws, links[i], &unit, &(*weights)[i]);
      if (i < own) sum += (*weights)[i];
    }
    if (!(sum > 0)) return weights->assign(links.size(), 1.0);
    const double mean = sum / own;
    double total = 0;
    for (size_t i = 0; i < links.size(); ++i) {
      double& w = (*weights)[i];
      const double link_noise = noise * mean / std::max(w, 0.2 * mean);
      w = 1 / (kRigidMismatch * kRigidMismatch + link_noise * link_noise);
      if (i < own) total += w;
    }
    for (double& w : *weights) w *= own / total;
  };
  weigh(model.local_links, model.layout_local_links, &options->local_link_weight);
  weigh(model.global_links, model.global_links.size(), &options->global_link_weight);
}

}  // namespace kinefit::internal
