#include "solve/link_loss.hpp"

#include <cmath>

namespace kinefit::internal {
namespace {

void fillTargets(const std::vector<SiteLink>& links, const KeypointSequence& keypoints, int frame, BridgeUse bridges,
                 std::vector<Eigen::Vector3d>* directions, std::vector<char>* present, int* count) {
  directions->assign(links.size(), Eigen::Vector3d::Zero());
  present->assign(links.size(), 0);
  *count = 0;
  for (size_t i = 0; i < links.size(); ++i) {
    const SiteLink& link = links[i];
    if (!keypoints.present(frame, link.keypoint_from) || !keypoints.present(frame, link.keypoint_to)) continue;
    // A bridge beside a keypoint it spans: the bones it spans say more (BridgeUse).
    const bool beside_bones = link.bridge() && (keypoints.present(frame, link.over[0]) ||
                                                (link.over[1] >= 0 && keypoints.present(frame, link.over[1])));
    if (beside_bones && bridges == BridgeUse::OverMissing) continue;
    const Eigen::Vector3d v = keypoints.point(frame, link.keypoint_to) - keypoints.point(frame, link.keypoint_from);
    const double length = v.norm();
    if (!(length > 1e-9)) continue;  // coincident keypoints carry no direction
    (*directions)[i] = v / length;
    (*present)[i] = 1;
    if (!beside_bones) ++*count;
  }
}

// Sum over present links of the link angle a, or with smoothing e > 0 of sqrt(a^2 + e^2) - e;
// with grad, adds weight * d/dv of the summand.
double sumLinkAngles(const std::vector<SiteLink>& links, const std::vector<Eigen::Vector3d>& targets,
                     const std::vector<char>& present, double smoothing, double weight, const Workspace& ws,
                     Eigen::VectorXd* grad) {
  double sum = 0;
  for (size_t i = 0; i < links.size(); ++i) {
    if (!present[i]) continue;
    const SiteLink& link = links[i];
    Eigen::Vector3d u;
    double length = 0;
    if (!modelLinkVector(ws, link, &u, &length)) continue;
    const Eigen::Vector3d& v = targets[i];
    const double c = u.dot(v);
    const double s = u.cross(v).norm();
    const double angle = std::atan2(s, c);
    const double hyp = std::sqrt(angle * angle + smoothing * smoothing);
    sum += smoothing > 0 ? angle * angle / (hyp + smoothing) : angle;  // = hyp - e, without cancellation
    if (!grad || !(hyp > 0)) continue;
    // d(angle)/dm = -(v - c u) / (s |m|); the smoothed summand scales it by angle / hyp, and
    // angle / s -> 1 as both vanish, which keeps the product finite at perfect alignment.
    const double angle_over_s = s > 1e-12 ? angle / s : (c > 0 ? 1.0 : 0.0);
    const double scale = smoothing > 0 ? angle_over_s / hyp : (s > 1e-12 ? 1.0 / s : 0.0);
    const Eigen::Vector3d dsummand_dm = -(v - c * u) * (scale / length);
    grad->noalias() += weight * (ws.site_jac[link.site_to] - ws.site_jac[link.site_from]).transpose() * dsummand_dm;
  }
  return sum;
}

}  // namespace

bool modelLinkVector(const Workspace& ws, const SiteLink& link, Eigen::Vector3d* unit, double* length) {
  const Eigen::Map<const Eigen::Vector3d> from(ws.data->site_xpos + 3 * link.site_from);
  const Eigen::Map<const Eigen::Vector3d> to(ws.data->site_xpos + 3 * link.site_to);
  const Eigen::Vector3d m = to - from;
  *length = m.norm();
  if (!(*length > 1e-12)) return false;
  *unit = m / *length;
  return true;
}

void observedTargets(const Model& model, const KeypointSequence& keypoints, int frame, FrameTargets* targets,
                     BridgeUse bridges) {
  fillTargets(model.local_links, keypoints, frame, bridges, &targets->local, &targets->local_present,
              &targets->local_count);
  fillTargets(model.global_links, keypoints, frame, bridges, &targets->global, &targets->global_present,
              &targets->global_count);
}

double linkDirectionLoss(const Model& model, Workspace& ws, const FrameTargets& targets, double smoothing,
                         Eigen::VectorXd* grad_dof) {
  double loss = 0;
  if (targets.local_count > 0) {
    const double w = 1.0 / targets.local_count;
    loss += w * sumLinkAngles(model.local_links, targets.local, targets.local_present, smoothing, w, ws, grad_dof);
  }
  if (targets.global_count > 0) {
    const double w = 1.0 / targets.global_count;
    loss += w * sumLinkAngles(model.global_links, targets.global, targets.global_present, smoothing, w, ws, grad_dof);
  }
  return loss;
}

double meanLinkAngle(const Model& model, const Workspace& ws, const FrameTargets& targets) {
  const int count = targets.local_count + targets.global_count;
  if (count == 0) return 0;
  const double sum =
      sumLinkAngles(model.local_links, targets.local, targets.local_present, 0, 0, ws, nullptr) +
      sumLinkAngles(model.global_links, targets.global, targets.global_present, 0, 0, ws, nullptr);
  return sum / count;
}

}  // namespace kinefit::internal
