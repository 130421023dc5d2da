// Subject-specific segment lengths: per-segment scale factors estimated from keypoints (the
// scaled MJCF itself is written by model/mjcf_scaling.hpp).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "kinefit/keypoints.hpp"
#include "kinefit/trajectory.hpp"
#include "model/model.hpp"

namespace kinefit::internal {

// One local link of the layout mapping whose model sites are its keypoints' own sites.
struct SegmentScale {
  std::string keypoint_from, keypoint_to;
  std::string site_from, site_to;
  std::vector<std::string> bodies;  // bodies whose frames hold the link's path (they take its factor)
  double model_length = 0;          // site distance at qpos0 [m]
  double keypoint_length = 0;       // median keypoint distance over the frames kept [m]
  int frames_used = 0;              // frames with both keypoints present and not rejected
  int frames_rejected = 0;          // frames dropped as outliers
  double ratio = 0;                 // robust keypoint length / model length (rest pose)
  double factor = 0;                // what the estimate makes of it: scaled_length / model_length
  double scaled_length = 0;         // site distance at qpos0 in the model scaled by the estimate [m]
  bool pose_dependent = false;      // the sites' distance changes with the joints between them
  bool implausible = false;         // too far from the median: treated as unmeasured
};

enum class ModelLengths {
  Rest,         // model link lengths at qpos0
  FittedPoses,  // at poses fitted to the keypoints (see fit_passes)
};

struct ScaleEstimateOptions {
  // Average the factors of mirror-image links (keypoint names with _l/_r, left/right, L/R) and
  // then of mirror-image bodies: monocular estimates of the two sides differ by noise, not anatomy.
  bool average_symmetric = true;
  // A segment whose factor differs from the median factor by more than this ratio is taken as a
  // keypoint placed elsewhere than its model site and treated as unmeasured; except a link
  // between two bodies welded together (the ankle on the foot, the heel on the sole under it),
  // which measures a detail of shape (the ankle's height above the sole) rather than size.
  double max_relative_factor = 1.6;
  // A frame's ratio is an outlier when it deviates from the median by more than outlier_mads
  // times 1.4826 MAD (the MAD scaled to a standard deviation for normal data).
  double outlier_mads = 3.0;
  // Links whose sites sit off the joint axes between them (thorax to nose, thorax to shoulder)
  // change length with the pose; FittedPoses compares each frame with the model at that frame's
  // pose, Rest with the rest pose (biased by a few percent for such links, exact for limbs).
  ModelLengths model_lengths = ModelLengths::FittedPoses;
  int max_pose_frames = 300;  // FittedPoses fits at most this many frames, evenly spread
  // FittedPoses: pass 0 uses rest lengths for pose-independent links (limbs) and their median for
  // the others; each further pass fits the model scaled so far (whose root-to-limb directions
  // then agree with the keypoints) and refines the factors at the fitted poses, until no factor
  // changes by more than 1e-4 or fit_passes passes are done.
  int fit_passes = 6;
  // Factors outside [min_factor, max_factor] are errors (usually keypoints in the wrong units).
  double min_factor = 0.25, max_factor = 4.0;
};

struct ScaleEstimate {
  std::vector<SegmentScale> segments;
  // Every named body except the world: its factor. Bodies on no link take their parent's factor
  // (the root, if on no link, the median link factor).
  std::map<std::string, double> body_scale;
  double median_factor = 1;
};

// Estimates per-segment scale factors (keypoint length / model length) from a keypoint sequence
// in metres, ignoring missing keypoints and outlier frames, and maps them onto bodies: the
// initial factor of a body is the mean of its links' factors weighted by the length of the
// link's path in that body; a least-squares refinement then makes the scaled model's rest link
// lengths match factor x model length where bodies are shared (pelvis: hips and spine). Throws
// kinefit::Error when no link has data or a factor is outside the options' bounds.
ScaleEstimate estimateSegmentScales(const Model& model, const KeypointSequence& keypoints,
                                    const ScaleEstimateOptions& options = {});

// The same with the model's link lengths taken at given poses (keypoints.frames x nq), e.g. a
// fit with the unscaled model; options.model_lengths is ignored.
ScaleEstimate estimateSegmentScales(const Model& model, const KeypointSequence& keypoints, const QposTrajectory& poses,
                                    const ScaleEstimateOptions& options = {});

// Rest-pose (qpos0) lengths [m] of the model's local links, in mapping order.
std::vector<double> restLinkLengths(const Model& model);

}  // namespace kinefit::internal
