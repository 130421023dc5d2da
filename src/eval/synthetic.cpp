#include "eval/synthetic.hpp"

#include <cmath>
#include <limits>
#include <random>

#include "model/so3.hpp"
#include "model/workspace.hpp"

namespace kinefit::internal {

void keypointsAt(const Model& model, Workspace& ws, const Eigen::VectorXd& qpos, double* xyz) {
  ws.qpos = qpos;
  updateKinematics(model, ws);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (size_t k = 0; k < model.keypoint_site.size(); ++k) {
    const int site = model.keypoint_site[k];
    for (int c = 0; c < 3; ++c) xyz[3 * k + c] = site >= 0 ? ws.data->site_xpos[3 * site + c] : nan;
  }
}


SyntheticMotion synthesizeMotion(const Model& model, const SyntheticOptions& options) {
  const mjModel* m = model.mj.get();
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);

  SyntheticMotion motion;
  motion.moving_joints = model.observable_joints;
  const int frames = options.frames;
  const double dt = 1.0 / options.fps;

  // Each moving joint: centre + a1 sin(w1 t + p1) + a2 sin(w2 t + p2), kept inside
  // [lo, hi] (shrunk to range_share of the range and, for one-sided joints, away from zero).
  struct JointMotion { double centre, a1, w1, p1, a2, w2, p2; };
  std::vector<JointMotion> joint_motion;
  for (int j : motion.moving_joints) {
    const ScalarJoint& sj = model.scalar_joints[j];
    double lo = std::isfinite(sj.lower) ? sj.lower : -M_PI;
    double hi = std::isfinite(sj.upper) ? sj.upper : M_PI;
    if (sj.bend) {
      // Bend towards the wide side of the range, at least min_bend.
      if (hi > -lo) lo = std::max(lo, options.min_bend);
      else hi = std::min(hi, -options.min_bend);
    }
    const double centre = 0.5 * (lo + hi);
    const double half = 0.5 * (hi - lo) * options.range_share;
    JointMotion jm;
    jm.centre = centre + (unit(rng) - 0.5) * 0.2 * half;
    jm.a1 = half * (0.4 + 0.3 * unit(rng));
    jm.a2 = half - jm.a1 - 0.1 * half;
    // Angular frequencies chosen so that the largest per-frame change stays below max_step.
    const double rate = options.max_step / dt / 2.0;  // split between the two sinusoids
    // A joint with a narrow range (the paper's spine: +-0.05 rad) would otherwise need a high
    // frequency to reach max_step and reverse every few frames, like noise; it moves slower.
    const double w_max = 2 * M_PI / (options.min_period_frames * dt);
    jm.w1 = std::min(rate / std::max(jm.a1, 1e-6), w_max) * (0.5 + 0.5 * unit(rng));
    jm.w2 = std::min(rate / std::max(jm.a2, 1e-6), w_max) * (0.5 + 0.5 * unit(rng));
    jm.p1 = 2 * M_PI * unit(rng);
    jm.p2 = 2 * M_PI * unit(rng);
    joint_motion.push_back(jm);
  }
  const double yaw0 = 2 * M_PI * unit(rng);
  const double yaw_rate = (unit(rng) - 0.5) * options.max_step / dt;
  const double tilt_phase = 2 * M_PI * unit(rng);

  KeypointSequence& kp = motion.keypoints;
  kp.frames = frames;
  kp.keypoints = static_cast<int>(model.layout.keypoints.size());
  kp.fps = options.fps;
  kp.source = "synthetic(seed=" + std::to_string(options.seed) + ")";
  kp.xyz.resize(static_cast<size_t>(frames) * kp.keypoints * 3);
  motion.qpos.resize(frames, m->nq);

  Workspace ws(model);
  Eigen::VectorXd qpos = Eigen::Map<const Eigen::VectorXd>(m->qpos0, m->nq);
  for (int f = 0; f < frames; ++f) {
    const double t = f * dt;
    for (size_t i = 0; i < motion.moving_joints.size(); ++i) {
      const JointMotion& jm = joint_motion[i];
      const ScalarJoint& sj = model.scalar_joints[motion.moving_joints[i]];
      qpos[sj.qpos] = jm.centre + jm.a1 * std::sin(jm.w1 * t + jm.p1) + jm.a2 * std::sin(jm.w2 * t + jm.p2);
    }
    // The root turns about the vertical, sways a little and walks slowly forward.
    const double yaw = yaw0 + yaw_rate * t;
    const double tilt = 0.1 * std::sin(0.5 * t + tilt_phase);
    const Eigen::Quaterniond q = expQuaternion(Eigen::Vector3d(0, 0, yaw)) * expQuaternion(Eigen::Vector3d(tilt, 0.5 * tilt, 0));
    quaternionToWxyz(q, qpos.data() + model.root_qpos + 3);
    qpos[model.root_qpos + 0] = m->qpos0[model.root_qpos + 0] + 0.3 * t;
    qpos[model.root_qpos + 1] = m->qpos0[model.root_qpos + 1] + 0.1 * std::sin(t);
    qpos[model.root_qpos + 2] = m->qpos0[model.root_qpos + 2];
    motion.qpos.row(f) = qpos.transpose();
    keypointsAt(model, ws, qpos, &kp.xyz[static_cast<size_t>(f) * kp.keypoints * 3]);
  }
  return motion;
}

}  // namespace kinefit::internal
