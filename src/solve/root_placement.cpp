#include "solve/root_placement.hpp"

#include <vector>

#include "util/median.hpp"

namespace kinefit::internal {

void placeRoot(const Model& model, Workspace& ws, const Eigen::Vector3d& target, Eigen::VectorXd* qpos) {
  ws.qpos = *qpos;
  updateSitePositions(model, ws);
  const Eigen::Map<const Eigen::Vector3d> site(ws.data->site_xpos + 3 * model.root_site);
  qpos->segment<3>(model.root_qpos) += target - site;
}

void placeRoots(const Model& model, Workspace& ws, const KeypointSequence& keypoints, double scale,
                QposTrajectory* qpos) {
  Eigen::VectorXd row(qpos->cols());
  for (int f = 0; f < keypoints.frames; ++f) {
    row = qpos->row(f).transpose();
    if (keypoints.present(f, model.root_keypoint)) {
      placeRoot(model, ws, scale * Eigen::Vector3d(keypoints.point(f, model.root_keypoint)), &row);
    } else if (f > 0) {
      row.segment<3>(model.root_qpos) = qpos->row(f - 1).segment<3>(model.root_qpos).transpose();
    }
    qpos->row(f) = row.transpose();
  }
}

Eigen::Vector3d keypointShift(const Model& model, Workspace& ws, const KeypointSequence& keypoints,
                              const QposTrajectory& qpos, double scale) {
  std::vector<double> shifts[3];
  for (int f = 0; f < keypoints.frames; ++f) {
    ws.qpos = qpos.row(f).transpose();
    updateSitePositions(model, ws);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int count = 0;
    for (int k = 0; k < model.layout.input_keypoints; ++k) {
      const int site = model.keypoint_site[k];
      if (site < 0 || !keypoints.present(f, k)) continue;
      sum += scale * Eigen::Vector3d(keypoints.point(f, k)) - Eigen::Map<const Eigen::Vector3d>(ws.data->site_xpos + 3 * site);
      ++count;
    }
    if (count == 0) continue;
    for (int i = 0; i < 3; ++i) shifts[i].push_back(sum[i] / count);
  }
  if (shifts[0].empty()) return Eigen::Vector3d::Zero();
  return {upperMedian(shifts[0]), upperMedian(shifts[1]), upperMedian(shifts[2])};
}

}  // namespace kinefit::internal
