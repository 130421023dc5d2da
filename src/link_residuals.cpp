#include "link_residuals.hpp"

#include <cmath>
#include <limits>

#include "synthetic.hpp"

namespace kinefit {

FitColumns fitColumns(const Model& model) {
  FitColumns columns;
  const double inf = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    columns.dofs.push_back(model.root_dof + 3 + k);
    columns.qpos.push_back(-1);
    columns.lower.push_back(-inf);
    columns.upper.push_back(inf);
  }
  for (int j : observableJoints(model)) {
    const ScalarJoint& sj = model.scalar_joints[j];
    columns.dofs.push_back(sj.dof);
    columns.qpos.push_back(sj.qpos);
    columns.lower.push_back(sj.lower);
    columns.upper.push_back(sj.upper);
  }
  return columns;
}

ResidualBuffers::ResidualBuffers(const Model& model, const FitColumns& columns) {
  const int links = static_cast<int>(model.local_links.size() + model.global_links.size());
  const int max_rows = 3 * links + columns.size();
  r = Eigen::VectorXd::Zero(max_rows);
  J = Eigen::MatrixXd::Zero(max_rows, columns.size());
  link_jac = Eigen::MatrixXd::Zero(3, columns.size());
}

namespace {

double addLinks(const std::vector<SiteLink>& links, const std::vector<Eigen::Vector3d>& targets,
                const std::vector<char>& present, double weight, const Workspace& ws, const FitColumns& columns,
                const ResidualOptions& options, ResidualBuffers* buffers) {
  double cost = 0;
  const double huber = options.huber;
  for (size_t i = 0; i < links.size(); ++i) {
    if (!present[i]) continue;
    const SiteLink& link = links[i];
    Eigen::Vector3d u;
    double length = 0;
    if (!modelLinkVector(ws, link, &u, &length)) continue;
    const Eigen::Vector3d e = u - targets[i];
    const double s = e.norm();
    const bool outlier = huber > 0 && s > huber;
    cost += 0.5 * weight * (outlier ? 2 * huber * s - huber * huber : s * s);
    if (!buffers) continue;
    // Iteratively reweighted least squares: beyond the Huber threshold the residual's weight
    // falls as huber / s, which makes the quadratic model match rho's slope.
    const double row_weight = std::sqrt(weight * (outlier ? huber / s : 1.0));
    const int row = buffers->rows;
    buffers->r.segment<3>(row) = row_weight * e;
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

}  // namespace

double linkResiduals(const Model& model, const Workspace& ws, const FrameTargets& targets, const FitColumns& columns,
                     const ResidualOptions& options, ResidualBuffers* buffers) {
  if (buffers) buffers->rows = 0;
  double cost = 0;
  if (targets.local_count > 0) {
    cost += addLinks(model.local_links, targets.local, targets.local_present, 1.0 / targets.local_count, ws, columns,
                     options, buffers);
  }
  if (targets.global_count > 0) {
    cost += addLinks(model.global_links, targets.global, targets.global_present, 1.0 / targets.global_count, ws,
                     columns, options, buffers);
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
  return cost;
}

}  // namespace kinefit
