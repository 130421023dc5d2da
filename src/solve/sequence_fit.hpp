// Layer solve/: the fit itself: link losses and residuals, the paper's algorithms and kinefit's
// solver, the temporal terms and their weights, the spike filter, segment scales, smoothing.
// May include util/, model/ and include/kinefit/.
//
// Fitting a whole keypoint sequence with one of KinePose's algorithms (1a, 1b, 2_M), and placing
// the root where the keypoints are.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

#include "solve/frame_fit.hpp"
#include "solve/fast_fit.hpp"
#include "solve/jitter_cap.hpp"
#include "solve/patch_fit.hpp"
#include "kinefit/fit.hpp"
#include "kinefit/keypoints.hpp"
#include "solve/spike_filter.hpp"
#include "model/model.hpp"
#include "kinefit/trajectory.hpp"

namespace kinefit::internal {

struct SequenceFitOptions {
  Algorithm algorithm = Algorithm::FromPreviousFrame;
  int patch_frames = 5;          // M of 2_M
  FrameFitOptions frame;
  PatchFitOptions patch;         // lambda and limits of the 2_M patches
  FastFitOptions fast;           // kinefit's solver (frame and sequence)
  Eigen::VectorXd initial_qpos;  // (nq) starting pose of the first frame; empty = qpos0
  double scale = 0;              // model metres per keypoint metre for the root; 0 = estimate
  // The shift of the whole trajectory after each frame's root site was put on the root keypoint
  // (keypointShift, root_placement.hpp) [model m]; not finite: measured on this fit. A file fitted
  // in chunks passes the first chunk's on, so that the body does not jump at the seams.
  Eigen::Vector3d root_shift = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  bool quiet = false;            // no progress on stderr
  // Fit the first frame from several starts (bestFirstFrameStart) when starting from rest.
  bool multi_start = true;
  // frame and sequence: restart a limb that gets stuck in a wrong basin (limb_restart.hpp).
  bool restart_stuck_limbs = true;
  // frame and sequence: weigh the links that are not bones by how much the keypoints' bone
  // lengths wobble (unsteadyLinkWeight, motion_statistics.hpp); false: fast.residual's weight.
  bool weigh_unsteady_links = true;
  // frame and sequence: weigh each link by its length in the model (setLinkLengthWeights,
  // link_residuals.hpp) unless fast.residual already has link weights; false: every link alike.
  bool weigh_links_by_length = true;
  // frame and sequence: fit without the keypoint tracks' single-frame spikes (spike_filter.hpp).
  bool drop_spikes = true;
  // frame and sequence: pull the joints that have an MJCF stiffness towards their springref, and
  // the other limited joints but knees and elbows towards the rest pose, as far as the keypoints'
  // noise leaves them undecided (setJointPrior, link_residuals.hpp), unless fast.residual already
  // has a prior.
  bool joint_prior = true;
  // frame and sequence: under noise, take the bridges (SiteLink::over) as targets in every frame where
  // their keypoints are seen (bridgesEveryFrame, motion_statistics.hpp); false: only over missing
  // keypoints.
  bool bridges_under_noise = true;
  // sequence: when > 0, the fitted sites may accelerate at most this many times as much as the
  // keypoints (both at model scale; the keypoints' counted as at least jitter_floor [model
  // m/frame^2] per frame): a rougher result is refined again with a stronger acceleration prior,
  // the weakest that meets the cap (jitter_search.hpp). kAutomaticJitterCap: automaticJitterCap
  // of the keypoints' statistics (motion_statistics.hpp). 0: off.
  double jitter_cap = kAutomaticJitterCap;
  // < 0: validate's default floor (CheckThresholds::jitter_floor, m/s^2) at the keypoints' rate.
  double jitter_floor = -1;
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
  Eigen::Vector3d root_shift = Eigen::Vector3d::Zero();  // the shift of every root after placement [m]
  double lambda = 0;                // temporal weight used (2_M and sequence), 0 if none
  double temporal_threshold = 0;    // sequence: threshold of the temporal term's penalty [rad], 0 if none
  std::string temporal_penalty;     // sequence: "huber", "cauchy" (TemporalPenalty) or "quadratic" (threshold 0), empty if none
  double temporal_acceleration = 0; // sequence: weight of the second differences, 0 if no window used them
  // frame and sequence: weight of the links that are not bones (unsteadyLinkWeight), 1 if none
  double unsteady_link_weight = 1;
  double seconds = 0;               // wall time of the fit
  std::vector<Spike> spikes;        // frame and sequence: keypoints dropped as single-frame spikes
  KeypointSequence despiked;        // the input without them, as fitted; empty when spikes is
  int limb_restarts = 0;            // frames where a stuck limb was restarted (frame, sequence)
  JitterCap jitter_cap;             // sequence with a jitter cap: what it did
  // sequence and frame: the keypoints' bone-length spread and its noise (MotionStatistics), which
  // decide the automatic jitter cap
  double length_spread = 0, length_spread_noise = 0;
  // sequence and frame: the keypoints' measured direction noise (MotionStatistics::noise) [rad],
  // and whether the bridges were targets in every frame (BridgeUse::EveryFrame) for it
  double keypoint_noise = 0;
  bool bridges_every_frame = false;
};

// Model size over keypoint size: the sum of the model's local link lengths at qpos0 divided by
// the sum of the keypoints' median link lengths over frames (missing keypoints ignored), over
// the local links whose model sites are their keypoints' own sites.
// Returns 1 when no link has data.
double estimateKeypointScale(const Model& model, const KeypointSequence& keypoints);
// The same with the kinematics run in ws (one mjData less to clear).
double estimateKeypointScale(const Model& model, Workspace& ws, const KeypointSequence& keypoints);

// The jitter floor a fit of keypoints uses [model m/frame^2]: options.jitter_floor, or where it
// is negative validate's default (CheckThresholds::jitter_floor, m/s^2) at the keypoints' rate.
double jitterFloor(const SequenceFitOptions& options, const KeypointSequence& keypoints);

// "frame", "sequence", "1a", "1b" or "2_M".
std::string algorithmName(const SequenceFitOptions& options);

// The keypoints a fit saw: the input, or fit.despiked when the fit dropped spikes from it.
inline const KeypointSequence& fittedKeypoints(const SequenceFit& fit, const KeypointSequence& input) {
  return fit.spikes.empty() ? input : fit.despiked;
}

// Fits every frame with options.algorithm; the root translation then follows the root keypoint,
// scaled, and the whole trajectory moves by options.root_shift (root_placement.hpp). Progress
// goes to log unless options.quiet. Throws kinefit::Error when no frame has any link vector to fit.
SequenceFit fitSequence(const Model& model, const KeypointSequence& keypoints,
                        const SequenceFitOptions& options, std::ostream& log);

// Sets every fitted frame's loss and mean link angle from fit->qpos as it is now: after a stage
// that changed the poses (smoothing, the contact stage), the report must describe the output.
void remeasureFrames(const Model& model, const KeypointSequence& keypoints, SequenceFit* fit);

}  // namespace kinefit::internal
