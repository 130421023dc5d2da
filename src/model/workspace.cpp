#include "model/workspace.hpp"

#include "model/link_kinematics.hpp"

namespace kinefit::internal {

Workspace::Workspace(const Model& model)
    : data(mj_makeData(model.mj.get()), mj_deleteData) {
  const mjModel* m = model.mj.get();
  qpos = Eigen::Map<const Eigen::VectorXd>(m->qpos0, m->nq);
  qpos_start = qpos;
  grad_dof = Eigen::VectorXd::Zero(m->nv);
  site_jac.resize(m->nsite);
  for (int site : model.link_sites) site_jac[site] = RowJacobian::Zero(3, m->nv);
}

void updateKinematics(const Model& model, Workspace& ws) {
  updateSitePositions(model, ws);
  updateComPositions(model, ws);
}

void updateSitePositions(const Model& model, Workspace& ws) {
  const mjModel* m = model.mj.get();
  mju_copy(ws.data->qpos, ws.qpos.data(), m->nq);
  mj_kinematics(m, ws.data.get());
}

void updateLinkSitePositions(const Model& model, Workspace& ws) {
  const mjModel* m = model.mj.get();
  if (!model.link_kinematics) {
    updateSitePositions(model, ws);
    return;
  }
  mju_copy(ws.data->qpos, ws.qpos.data(), m->nq);
  linkKinematics(m, ws.data.get(), model.link_sites);
}

void updateComPositions(const Model& model, Workspace& ws) { mj_comPos(model.mj.get(), ws.data.get()); }

void updateLinkJacobians(const Model& model, Workspace& ws) {
  const mjModel* m = model.mj.get();
  for (int site : model.link_sites) {
    mj_jacSite(m, ws.data.get(), ws.site_jac[site].data(), nullptr, site);
  }
}

}  // namespace kinefit::internal
