// Headless physical checks of any qpos trajectory of a model: floor penetration and floating,
// self-penetration, foot skating, jitter, joint ranges and, with keypoints, the link-direction
// error. Only mj_kinematics and mj_collision run per frame.
#pragma once

#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "kinefit/keypoints.hpp"
#include "kinefit/model.hpp"
#include "kinefit/trajectory.hpp"

namespace kinefit {

// The floor: estimated from the fitted feet (applied when reliable), none, or a given height.
// For a fit the height is the floor's z in the keypoints' frame (after the up axis and units,
// metres); for validate it is a horizontal floor at that z in the model's frame.
struct GroundSpec {
  enum class Mode { Auto, None, Height };
  Mode mode = Mode::Auto;
  double height = 0;  // Mode::Height only
};

// Pass/fail limits. Worst-frame limits for what must never happen, means for what accumulates.
struct CheckThresholds {
  double max_floor_penetration = 0.01;  // worst frame [m]
  double max_self_penetration = 0.01;   // worst frame [m]
  double max_mean_float = 0.02;         // mean over frames of the lowest geom's height [m]
  // A foot skates in a frame when it travels faster than this while touching the floor [m/s];
  // 0.5 m/s is GMD's 2.5 cm between adjacent frames at 20 fps.
  double skating_speed = 0.5;
  double max_skating_ratio = 0.1;       // share of frame pairs with a skating foot
  double max_mean_jitter = 10;          // mean over frames [m/s^2], without keypoints
  // With keypoints: the mapped sites' mean acceleration over the keypoints' own (at the model's
  // scale) at most this. A fast motion is jerky by nature; a fit should not add to it.
  double max_jitter_ratio = 1.0;
  // The keypoints' own mean acceleration counts as at least this in that ratio [m/s^2]: a subject
  // standing still leaves both near zero (noise), where a ratio of two tiny numbers says nothing
  // and accelerations a tenth of max_mean_jitter are not jitter anyone sees.
  double jitter_floor = 1.0;
  double joint_range_tolerance = 1e-6;  // worst margin must be >= -this [rad, m for slides]
  double max_mean_link_angle = 10 * M_PI / 180;  // mean over frames [rad]
};

// One check over the whole trajectory.
struct CheckSummary {
  std::string name;   // floor_penetration, float, self_penetration, skating, jitter, joint_range, link_angle
  std::string unit;   // of worst, mean, value and threshold: m, m/frame, m/s^2, rad
  double worst = std::numeric_limits<double>::quiet_NaN();  // largest per-frame value (smallest for joint_range)
  int worst_frame = -1;                                     // -1 when no frame has a value
  double mean = std::numeric_limits<double>::quiet_NaN();   // over the frames that have a value
  std::string tested;  // which statistic meets the threshold: worst, mean, or ratio (a share 0..1)
  double value = std::numeric_limits<double>::quiet_NaN();
  double threshold = 0;
  bool at_most = true;  // pass when value <= threshold; false: when value >= threshold
  bool pass = true;     // also true when nothing was measured
  std::string detail;   // the geom, body pair or joint of the worst frame
};

// A qpos trajectory read from a file.
struct QposFile {
  QposTrajectory qpos;    // frames x nq, every value finite
  double time_step = 0;   // [s] from a time column; 0 without one
};

// Reads kinefit's qpos.csv / qpos.npy or another tool's file with the same numbers: a .csv whose
// header names every qpos of the model in any order (or none of them: then the columns after
// optional frame/time/index ones are the nq values in qpos order), or an .npy of F x nq or nq.
// Throws kinefit::Error naming the file and its line or frame.
QposFile readQpos(const Model& model, const std::string& path);

struct ValidateOptions {
  GroundSpec ground;  // Auto: the model's plane geom, else z = 0
  double fps = 30;                        // the trajectory's rate (jitter, skating speed)
  double foot_contact_tolerance = 0.005;  // a foot geom this close to the floor touches it [m]
  CheckThresholds thresholds;
};

struct Validation {
  std::vector<CheckSummary> checks;  // one per measured check (floor rows only with a floor)
  int failed = 0;
  bool pass() const { return failed == 0; }
  std::string floor;                 // the floor the checks used
  nlohmann::json report;             // validation.json: checks, per-frame values, thresholds
};

// Checks qpos (frames x nq of model) with options; with keypoints (the same frames, prepared for
// model) the link-direction error too. Throws kinefit::Error for mismatched sizes.
Validation validate(const Model& model, const QposTrajectory& qpos, const KeypointSequence* keypoints = nullptr,
                    const ValidateOptions& options = {});

}  // namespace kinefit
