#include "validate_command.hpp"

#include <cmath>
#include <filesystem>

#include "check_table.hpp"
#include "fit_command.hpp"
#include "kinefit/kinefit.hpp"

namespace kinefit::cli {
namespace fs = std::filesystem;
namespace {

std::string lowerExtension(const std::string& path) {
  std::string extension = fs::path(path).extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return extension;
}

std::string reportPath(const ValidateCommand& command) {
  if (command.out.empty()) return (fs::path(command.qpos).parent_path() / "validation.json").string();
  if (lowerExtension(command.out) == ".json") return command.out;
  return (fs::path(command.out) / "validation.json").string();
}

}  // namespace

int runValidate(const ValidateCommand& command, std::ostream& out, std::ostream& err) {
  if (!(command.fps > 0)) throw Error("validate: --fps must be positive");
  ValidateOptions options;
  options.fps = command.fps;
  options.foot_contact_tolerance = command.foot_contact_tolerance;
  options.thresholds = command.thresholds;
  options.ground = parseGround(command.ground);
  // A layout is needed only for keypoints; the scene includes the humanoid, so its mapping is
  // found by site names.
  const Model model = Model::load(command.model, command.keypoints.empty() ? ""
                                                 : layoutFor(command.keypoints, command.model, command.layout,
                                                             parseKeypointFormat(command.format), command.quiet, err));
  if (command.qpos.empty()) throw Error("validate: --qpos FILE is required");
  const QposFile qpos_file = readQpos(model, command.qpos);
  const QposTrajectory& qpos = qpos_file.qpos;
  const double time_step = qpos_file.time_step;
  if (time_step > 0 && std::abs(1 / time_step - command.fps) > 0.01 * command.fps && !command.quiet) {
    err << "validate: " << command.qpos << " has time steps of " << time_step << " s (" << 1 / time_step
        << " fps) but --fps is " << command.fps << "; jitter and skating use --fps\n";
  }
  KeypointInput keypoints;
  if (!command.keypoints.empty()) {
    // Link directions do not depend on the length unit, so the units only need to be valid.
    KeypointOptions input;
    input.format = parseKeypointFormat(command.format);
    input.up = parseUpAxis(command.up);
    input.metres_per_unit = parseUnits(command.units);
    input.fps = command.fps;
    keypoints = readKeypoints(model, command.keypoints, input);
    if (!command.quiet) printDerived(keypoints.keypoints, err);
  }

  Validation validation = validate(model, qpos, command.keypoints.empty() ? nullptr : &keypoints.keypoints, options);
  validation.report["qpos"] = command.qpos;
  validation.report["keypoints"] = command.keypoints.empty() ? nlohmann::json(nullptr) : nlohmann::json(command.keypoints);
  const std::string path = reportPath(command);
  writeValidation(path, validation);

  if (!command.quiet) {
    out << "validate: " << qpos.rows() << " frames of " << command.qpos << " on " << model.name() << " ("
        << validation.floor << ")\n";
    printCheckTable(validation.checks, out);
  }
  printCheckFailures(validation.checks, out);
  const size_t total = validation.checks.size();
  out << "validation: "
      << (validation.failed ? std::to_string(validation.failed) + " of " + std::to_string(total) + " checks FAIL"
                            : "all " + std::to_string(total) + " checks pass")
      << "; wrote " << path << "\n";
  return validation.failed ? 1 : 0;
}

}  // namespace kinefit::cli
