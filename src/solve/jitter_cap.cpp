#include "solve/jitter_cap.hpp"

namespace kinefit::internal {

void keypointSites(const Model& model, const mjData* d, Eigen::Matrix3Xd* sites) {
  const int count = static_cast<int>(model.keypoint_site.size());
  sites->resize(3, count);
  for (int k = 0; k < count; ++k) {
    const int site = model.keypoint_site[k];
    if (site >= 0) sites->col(k) = Eigen::Map<const Eigen::Vector3d>(d->site_xpos + 3 * site);
  }
}

bool meanAccelerations(const Model& model, const KeypointSequence& keypoints, int f, double scale,
                       const Eigen::Matrix3Xd& before, const Eigen::Matrix3Xd& middle,
                       const Eigen::Matrix3Xd& after, double* sites, double* points) {
  double site_sum = 0, point_sum = 0;
  int used = 0;
  for (int k = 0; k < keypoints.keypoints; ++k) {
    if (model.keypoint_site[k] < 0 || !keypoints.present(f - 1, k) || !keypoints.present(f, k) ||
        !keypoints.present(f + 1, k)) {
      continue;
    }
    site_sum += (after.col(k) - 2 * middle.col(k) + before.col(k)).norm();
    point_sum += (keypoints.point(f + 1, k) - 2 * keypoints.point(f, k) + keypoints.point(f - 1, k)).norm();
    ++used;
  }
  if (used == 0) return false;
  *sites = site_sum / used;
  *points = point_sum / used * scale;
  return true;
}

Roughness measureRoughness(const Model& model, Workspace& ws, const KeypointSequence& keypoints,
                           const QposTrajectory& qpos, double scale) {
  Roughness roughness;
  Eigen::Matrix3Xd sites[3];
  for (int f = 0; f < keypoints.frames; ++f) {
    ws.qpos = qpos.row(f).transpose();
    updateSitePositions(model, ws);
    keypointSites(model, ws.data.get(), &sites[f % 3]);
    double s = 0, p = 0;
    if (f >= 2 &&
        meanAccelerations(model, keypoints, f - 1, scale, sites[(f - 2) % 3], sites[(f - 1) % 3], sites[f % 3], &s, &p)) {
      roughness.sites += s;
      roughness.points += p;
      ++roughness.frames;
    }
  }
  return roughness;
}

}  // namespace kinefit::internal
