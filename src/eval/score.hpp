// Scoring a fitted trajectory against a ground truth: MPJAS (the paper's joint-orientation error)
// per body and overall, and MPJPE of the model's mapped sites against the keypoints after a
// per-frame similarity alignment. The truth is a qpos trajectory of the same model or a file of
// global body rotations, so that results of other tools can be scored too.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "kinefit/keypoints.hpp"
#include "model/model.hpp"
#include "kinefit/trajectory.hpp"

namespace kinefit::internal {

using RowMatrix3d = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

// Global rotation of every body but the world at every frame, as protocol truth files hold it.
struct RotationTrajectory {
  int frames = 0;
  int bodies = 0;            // nbody - 1: body id b is index b - 1
  std::vector<double> data;  // frames x bodies x 3 x 3, row-major matrices

  // Rotation of body index (body id - 1) at a frame.
  Eigen::Map<const RowMatrix3d> at(int frame, int body_index) const {
    return Eigen::Map<const RowMatrix3d>(&data[(static_cast<size_t>(frame) * bodies + body_index) * 9]);
  }
};

// Every body's global rotation (MuJoCo's xmat after mj_kinematics) for qpos (frames x nq).
// Throws kinefit::Error when qpos does not have nq columns.
RotationTrajectory bodyRotations(const Model& model, const QposTrajectory& qpos);

// Reads a rotations .npy of shape (F x (nbody-1) x 3 x 3) for this model; throws kinefit::Error
// for another shape or body count, and for a matrix that is not a rotation (tolerance 1e-3).
RotationTrajectory readRotationsFile(const std::string& path, const Model& model);

// Body ids for a joint-set spec: "rotating" (or empty; rotatingBodies, the paper's 14 on
// IMVIP22), "all" (every body but the world) or a comma list of body names. Throws
// kinefit::Error listing the model's bodies for an unknown name.
std::vector<int> resolveBodySet(const Model& model, const std::string& spec);

// Frame indices for a range "A:B" (0-based, B exclusive; "A:", ":B" and a single "A" too) of a
// sequence of the given length; empty spec = every frame. Throws kinefit::Error outside 0..frames.
std::vector<int> parseFrameRange(const std::string& spec, int frames);

// Indices of the frames whose mask entry is non-zero (e.g. ProtocolSequence::extended).
std::vector<int> framesWhere(const std::vector<char>& mask);

// A similarity transform x -> scale * rotation * x + translation.
struct Similarity {
  double scale = 1;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
};

// Least-squares similarity (Umeyama 1991) mapping source onto target (both 3 x n, matched by
// column): minimises sum |target_i - (s R source_i + t)|^2 with det R = +1. With fewer than 3
// points or all source points equal, returns the best translation only (scale 1, identity).
Similarity umeyama(const Eigen::Matrix3Xd& source, const Eigen::Matrix3Xd& target);

// Mean Euclidean distance between matched columns of a and b (3 x n, n > 0), in their units.
double meanPointDistance(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b);

// MPJAS parts: the geodesic angle acos((trace(R_pred^T R_true) - 1) / 2) averaged per body over
// the scored frames, per frame over the bodies, and over both.
struct AngleScore {
  std::vector<double> per_body;   // [rad], one per body
  std::vector<double> per_frame;  // [rad], one per scored frame
  double mpjas = 0;               // [rad], mean over bodies and frames
};

// MPJAS of predicted against truth rotations (same frames and bodies) over body ids `bodies` and
// the frame indices `frames`. Throws kinefit::Error for mismatched shapes or out-of-range ids.
AngleScore scoreAngles(const RotationTrajectory& predicted, const RotationTrajectory& truth,
                       const std::vector<int>& bodies, const std::vector<int>& frames);

// MPJPE parts in keypoint units: after a per-frame similarity alignment (pa) and after a root
// translation only (root); NaN per frame where a frame was left out.
struct PositionScore {
  std::vector<double> pa_per_frame;    // per scored frame; NaN where left out
  std::vector<double> root_per_frame;  // per scored frame; NaN where left out
  double pa_mpjpe = 0;                 // mean over frames not left out
  double root_mpjpe = 0;
  int pa_frames_left_out = 0;
  int root_frames_left_out = 0;
};

// MPJPE of the model's mapped sites at the predicted qpos (frames x nq) against the keypoints at
// the listed frames: pa aligns the sites onto the keypoints with umeyama per frame; root only
// moves the root site onto the root keypoint (meaningful when the keypoints are in the model's
// frame and units). Missing keypoints are skipped; frames with fewer than 3 usable keypoints (pa)
// or no root keypoint (root) are left out and counted. Throws kinefit::Error for mismatched shapes.
PositionScore scorePositions(const Model& model, const QposTrajectory& predicted, const KeypointSequence& keypoints,
                             const std::vector<int>& frames);

// A whole score: which bodies and frames, the MPJAS parts and, with keypoints, the MPJPE parts.
struct Score {
  std::string model;                    // MJCF model name
  std::vector<int> bodies;              // body ids scored
  std::vector<std::string> body_names;  // same order
  std::vector<int> frames;              // frame indices scored
  AngleScore angles;
  bool has_positions = false;
  PositionScore positions;
};

// Scores predicted (frames x nq) against truth rotations of the same model over the bodies and
// frames given (empty frames = every frame); keypoints, if not null, add the MPJPE part. Throws
// kinefit::Error for mismatched frame counts, another model's shapes, or out-of-range ids.
Score scoreTrajectory(const Model& model, const QposTrajectory& predicted, const RotationTrajectory& truth,
                      const std::vector<int>& bodies, const std::vector<int>& frames,
                      const KeypointSequence* keypoints);

// The score as JSON: per body MPJAS in rad and deg, overall, per frame, and the MPJPE part.
nlohmann::json scoreJson(const Score& score);

// The score as a Markdown table (body, MPJAS rad, MPJAS deg, then overall) with an MPJPE line.
std::string scoreTable(const Score& score);

}  // namespace kinefit::internal
