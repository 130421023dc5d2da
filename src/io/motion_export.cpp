#include "io/motion_export.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include <Eigen/Geometry>

#include "util/angles.hpp"
#include "util/atomic_file.hpp"
#include "kinefit/error.hpp"
#include "model/so3.hpp"

namespace kinefit::internal {
namespace {

void checkTrajectory(const Model& model, const QposTrajectory& qpos, const char* what) {
  const int nq = model.mj->nq;
  if (qpos.cols() != nq) {
    throw Error(std::string(what) + ": the trajectory has " + std::to_string(qpos.cols()) + " columns, model '" +
                model.name + "' has nq = " + std::to_string(nq));
  }
  if (qpos.rows() == 0) throw Error(std::string(what) + ": the trajectory has no frames");
}

void checkFps(double fps, const char* what) {
  if (!(fps > 0) || !std::isfinite(fps)) {
    throw Error(std::string(what) + ": fps must be a positive number, got " + std::to_string(fps));
  }
}

void append(std::string* text, const char* format, double value) {
  char number[40];
  std::snprintf(number, sizeof number, format, value);
  *text += number;
}

// "frame,time" cells of a long-format row.
void appendFrameTime(std::string* text, int frame, double fps) {
  char cells[48];
  std::snprintf(cells, sizeof cells, "%d,%.6f", frame, frame / fps);
  *text += cells;
}

std::string bodyLabel(const Model& model, int body) {
  if (body == 0) return "world";
  const std::string name = model.bodyName(body);
  return name.empty() ? "body" + std::to_string(body) : name;
}

std::string siteLabel(const Model& model, int site) {
  const std::string name = model.siteName(site);
  return name.empty() ? "site" + std::to_string(site) : name;
}

// The angle among value + 2 pi k nearest to previous, so that angle columns do not jump by 360.
double unwrapNear(double value, double previous) {
  return value + 2 * M_PI * std::round((previous - value) / (2 * M_PI));
}

// Per body, the series of one body's rotations over frames.
std::vector<Eigen::Matrix3d> rotationSeries(const BodyTrajectory& poses, int body, bool local,
                                            const mjModel* m) {
  std::vector<Eigen::Matrix3d> series(poses.frames);
  const int parent = m->body_parentid[body];
  for (int f = 0; f < poses.frames; ++f) {
    series[f] = local ? Eigen::Matrix3d(poses.bodyRotation(f, parent).transpose() * poses.bodyRotation(f, body))
                      : poses.bodyRotation(f, body);
  }
  return series;
}

}  // namespace

Eigen::Vector3d cardanXyz(const Eigen::Matrix3d& r) {
  // R = Rx(a) Ry(b) Rz(c) has r02 = sin b, r12 = -sin a cos b, r22 = cos a cos b,
  // r01 = -cos b sin c, r00 = cos b cos c.
  const double cos_b = std::hypot(r(0, 0), r(0, 1));
  const double b = std::atan2(r(0, 2), cos_b);
  if (cos_b < 1e-12) {
    // Only a + c (b = +pi/2) or a - c (b = -pi/2) is defined; the r10, r11 block holds
    // sin/cos of that combination, so c = 0 gives a directly.
    const double a = r(0, 2) > 0 ? std::atan2(r(1, 0), r(1, 1)) : std::atan2(-r(1, 0), r(1, 1));
    return Eigen::Vector3d(a, b, 0.0);
  }
  return Eigen::Vector3d(std::atan2(-r(1, 2), r(2, 2)), b, std::atan2(-r(0, 1), r(0, 0)));
}

Eigen::Matrix3d rotationFromCardanXyz(const Eigen::Vector3d& angles) {
  return (Eigen::AngleAxisd(angles.x(), Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(angles.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(angles.z(), Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

std::string motText(const Model& model, const QposTrajectory& qpos, double fps, const std::string& name) {
  checkTrajectory(model, qpos, "joint-angle .mot");
  checkFps(fps, "joint-angle .mot");
  const mjModel* m = model.mj.get();
  std::string root = model.jointName(model.root_joint);
  if (root.empty()) root = "root";

  std::vector<std::string> columns = {"time"};
  for (const char* suffix : {"_tx", "_ty", "_tz", "_rx", "_ry", "_rz"}) columns.push_back(root + suffix);
  for (const ScalarJoint& sj : model.scalar_joints) {
    const std::string joint = model.jointName(sj.joint);
    columns.push_back(joint.empty() ? "joint" + std::to_string(sj.joint) : joint);
  }

  std::string text = name + "\nversion=1\nnRows=" + std::to_string(qpos.rows()) +
                     "\nnColumns=" + std::to_string(columns.size()) + "\ninDegrees=yes\nendheader\n";
  for (size_t c = 0; c < columns.size(); ++c) text += (c ? "\t" : "") + columns[c];
  text += "\n";

  Eigen::Vector3d previous = Eigen::Vector3d::Zero();
  for (Eigen::Index f = 0; f < qpos.rows(); ++f) {
    append(&text, "%.6f", f / fps);
    const double* row = qpos.row(f).data();
    for (int k = 0; k < 3; ++k) append(&text, "\t%.12g", row[model.root_qpos + k]);
    const Eigen::Matrix3d r = quaternionFromWxyz(row + model.root_qpos + 3).normalized().toRotationMatrix();
    Eigen::Vector3d angles = cardanXyz(r);
    if (f > 0) {
      angles.x() = unwrapNear(angles.x(), previous.x());
      angles.z() = unwrapNear(angles.z(), previous.z());
    }
    previous = angles;
    for (int k = 0; k < 3; ++k) append(&text, "\t%.12g", degrees(angles[k]));
    for (const ScalarJoint& sj : model.scalar_joints) {
      const bool hinge = m->jnt_type[sj.joint] == mjJNT_HINGE;
      append(&text, "\t%.12g", hinge ? degrees(row[sj.qpos]) : row[sj.qpos]);
    }
    text += "\n";
  }
  return text;
}

BodyTrajectory bodyTrajectory(const Model& model, const QposTrajectory& qpos) {
  checkTrajectory(model, qpos, "body poses");
  const mjModel* m = model.mj.get();
  BodyTrajectory out;
  out.frames = static_cast<int>(qpos.rows());
  out.bodies = m->nbody;
  out.sites = m->nsite;
  out.position.resize(static_cast<size_t>(out.frames) * out.bodies);
  out.rotation.resize(out.position.size());
  out.site_position.resize(static_cast<size_t>(out.frames) * out.sites);
  std::unique_ptr<mjData, void (*)(mjData*)> d(mj_makeData(m), mj_deleteData);
  using RowMatrix = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
  for (int f = 0; f < out.frames; ++f) {
    mju_copy(d->qpos, qpos.row(f).data(), m->nq);
    mj_kinematics(m, d.get());
    for (int b = 0; b < m->nbody; ++b) {
      out.position[f * out.bodies + b] = Eigen::Map<const Eigen::Vector3d>(d->xpos + 3 * b);
      out.rotation[f * out.bodies + b] = Eigen::Map<const RowMatrix>(d->xmat + 9 * b);
    }
    for (int s = 0; s < m->nsite; ++s) {
      out.site_position[f * out.sites + s] = Eigen::Map<const Eigen::Vector3d>(d->site_xpos + 3 * s);
    }
  }
  return out;
}

void localPose(const Model& model, const BodyTrajectory& poses, int frame, int body, Eigen::Vector3d* position,
               Eigen::Matrix3d* rotation) {
  if (frame < 0 || frame >= poses.frames || body < 1 || body >= poses.bodies) {
    throw Error("local pose: frame " + std::to_string(frame) + " body " + std::to_string(body) +
                " is outside frames 0.." + std::to_string(poses.frames - 1) + ", bodies 1.." +
                std::to_string(poses.bodies - 1));
  }
  const int parent = model.mj->body_parentid[body];
  const Eigen::Matrix3d& rp = poses.bodyRotation(frame, parent);
  *position = rp.transpose() * (poses.bodyPosition(frame, body) - poses.bodyPosition(frame, parent));
  *rotation = rp.transpose() * poses.bodyRotation(frame, body);
}

std::string bodyPosesCsv(const Model& model, const BodyTrajectory& poses, double fps, PoseFrame frame) {
  checkFps(fps, "body poses");
  const mjModel* m = model.mj.get();
  std::string text = "frame,time,body,parent,px,py,pz,qw,qx,qy,qz,r00,r01,r02,r10,r11,r12,r20,r21,r22\n";
  std::vector<Eigen::Quaterniond> previous(poses.bodies, Eigen::Quaterniond::Identity());
  for (int f = 0; f < poses.frames; ++f) {
    for (int b = 1; b < poses.bodies; ++b) {
      Eigen::Vector3d p = poses.bodyPosition(f, b);
      Eigen::Matrix3d r = poses.bodyRotation(f, b);
      if (frame == PoseFrame::Local) localPose(model, poses, f, b, &p, &r);
      Eigen::Quaterniond q(r);
      q.normalize();
      // Quaternions q and -q are the same rotation; a continuous sign lets users interpolate.
      const bool flip = f == 0 ? q.w() < 0 : q.coeffs().dot(previous[b].coeffs()) < 0;
      if (flip) q.coeffs() = -q.coeffs();
      previous[b] = q;

      appendFrameTime(&text, f, fps);
      text += "," + bodyLabel(model, b) + "," + bodyLabel(model, m->body_parentid[b]);
      for (int k = 0; k < 3; ++k) append(&text, ",%.12g", p[k]);
      for (double c : {q.w(), q.x(), q.y(), q.z()}) append(&text, ",%.12g", c);
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) append(&text, ",%.12g", r(i, j));
      }
      text += "\n";
    }
  }
  return text;
}

std::vector<Eigen::Vector3d> angularVelocity(const std::vector<Eigen::Matrix3d>& rotations, double fps) {
  checkFps(fps, "angular velocity");
  const int n = static_cast<int>(rotations.size());
  std::vector<Eigen::Vector3d> omega(n, Eigen::Vector3d::Zero());
  if (n < 2) return omega;
  for (int f = 0; f < n; ++f) {
    const int a = std::max(f - 1, 0), b = std::min(f + 1, n - 1);
    const Eigen::Quaterniond step(rotations[a].transpose() * rotations[b]);
    omega[f] = logQuaternion(step) * fps / (b - a);
  }
  return omega;
}

std::vector<Eigen::Vector3d> linearVelocity(const std::vector<Eigen::Vector3d>& positions, double fps) {
  checkFps(fps, "linear velocity");
  const int n = static_cast<int>(positions.size());
  std::vector<Eigen::Vector3d> velocity(n, Eigen::Vector3d::Zero());
  if (n < 2) return velocity;
  for (int f = 0; f < n; ++f) {
    const int a = std::max(f - 1, 0), b = std::min(f + 1, n - 1);
    velocity[f] = (positions[b] - positions[a]) * fps / (b - a);
  }
  return velocity;
}

BodyVelocities bodyVelocities(const Model& model, const BodyTrajectory& poses, double fps) {
  checkFps(fps, "body velocities");
  const mjModel* m = model.mj.get();
  BodyVelocities out;
  out.frames = poses.frames;
  out.bodies = poses.bodies;
  out.sites = poses.sites;
  const size_t cells = static_cast<size_t>(out.frames) * out.bodies;
  out.omega_world.assign(cells, Eigen::Vector3d::Zero());
  out.omega_body.assign(cells, Eigen::Vector3d::Zero());
  out.omega_joint.assign(cells, Eigen::Vector3d::Zero());
  out.linear.assign(cells, Eigen::Vector3d::Zero());
  std::vector<Eigen::Vector3d> series(out.frames);
  for (int b = 1; b < out.bodies; ++b) {
    const std::vector<Eigen::Vector3d> body = angularVelocity(rotationSeries(poses, b, false, m), fps);
    const std::vector<Eigen::Vector3d> joint = angularVelocity(rotationSeries(poses, b, true, m), fps);
    for (int f = 0; f < out.frames; ++f) series[f] = poses.bodyPosition(f, b);
    const std::vector<Eigen::Vector3d> linear = linearVelocity(series, fps);
    for (int f = 0; f < out.frames; ++f) {
      const size_t i = static_cast<size_t>(f) * out.bodies + b;
      out.omega_body[i] = body[f];
      out.omega_world[i] = poses.bodyRotation(f, b) * body[f];
      out.omega_joint[i] = joint[f];
      out.linear[i] = linear[f];
    }
  }
  out.site_linear.assign(static_cast<size_t>(out.frames) * out.sites, Eigen::Vector3d::Zero());
  for (int s = 0; s < out.sites; ++s) {
    for (int f = 0; f < out.frames; ++f) series[f] = poses.sitePosition(f, s);
    const std::vector<Eigen::Vector3d> linear = linearVelocity(series, fps);
    for (int f = 0; f < out.frames; ++f) out.site_linear[static_cast<size_t>(f) * out.sites + s] = linear[f];
  }
  return out;
}

std::string bodyVelocitiesCsv(const Model& model, const BodyVelocities& velocities, double fps) {
  checkFps(fps, "body velocities");
  std::string text = "frame,time,body,wx,wy,wz,bwx,bwy,bwz,jwx,jwy,jwz,vx,vy,vz\n";
  for (int f = 0; f < velocities.frames; ++f) {
    for (int b = 1; b < velocities.bodies; ++b) {
      const size_t i = static_cast<size_t>(f) * velocities.bodies + b;
      appendFrameTime(&text, f, fps);
      text += "," + bodyLabel(model, b);
      for (const auto* v : {&velocities.omega_world, &velocities.omega_body, &velocities.omega_joint,
                            &velocities.linear}) {
        for (int k = 0; k < 3; ++k) append(&text, ",%.12g", (*v)[i][k]);
      }
      text += "\n";
    }
  }
  return text;
}

std::string siteVelocitiesCsv(const Model& model, const BodyVelocities& velocities, double fps) {
  checkFps(fps, "site velocities");
  const mjModel* m = model.mj.get();
  std::string text = "frame,time,site,body,vx,vy,vz\n";
  for (int f = 0; f < velocities.frames; ++f) {
    for (int s = 0; s < velocities.sites; ++s) {
      appendFrameTime(&text, f, fps);
      text += "," + siteLabel(model, s) + "," + bodyLabel(model, m->site_bodyid[s]);
      const Eigen::Vector3d& v = velocities.site_linear[static_cast<size_t>(f) * velocities.sites + s];
      for (int k = 0; k < 3; ++k) append(&text, ",%.12g", v[k]);
      text += "\n";
    }
  }
  return text;
}

std::string keyframeXml(const Model& model, const QposTrajectory& qpos, int frame) {
  checkTrajectory(model, qpos, "keyframe");
  if (frame < 0 || frame >= qpos.rows()) {
    throw Error("keyframe: frame " + std::to_string(frame) + " is outside the trajectory's frames 0.." +
                std::to_string(qpos.rows() - 1));
  }
  // "--" may not appear inside an XML comment.
  std::string model_name = model.name;
  for (size_t i = model_name.find("--"); i != std::string::npos; i = model_name.find("--")) {
    model_name.replace(i, 2, "-");
  }
  std::string text = "<mujoco>\n  <!-- kinefit: frame " + std::to_string(frame) + " of model '" + model_name +
                     "' (nq = " + std::to_string(qpos.cols()) + ") -->\n  <keyframe>\n    <key name=\"frame_" +
                     std::to_string(frame) + "\" qpos=\"";
  for (Eigen::Index k = 0; k < qpos.cols(); ++k) {
    if (k) text += " ";
    append(&text, "%.17g", qpos(frame, k));
  }
  text += "\"/>\n  </keyframe>\n</mujoco>\n";
  return text;
}

void addMotionExports(OutputFiles& files, const Model& model, const QposTrajectory& qpos, double fps,
                      const ExportOptions& options) {
  checkTrajectory(model, qpos, files.dir().c_str());
  checkFps(fps, files.dir().c_str());
  // Validate before writing anything, so a bad frame number leaves no partial set of files.
  const std::string keyframe = options.keyframe >= 0 ? keyframeXml(model, qpos, options.keyframe) : "";
  if (options.mot) files.write("joint_angles.mot", motText(model, qpos, fps));
  if (options.poses || options.velocities) {
    const BodyTrajectory poses = bodyTrajectory(model, qpos);
    if (options.poses) {
      files.write("body_poses_global.csv", bodyPosesCsv(model, poses, fps, PoseFrame::Global));
      files.write("body_poses_local.csv", bodyPosesCsv(model, poses, fps, PoseFrame::Local));
    }
    if (options.velocities) {
      const BodyVelocities velocities = bodyVelocities(model, poses, fps);
      files.write("body_velocities.csv", bodyVelocitiesCsv(model, velocities, fps));
      files.write("site_velocities.csv", siteVelocitiesCsv(model, velocities, fps));
    }
  }
  if (!keyframe.empty()) files.write("keyframe_" + std::to_string(options.keyframe) + ".xml", keyframe);
}

void writeMotionExports(const std::string& dir, const Model& model, const QposTrajectory& qpos, double fps,
                        const ExportOptions& options) {
  OutputFiles files(dir);
  addMotionExports(files, model, qpos, fps, options);
  files.commit();
}

}  // namespace kinefit::internal
