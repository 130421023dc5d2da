// `kinefit validate`: the physical checks of kinefit::validate on any qpos trajectory of a model
// (qpos.csv or qpos.npy, from kinefit or another tool), as a table on stdout and validation.json.
#pragma once

#include <ostream>
#include <string>

#include "kinefit/validate.hpp"

namespace kinefit::cli {

struct ValidateCommand {
  std::string model = "mjcf/scene.xml";
  std::string qpos;              // qpos.csv (header "frame,time,<qpos names>") or qpos.npy (frames x nq)
  std::string keypoints;         // optional: adds the link-direction check
  std::string layout = "h36m17"; // used only with keypoints
  std::string format = "auto";   // keypoint file format: auto | txt | npy | csv
  std::string up = "z";          // the keypoints' up axis
  std::string units = "auto";    // the keypoints' units; directions do not depend on them
  // Folder for validation.json, or a file name ending in .json; empty = the qpos file's folder.
  std::string out;
  // auto: the model's plane geom, or z = 0 when it has none; none: no floor checks; or a height
  // [m] for a horizontal floor that replaces the model's.
  std::string ground = "auto";
  double fps = 30;                       // frame rate of the trajectory (jitter, skating speed)
  double foot_contact_tolerance = 0.005; // [m]
  CheckThresholds thresholds;
  bool quiet = false;                    // only the final verdict line on out
};

// Runs the checks and writes validation.json atomically. Returns 0 when every check passes, 1
// when one fails; throws kinefit::Error for bad input (missing files, a qpos file whose column
// count or names do not fit the model, keypoints of another length).
int runValidate(const ValidateCommand& command, std::ostream& out, std::ostream& err);

}  // namespace kinefit::cli
