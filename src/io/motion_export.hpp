// Exporting a fitted trajectory to the tools people take it to: an OpenSim-style .mot of joint
// angles, per-body poses and velocities as long-format CSV, and a MuJoCo keyframe of one frame.
//
// Conventions (README "Output files"):
//   - World frame: kinefit's, z up, metres; times are frame / fps [s], frames counted from 0.
//   - Root orientation in the .mot: body-fixed (intrinsic) X-Y-Z Cardan angles in degrees,
//     R_root = Rx(rx) * Ry(ry) * Rz(rz) about kinefit's world axes (x forward, y left, z up at
//     rest). ry lies in [-90, 90]; rx and rz are unwrapped over frames (they may leave
//     (-180, 180] to stay continuous). Gimbal lock is at ry = +-90 deg (the root's z axis along
//     world x); there rz is set to 0 and rx carries the whole rotation about that axis.
//   - Quaternions are MuJoCo's (w, x, y, z); rotation matrices are body-to-parent (global:
//     body-to-world), r<i><j> = row i, column j.
//   - Angular velocities are central differences of the SO(3) log map,
//     omega_f = Log(R_{f-1}^T R_{f+1}) / (2 dt) (one-sided at the first and last frame), exact for
//     a constant-rate rotation as long as the body turns less than pi between the frames used.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "model/model.hpp"
#include "kinefit/outputs.hpp"
#include "kinefit/trajectory.hpp"
#include "util/atomic_file.hpp"

namespace kinefit::internal {

// Body-fixed X-Y-Z Cardan angles (a, b, c) [rad] with r = Rx(a) Ry(b) Rz(c); b in [-pi/2, pi/2],
// a and c in (-pi, pi]; at gimbal lock (|cos b| < 1e-12) c = 0.
Eigen::Vector3d cardanXyz(const Eigen::Matrix3d& r);

// The rotation Rx(a) Ry(b) Rz(c) of Cardan angles (a, b, c) [rad].
Eigen::Matrix3d rotationFromCardanXyz(const Eigen::Vector3d& angles);

// OpenSim storage (.mot) text: header (name, version=1, nRows, nColumns, inDegrees=yes,
// endheader), a tab-separated column row "time <root>_tx _ty _tz [m] <root>_rx _ry _rz [deg]
// <hinge> [deg] <slide> [m]..." (scalar joints by MJCF name, in MuJoCo's joint order), then one
// row per frame. qpos is frames x nq; fps > 0. Throws kinefit::Error on a size mismatch.
std::string motText(const Model& model, const QposTrajectory& qpos, double fps,
                    const std::string& name = "kinefit joint angles");

// World poses of every body and site over a trajectory, from mj_kinematics at each frame.
struct BodyTrajectory {
  int frames = 0;
  int bodies = 0;  // m->nbody, the world (id 0) included
  int sites = 0;   // m->nsite
  std::vector<Eigen::Vector3d> position;       // (frames x bodies) body origin, world [m]
  std::vector<Eigen::Matrix3d> rotation;       // (frames x bodies) body-to-world
  std::vector<Eigen::Vector3d> site_position;  // (frames x sites) world [m]

  const Eigen::Vector3d& bodyPosition(int frame, int body) const { return position[frame * bodies + body]; }
  const Eigen::Matrix3d& bodyRotation(int frame, int body) const { return rotation[frame * bodies + body]; }
  const Eigen::Vector3d& sitePosition(int frame, int site) const { return site_position[frame * sites + site]; }
};

// Runs forward kinematics at every row of qpos (frames x nq). Throws kinefit::Error when the
// column count is not nq or there are no frames.
BodyTrajectory bodyTrajectory(const Model& model, const QposTrajectory& qpos);

// Pose of body (>= 1) relative to its parent at frame: position [m] and rotation body-to-parent,
// both in the parent's frame; for a child of the world this is the global pose.
void localPose(const Model& model, const BodyTrajectory& poses, int frame, int body, Eigen::Vector3d* position,
               Eigen::Matrix3d* rotation);

enum class PoseFrame { Global, Local };

// Long-format CSV of body poses, one row per frame and body (bodies 1..nbody-1 in id order):
// "frame,time,body,parent,px,py,pz,qw,qx,qy,qz,r00,r01,r02,r10,r11,r12,r20,r21,r22".
// Global: in the world frame; Local: relative to the parent body (PoseFrame::Local). Positions
// [m]; each body's quaternion sign is kept continuous over frames, starting with qw >= 0.
std::string bodyPosesCsv(const Model& model, const BodyTrajectory& poses, double fps, PoseFrame frame);

// Body-frame angular velocity [rad/s] of a rotation series (body-to-reference rotations, one per
// frame): Log(R_{f-1}^T R_{f+1}) / (2 dt), forward/backward differences at the ends, zeros for a
// single frame.
std::vector<Eigen::Vector3d> angularVelocity(const std::vector<Eigen::Matrix3d>& rotations, double fps);

// Velocity [units/s] of a position series by central differences (one-sided at the ends, zeros
// for a single frame).
std::vector<Eigen::Vector3d> linearVelocity(const std::vector<Eigen::Vector3d>& positions, double fps);

// Velocities of every body and site, each (frames x bodies) or (frames x sites); body 0 (world)
// is all zero.
struct BodyVelocities {
  int frames = 0;
  int bodies = 0;
  int sites = 0;
  std::vector<Eigen::Vector3d> omega_world;  // angular velocity w.r.t. the world, world frame [rad/s]
  std::vector<Eigen::Vector3d> omega_body;   // the same, in the body's frame [rad/s]
  std::vector<Eigen::Vector3d> omega_joint;  // w.r.t. the parent body, in the body's frame [rad/s]
  std::vector<Eigen::Vector3d> linear;       // body origin, world frame [m/s]
  std::vector<Eigen::Vector3d> site_linear;  // site, world frame [m/s]
};

// Differentiates a BodyTrajectory at fps (> 0, else kinefit::Error).
BodyVelocities bodyVelocities(const Model& model, const BodyTrajectory& poses, double fps);

// Long-format CSV, one row per frame and body (1..nbody-1):
// "frame,time,body,wx,wy,wz,bwx,bwy,bwz,jwx,jwy,jwz,vx,vy,vz": omega_world, omega_body,
// omega_joint [rad/s], linear velocity of the body origin [m/s].
std::string bodyVelocitiesCsv(const Model& model, const BodyVelocities& velocities, double fps);

// Long-format CSV, one row per frame and site: "frame,time,site,body,vx,vy,vz" [m/s], world frame.
std::string siteVelocitiesCsv(const Model& model, const BodyVelocities& velocities, double fps);

// MuJoCo keyframe of one frame (0 <= frame < rows, else kinefit::Error naming the valid range):
// <mujoco><keyframe><key name="frame_<frame>" qpos="..."/></keyframe></mujoco>, qpos with %.17g
// so that it reads back bit for bit. The file can be given to `fit --init` or <include>d in a
// model whose nq matches.
std::string keyframeXml(const Model& model, const QposTrajectory& qpos, int frame);

// Adds the chosen files to a set of outputs (written under temporary names, renamed on commit).
void addMotionExports(OutputFiles& files, const Model& model, const QposTrajectory& qpos, double fps,
                      const ExportOptions& options);

// Writes the chosen files into dir (created if needed), renamed into place together.
void writeMotionExports(const std::string& dir, const Model& model, const QposTrajectory& qpos, double fps,
                        const ExportOptions& options);

}  // namespace kinefit::internal
