#include "pipeline/validate.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "util/atomic_file.hpp"
#include "kinefit/error.hpp"
#include "physics/fit_physics.hpp"
#include "io/keypoint_input.hpp"
#include "io/keypoint_io.hpp"
#include "model/layout.hpp"
#include "model/model.hpp"
#include "util/paths.hpp"
#include "io/qpos_file.hpp"
#include "util/text.hpp"

namespace kinefit {
namespace fs = std::filesystem;

namespace {

PhysicsCheckOptions checkOptions(const ValidateCommand& command) {
  PhysicsCheckOptions options;
  options.foot_contact_tolerance = command.foot_contact_tolerance;
  if (command.ground == "auto") return options;
  const GroundSpec spec = parseGround(command.ground);
  options.floor = spec.mode != GroundSpec::Mode::None;
  options.use_model_floor = false;
  options.floor_height = spec.height;
  return options;
}

std::string reportPath(const ValidateCommand& command) {
  if (command.out.empty()) return (fs::path(command.qpos).parent_path() / "validation.json").string();
  if (lowerExtension(command.out) == ".json") return command.out;
  return (fs::path(command.out) / "validation.json").string();
}

}  // namespace

int runValidate(const ValidateCommand& command, std::ostream& out, std::ostream& err) {
  if (!(command.fps > 0)) throw Error("validate: --fps must be positive");
  const std::string model_path = resolveDataPath(command.model);
  // A layout is needed only for keypoints; the scene includes the humanoid, so its mapping is
  // found by site names (loadModel).
  const std::shared_ptr<const Model> model =
      command.keypoints.empty() ? modelWithoutLayout(loadMjcf(model_path), model_path)
                                : loadModel(model_path, findLayout(command.layout, modelsDirectory()));
  if (command.qpos.empty()) throw Error("validate: --qpos FILE is required");
  const QposFile qpos_file = readQposFile(command.qpos, *model);
  const QposTrajectory& qpos = qpos_file.qpos;
  const double time_step = qpos_file.time_step;
  if (time_step > 0 && std::abs(1 / time_step - command.fps) > 0.01 * command.fps && !command.quiet) {
    err << "validate: " << command.qpos << " has time steps of " << time_step << " s (" << 1 / time_step
        << " fps) but --fps is " << command.fps << "; jitter and skating use --fps\n";
  }
  KeypointSequence keypoints;
  if (!command.keypoints.empty()) {
    // Link directions do not depend on the length unit, so the units only need to be valid.
    KeypointInputOptions input;
    input.format = command.format;
    input.up = command.up;
    input.units = command.units;
    input.fps = command.fps;
    keypoints = loadKeypoints(*model, command.keypoints, input).keypoints;
  }

  PhysicsWorkspace ws(*model);
  const PhysicsModel checks = makePhysicsModel(model, checkOptions(command), &ws);
  const CheckSeries series =
      checkTrajectory(checks, ws, qpos, command.fps, command.keypoints.empty() ? nullptr : &keypoints);
  const std::vector<CheckSummary> summaries = summarizeChecks(checks, series, command.thresholds);
  const int failed = static_cast<int>(std::count_if(summaries.begin(), summaries.end(),
                                                    [](const CheckSummary& s) { return !s.pass; }));

  nlohmann::json report = {{"kinefit_version", KINEFIT_VERSION},
                           {"model", model_path},
                           {"model_name", model->name},
                           {"qpos", command.qpos},
                           {"keypoints", command.keypoints.empty() ? nlohmann::json(nullptr) : nlohmann::json(command.keypoints)},
                           {"frames", qpos.rows()},
                           {"fps", command.fps},
                           {"floor", describeCheckFloor(checks)},
                           {"foot_contact_tolerance_m", command.foot_contact_tolerance},
                           {"thresholds", checkThresholdsJson(command.thresholds)},
                           {"pass", failed == 0},
                           {"checks", nlohmann::json::array()},
                           {"per_frame", checkFramesJson(checks, series)}};
  nlohmann::json& foot_names = report["foot_geoms"] = nlohmann::json::array();
  for (int g : checks.foot_geoms) {
    const char* name = mj_id2name(model->mj.get(), mjOBJ_GEOM, g);
    foot_names.push_back(name ? nlohmann::json(name) : nlohmann::json(nullptr));
  }
  for (const CheckSummary& s : summaries) report["checks"].push_back(checkSummaryJson(s));

  const std::string path = reportPath(command);
  std::error_code ec;
  if (!fs::path(path).parent_path().empty()) fs::create_directories(fs::path(path).parent_path(), ec);
  writeFileAtomically(path, report.dump(1) + "\n");

  if (!command.quiet) {
    out << "validate: " << qpos.rows() << " frames of " << command.qpos << " on " << model->name << " ("
        << describeCheckFloor(checks) << ")\n";
    printCheckTable(summaries, out);
  }
  printCheckFailures(summaries, out);
  out << "validation: " << (failed ? std::to_string(failed) + " of " + std::to_string(summaries.size()) + " checks FAIL"
                                   : "all " + std::to_string(summaries.size()) + " checks pass")
      << "; wrote " << path << "\n";
  return failed ? 1 : 0;
}

}  // namespace kinefit
