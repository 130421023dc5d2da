#include "solve/root_alignment.hpp"

#include <Eigen/SVD>

#include "model/so3.hpp"

namespace kinefit::internal {
namespace {

int jointsBetweenRootAndBody(const mjModel* m, int root_body, int body) {
  int joints = 0;
  for (int b = body; b > 0 && b != root_body; b = m->body_parentid[b]) joints += m->body_jntnum[b];
  return joints;
}

}  // namespace

void alignRootOrientation(const Model& model, Workspace& ws, const KeypointSequence& keypoints, int frame,
                          Eigen::VectorXd* qpos) {
  const mjModel* m = model.mj.get();
  if (!keypoints.present(frame, model.root_keypoint)) return;
  ws.qpos = *qpos;
  updateKinematics(model, ws);
  const Eigen::Map<const Eigen::Vector3d> root_site(ws.data->site_xpos + 3 * model.root_site);
  const Eigen::Vector3d root_point = keypoints.point(frame, model.root_keypoint);

  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  int used = 0;
  for (size_t k = 0; k < model.keypoint_site.size(); ++k) {
    const int site = model.keypoint_site[k];
    if (site < 0 || site == model.root_site || !keypoints.present(frame, static_cast<int>(k))) continue;
    const Eigen::Vector3d a = Eigen::Map<const Eigen::Vector3d>(ws.data->site_xpos + 3 * site) - root_site;
    const Eigen::Vector3d b = keypoints.point(frame, static_cast<int>(k)) - root_point;
    if (a.norm() < 1e-6 || b.norm() < 1e-9) continue;
    const double w = 1.0 / (1 + jointsBetweenRootAndBody(m, model.root_body, m->site_bodyid[site]));
    h += w * a.normalized() * b.normalized().transpose();
    ++used;
  }
  if (used < 2) return;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  if (svd.singularValues()[1] < 1e-6 * svd.singularValues()[0]) return;  // collinear: no unique answer
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1 : 1;
  const Eigen::Matrix3d rotation = svd.matrixV() * d * svd.matrixU().transpose();
  const Eigen::Quaterniond current = quaternionFromWxyz(qpos->data() + model.root_qpos + 3);
  quaternionToWxyz((Eigen::Quaterniond(rotation) * current).normalized(), qpos->data() + model.root_qpos + 3);
}

}  // namespace kinefit::internal
