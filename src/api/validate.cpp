// kinefit::validate and readQpos (kinefit/validate.hpp).
#include "kinefit/validate.hpp"

#include <algorithm>

#include "api/reports.hpp"
#include "io/qpos_file.hpp"
#include "kinefit/error.hpp"
#include "physics/fit_physics.hpp"
#include "physics/physics_checks.hpp"

namespace kinefit {

QposFile readQpos(const Model& model, const std::string& path) { return internal::readQposFile(path, model.impl()); }

Validation validate(const Model& model, const QposTrajectory& qpos, const KeypointSequence* keypoints,
                    const ValidateOptions& options) {
  if (!(options.fps > 0)) throw Error("validate: --fps must be positive");
  if (keypoints && !model.hasLayout()) {
    throw Error("validate: keypoints need a model loaded with a layout (" + model.path() + " has none)");
  }
  internal::PhysicsCheckOptions check_options;
  check_options.foot_contact_tolerance = options.foot_contact_tolerance;
  if (options.ground.mode != GroundSpec::Mode::Auto) {
    check_options.floor = options.ground.mode != GroundSpec::Mode::None;
    check_options.use_model_floor = false;
    check_options.floor_height = options.ground.height;
  }
  internal::PhysicsWorkspace ws(model.impl());
  const internal::PhysicsModel checks = internal::makePhysicsModel(model.shared(), check_options, &ws);
  const internal::CheckSeries series = internal::checkTrajectory(checks, ws, qpos, options.fps, keypoints);

  Validation validation;
  validation.checks = internal::summarizeChecks(checks, series, options.thresholds);
  validation.failed = static_cast<int>(std::count_if(validation.checks.begin(), validation.checks.end(),
                                                     [](const CheckSummary& s) { return !s.pass; }));
  validation.floor = internal::describeCheckFloor(checks);
  nlohmann::json& report = validation.report;
  report = {{"kinefit_version", KINEFIT_VERSION},
            {"model", model.path()},
            {"model_name", model.name()},
            {"frames", qpos.rows()},
            {"fps", options.fps},
            {"floor", validation.floor},
            {"foot_contact_tolerance_m", options.foot_contact_tolerance},
            {"thresholds", internal::checkThresholdsJson(options.thresholds)},
            {"pass", validation.pass()},
            {"checks", nlohmann::json::array()},
            {"per_frame", internal::checkFramesJson(checks, series)}};
  nlohmann::json& foot_names = report["foot_geoms"] = nlohmann::json::array();
  for (int g : checks.foot_geoms) {
    const char* name = mj_id2name(model.mujoco(), mjOBJ_GEOM, g);
    foot_names.push_back(name ? nlohmann::json(name) : nlohmann::json(nullptr));
  }
  for (const CheckSummary& s : validation.checks) report["checks"].push_back(internal::checkSummaryJson(s));
  return validation;
}

}  // namespace kinefit
