// Keypoint sequences, the fitter's input: reading them from a file or an array in any up axis
// and unit, and bringing them into kinefit's world frame (metres, z up).
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "kinefit/model.hpp"

namespace kinefit {

// frames x keypoints x 3D points. As a fit takes it: the layout's keypoints (input ones, then
// its virtual ones), world frame, metres, z up.
struct KeypointSequence {
  int frames = 0;
  int keypoints = 0;
  double fps = 30.0;
  bool fps_from_file = false;  // fps is the file's own frame rate (TRC DataRate), not the caller's
  std::string units;           // "m", "cm" or "mm" as the file declares them (TRC); empty: unknown
  int first_frame = 0;         // index in the file of frame 0 (after selectFrames)
  std::string source;  // file the sequence was read from, for messages
  // Keypoints the file lacks that were derived from others as the layout's fallback says, each
  // as "pelvis = mean(hip_l, hip_r)": a caller says so once.
  std::vector<std::string> derived;
  // frames x keypoints x 3, row-major; a keypoint with any NaN coordinate is missing.
  std::vector<double> xyz;
  // frames x keypoints; 1 where a confidence column was absent. Empty means all 1.
  std::vector<double> confidence;

  Eigen::Map<const Eigen::Vector3d> point(int frame, int keypoint) const {
    return Eigen::Map<const Eigen::Vector3d>(&xyz[(static_cast<size_t>(frame) * keypoints + keypoint) * 3]);
  }
  Eigen::Map<Eigen::Vector3d> point(int frame, int keypoint) {
    return Eigen::Map<Eigen::Vector3d>(&xyz[(static_cast<size_t>(frame) * keypoints + keypoint) * 3]);
  }
  bool present(int frame, int keypoint) const {
    const auto p = point(frame, keypoint);
    return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
  }
};

enum class KeypointFormat { Auto, Text, Npy, Csv, Trc };  // Auto: by extension, else text

// The input axis that points up: axis 0..2 (x, y, z) and sign +-1. MotionBERT and camera-space
// output: -y; OpenSim and Pose2Sim TRC: +y.
struct UpAxis {
  int axis = 2;
  int sign = 1;
};

// Frames [begin, end) of a sequence, 0-based, as in Python: a missing end runs to the end, a
// missing begin starts at 0, negative numbers count from the end. Unlike Python, a range that
// reaches outside the sequence or selects no frame is an error.
struct FrameRange {
  std::optional<long long> begin, end;
  std::string text;  // as given, for messages; empty = every frame
};

struct KeypointOptions {
  KeypointFormat format = KeypointFormat::Auto;
  UpAxis up;
  double metres_per_unit = 0;  // 0: the file's own units (TRC header), else guessed from link lengths
  double fps = 0;              // 0: the file's rate (TRC DataRate), else 30
  double min_confidence = 0;   // keypoints with a lower confidence are missing
  FrameRange frames;
};

// A sequence ready to fit, and what was done to it.
struct KeypointInput {
  KeypointSequence keypoints;   // the layout's keypoints (virtual ones added), z up, metres
  double metres_per_unit = 1;   // the conversion applied
  std::string units;            // "m", "cm", "mm" or the factor, for reports
  int dropped_low_confidence = 0;
};

// The shipped layout a named keypoint file calls for (`--layout auto`): of the layouts with a
// mapping onto mjcf whose every required keypoint is a marker or column of the file (by name or
// alias) or derived through its fallback, the one that takes the most of them. reason says which
// and how the others fared. Throws kinefit::Error for a file that holds keypoints by position
// (text, npy) and when no layout fits, naming what each lacks.
struct LayoutChoice {
  std::string layout;
  std::string reason;
};
LayoutChoice chooseLayout(const std::string& path, const std::string& mjcf,
                          KeypointFormat format = KeypointFormat::Auto);

// Reads a keypoint file (.txt, .npy, .csv, .trc; README "Input formats") with the names of
// model's layout, then prepares it as prepareKeypoints does. Throws kinefit::Error naming the
// file and its line or frame.
KeypointInput readKeypoints(const Model& model, const std::string& path, const KeypointOptions& options = {});

// Prepares keypoints as a file holds them (frames x the layout's input keypoints, the file's own
// axes and units, NaN = missing, optional confidences): drops low-confidence points, selects
// frames, adds the layout's virtual keypoints, turns options.up to +z and converts to metres.
KeypointInput prepareKeypoints(const Model& model, KeypointSequence raw, const KeypointOptions& options = {});

// Writes a sequence of the layout's input keypoints by extension: .csv (named columns), .npy
// (F x J x 3 float64), anything else the reference text layout; atomically.
void writeKeypoints(const std::string& path, const KeypointSequence& keypoints,
                    const std::vector<std::string>& names);

}  // namespace kinefit
