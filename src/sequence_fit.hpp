// Fitting a whole keypoint sequence frame by frame, each frame started from the previous result
// (KinePose algorithm 1b), and placing the root where the keypoints are.
#pragma once

#include <Eigen/Core>
#include <ostream>
#include <string>
#include <vector>

#include "frame_fit.hpp"
#include "keypoints.hpp"
#include "model.hpp"

namespace kinefit {

using QposTrajectory = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct SequenceFitOptions {
  FrameFitOptions frame;
  Eigen::VectorXd initial_qpos;  // (nq) starting pose of the first frame; empty = qpos0
  double scale = 0;              // model metres per keypoint metre for the root; 0 = estimate
  bool quiet = false;            // no progress on stderr
};

struct FrameReport {
  FrameFitResult fit;
  int links = 0;  // link vectors present in this frame
};

struct SequenceFit {
  QposTrajectory qpos;              // frames x nq
  std::vector<FrameReport> frames;
  std::vector<int> empty_frames;    // frames with no link to fit: they keep the previous pose
  double scale = 1;                 // the root-translation scale used
  double seconds = 0;               // wall time of the fit
};

// Model size over keypoint size: the sum of the model's local link lengths at qpos0 divided by
// the sum of the keypoints' median link lengths over frames (missing keypoints ignored), over
// the local links whose model sites are their keypoints' own sites.
// Returns 1 when no link has data.
double estimateKeypointScale(const Model& model, const KeypointSequence& keypoints);

// Fits every frame (algorithm 1b). Progress goes to log unless options.quiet. Throws
// kinefit::Error when no frame has any link vector to fit.
SequenceFit fitSequence(const Model& model, const KeypointSequence& keypoints,
                        const SequenceFitOptions& options, std::ostream& log);

// Moves the root translation of qpos so that the root keypoint's site lands on target
// (runs kinematics in ws).
void placeRoot(const Model& model, Workspace& ws, const Eigen::Vector3d& target, Eigen::VectorXd* qpos);

}  // namespace kinefit
