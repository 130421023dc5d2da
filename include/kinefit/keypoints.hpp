// A sequence of 3D keypoints: the fitter's input, in kinefit's world frame (metres, z up).
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <string>
#include <vector>

namespace kinefit {

struct KeypointSequence {
  int frames = 0;
  int keypoints = 0;
  double fps = 30.0;
  bool fps_from_file = false;  // fps is the file's own frame rate (TRC DataRate), not the caller's
  std::string units;           // "m", "cm" or "mm" as the file declares them (TRC); empty: unknown
  int first_frame = 0;         // index in the file of frame 0 (after selectFrames)
  std::string source;  // file the sequence was read from, for messages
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

}  // namespace kinefit
