// A `kinefit fit` folder read back for a report: fit.json's summary-level fields, the model that
// was fitted (model_scaled.xml when present), qpos.npy and, when its file is still there, the
// keypoints as the fit read them. Per-frame values come from kinefit::validate, not fit.json.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

#include "kinefit/keypoints.hpp"
#include "kinefit/model.hpp"
#include "kinefit/trajectory.hpp"
#include "kinefit/validate.hpp"

namespace kinefit::internal {

struct FitFolder {
  std::string dir;
  nlohmann::json fit;                     // fit.json
  std::string model_path;                 // the MJCF loaded
  std::optional<kinefit::Model> model;           // with the layout when the keypoints are there
  QposTrajectory qpos;
  double fps = 30;
  std::optional<KeypointInput> keypoints;
  std::string keypoints_path;             // as fit.json names it
  double keypoint_scale = 1;              // totals.root_scale
  Eigen::Vector3d root_shift = Eigen::Vector3d::Zero();  // totals.root_shift_m (zero when absent)
  double ground_shift = 0;                // ground.shift_m
  Validation validation;                  // validate() of qpos (with the keypoints when there)
  std::vector<std::string> notes;         // what could not be read back, one line each
};

// Reads dir. Throws kinefit::Error for a folder without fit.json or qpos.npy, a fit.json that is
// not JSON or lacks "model", and a qpos that does not fit the model.
FitFolder readFitFolder(const std::string& dir);

}  // namespace kinefit::internal
