#include "eval/synthetic.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "kinefit/error.hpp"
#include "model/so3.hpp"
#include "model/workspace.hpp"

namespace kinefit::internal {
namespace {

using RowMatrix3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

// Where a one-leg stance holds each body: on the planted foot's chain from the root (1), below
// the foot (2), elsewhere (0). All 0 without a planted foot.
std::vector<int> stanceRoles(const mjModel* m, const std::string& foot) {
  std::vector<int> role(m->nbody, 0);
  if (foot.empty()) return role;
  const int planted = mj_name2id(m, mjOBJ_BODY, foot.c_str());
  if (planted <= 1) throw Error("synth: the planted foot '" + foot + "' is not a body below the model's root");
  for (int b = planted; b > 0; b = m->body_parentid[b]) role[b] = 1;
  for (int b = planted + 1; b < m->nbody; ++b) {  // MuJoCo numbers parents before children
    const int parent = m->body_parentid[b];
    if (parent == planted || role[parent] == 2) role[b] = 2;
  }
  return role;
}

// Moves the root so that body `foot` has the world pose (rotation, position) given.
void holdBody(const Model& model, Workspace& ws, int foot, const Eigen::Matrix3d& rotation,
              const Eigen::Vector3d& position, Eigen::VectorXd* qpos) {
  qpos->segment<3>(model.root_qpos).setZero();
  qpos->segment<4>(model.root_qpos + 3) << 1, 0, 0, 0;
  ws.qpos = *qpos;
  updateKinematics(model, ws);
  const Eigen::Matrix3d relative = Eigen::Map<const RowMatrix3>(ws.data->xmat + 9 * foot);
  const Eigen::Vector3d offset = Eigen::Map<const Eigen::Vector3d>(ws.data->xpos + 3 * foot);
  const Eigen::Matrix3d root = rotation * relative.transpose();
  qpos->segment<3>(model.root_qpos) = position - root * offset;
  quaternionToWxyz(Eigen::Quaterniond(root).normalized(), qpos->data() + model.root_qpos + 3);
}

}  // namespace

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
  const std::vector<int> stance = stanceRoles(m, options.planted_foot);
  Eigen::VectorXd held = Eigen::Map<const Eigen::VectorXd>(m->qpos_spring, m->nq);
  for (int j : model.observable_joints) {
    if (stance[m->jnt_bodyid[model.scalar_joints[j].joint]] != 2) motion.moving_joints.push_back(j);
  }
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
    if (stance[m->jnt_bodyid[sj.joint]] == 1) {
      // The stance leg: the part of the range nearest rest, so that the body stays over the foot.
      const double width = options.stance_share * (hi - lo);
      lo = std::clamp(m->qpos0[sj.qpos] - 0.5 * width, lo, hi - width);
      hi = lo + width;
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
  for (int b = 1; b < m->nbody; ++b) {
    if (stance[b] != 2) continue;
    for (int j = m->body_jntadr[b]; j < m->body_jntadr[b] + m->body_jntnum[b]; ++j) {
      qpos[m->jnt_qposadr[j]] = held[m->jnt_qposadr[j]];
    }
  }
  // The planted foot's pose at rest, turned to the first frame's heading.
  const int foot = options.planted_foot.empty() ? -1 : mj_name2id(m, mjOBJ_BODY, options.planted_foot.c_str());
  Eigen::Matrix3d foot_rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d foot_position = Eigen::Vector3d::Zero();
  if (foot > 0) {
    ws.qpos = qpos;
    updateKinematics(model, ws);
    const Eigen::Matrix3d heading = expQuaternion(Eigen::Vector3d(0, 0, yaw0)).toRotationMatrix();
    foot_rotation = heading * Eigen::Map<const RowMatrix3>(ws.data->xmat + 9 * foot);
    foot_position = heading * Eigen::Map<const Eigen::Vector3d>(ws.data->xpos + 3 * foot);
  }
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
    if (foot > 0) holdBody(model, ws, foot, foot_rotation, foot_position, &qpos);
    motion.qpos.row(f) = qpos.transpose();
    keypointsAt(model, ws, qpos, &kp.xyz[static_cast<size_t>(f) * kp.keypoints * 3]);
  }
  return motion;
}

}  // namespace kinefit::internal
