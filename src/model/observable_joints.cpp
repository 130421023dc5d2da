#include "model/observable_joints.hpp"

#include <Eigen/Core>

#include "model/workspace.hpp"

namespace kinefit::internal {

namespace {

// Link directions of the current kinematics, concatenated (local then global).
Eigen::VectorXd linkDirections(const Model& model, const Workspace& ws) {
  Eigen::VectorXd out(3 * (model.local_links.size() + model.global_links.size()));
  int i = 0;
  for (const auto* links : {&model.local_links, &model.global_links}) {
    for (const SiteLink& link : *links) {
      const Eigen::Map<const Eigen::Vector3d> a(ws.data->site_xpos + 3 * link.site_from);
      const Eigen::Map<const Eigen::Vector3d> b(ws.data->site_xpos + 3 * link.site_to);
      out.segment<3>(3 * i++) = (b - a).normalized();
    }
  }
  return out;
}

// A pose with every one-sided joint (knee, elbow) bent halfway, so that twists become visible.
Eigen::VectorXd bentReferencePose(const Model& model) {
  const mjModel* m = model.mj.get();
  Eigen::VectorXd qpos = Eigen::Map<const Eigen::VectorXd>(m->qpos0, m->nq);
  for (const ScalarJoint& sj : model.scalar_joints) {
    if (sj.bend) qpos[sj.qpos] = 0.5 * (sj.lower + sj.upper);
  }
  return qpos;
}

}  // namespace

std::vector<int> observableJoints(const Model& model) {
  const mjModel* m = model.mj.get();
  Workspace ws(model);
  std::vector<int> observable;
  const Eigen::VectorXd rest = Eigen::Map<const Eigen::VectorXd>(m->qpos0, m->nq);
  const Eigen::VectorXd bent = bentReferencePose(model);
  const double step = 1e-4;
  for (size_t j = 0; j < model.scalar_joints.size(); ++j) {
    const ScalarJoint& sj = model.scalar_joints[j];
    if (!(sj.upper > sj.lower)) continue;
    bool seen = false;
    for (const Eigen::VectorXd* reference : {&rest, &bent}) {
      ws.qpos = *reference;
      updateKinematics(model, ws);
      const Eigen::VectorXd before = linkDirections(model, ws);
      ws.qpos[sj.qpos] += step;
      updateKinematics(model, ws);
      if ((linkDirections(model, ws) - before).norm() > 1e-3 * step) seen = true;
    }
    if (seen) observable.push_back(static_cast<int>(j));
  }
  return observable;
}

}  // namespace kinefit::internal
