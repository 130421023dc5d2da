#include "report/fit_folder.hpp"

#include <filesystem>
#include <fstream>

#include "kinefit/error.hpp"
#include "kinefit/option_text.hpp"

namespace kinefit::internal {
namespace fs = std::filesystem;
namespace {

std::string textOr(const nlohmann::json& json, const char* key, const std::string& fallback) {
  return json.is_object() && json.contains(key) && json[key].is_string() ? json[key].get<std::string>() : fallback;
}

double numberOr(const nlohmann::json& json, const char* key, double fallback) {
  return json.is_object() && json.contains(key) && json[key].is_number() ? json[key].get<double>() : fallback;
}

// The keypoint file as the fit read it: its own options (format, up axis, units, frames).
KeypointInput readFittedKeypoints(const kinefit::Model& model, const std::string& path, const nlohmann::json& options,
                                  double fps) {
  KeypointOptions input;
  input.format = parseKeypointFormat(textOr(options, "format", "auto"));
  input.up = parseUpAxis(textOr(options, "up", "z"));
  input.metres_per_unit = parseUnits(textOr(options, "units", "auto"));
  input.fps = fps;
  input.min_confidence = numberOr(options, "min_confidence", 0);
  input.frames = parseFrameRange(textOr(options, "frames", ""));
  return readKeypoints(model, path, input);
}

}  // namespace

FitFolder readFitFolder(const std::string& dir) {
  FitFolder folder;
  folder.dir = dir;
  const fs::path root(dir);
  const fs::path json_path = root / "fit.json", qpos_path = root / "qpos.npy";
  if (!fs::is_directory(root)) throw Error("report: " + dir + " is not a folder (expected a kinefit fit --out folder)");
  if (!fs::exists(json_path)) throw Error("report: " + dir + " has no fit.json (expected a kinefit fit --out folder)");
  if (!fs::exists(qpos_path)) throw Error("report: " + dir + " has no qpos.npy (expected a kinefit fit --out folder)");
  std::ifstream in(json_path);
  folder.fit = nlohmann::json::parse(in, nullptr, false);
  if (folder.fit.is_discarded() || !folder.fit.is_object()) throw Error("report: " + json_path.string() + " is not JSON");
  if (!folder.fit.contains("model") || !folder.fit["model"].is_string()) {
    throw Error("report: " + json_path.string() + " has no \"model\"");
  }
  const nlohmann::json& options = folder.fit.value("options", nlohmann::json::object());
  const nlohmann::json& totals = folder.fit.value("totals", nlohmann::json::object());
  const nlohmann::json& ground = folder.fit.value("ground", nlohmann::json::object());
  folder.fps = numberOr(folder.fit, "fps", 30);
  folder.keypoint_scale = numberOr(totals, "root_scale", 1);
  const nlohmann::json shift = totals.value("root_shift_m", nlohmann::json::array());
  if (shift.is_array() && shift.size() == 3 && shift[0].is_number() && shift[1].is_number() && shift[2].is_number()) {
    folder.root_shift = {shift[0].get<double>(), shift[1].get<double>(), shift[2].get<double>()};
  }
  folder.ground_shift = ground.is_object() && ground.value("applied", false) ? numberOr(ground, "shift_m", 0) : 0;
  const fs::path scaled = root / "model_scaled.xml";
  folder.model_path = fs::exists(scaled) ? scaled.string() : folder.fit["model"].get<std::string>();

  folder.keypoints_path = textOr(options, "keypoints", textOr(folder.fit, "input", ""));
  const std::string layout = textOr(folder.fit, "layout", textOr(options, "layout", ""));
  const bool have_keypoints = !folder.keypoints_path.empty() && fs::exists(folder.keypoints_path) && !layout.empty();
  if (!have_keypoints && !folder.keypoints_path.empty()) {
    folder.notes.push_back("keypoints " + folder.keypoints_path +
                           " not found from here: no keypoints drawn and no link-direction error plotted");
  }
  folder.model = kinefit::Model::load(folder.model_path, have_keypoints ? layout : "");
  folder.qpos = readQpos(*folder.model, qpos_path.string()).qpos;
  if (have_keypoints) {
    KeypointInput keypoints = readFittedKeypoints(*folder.model, folder.keypoints_path, options, folder.fps);
    if (keypoints.keypoints.frames == folder.qpos.rows()) {
      folder.keypoints = std::move(keypoints);
    } else {
      folder.notes.push_back("keypoints " + folder.keypoints_path + " have " +
                             std::to_string(keypoints.keypoints.frames) + " frames, qpos.npy " +
                             std::to_string(folder.qpos.rows()) + ": not used");
    }
  }
  ValidateOptions validate_options;
  validate_options.fps = folder.fps;
  folder.validation = validate(*folder.model, folder.qpos, folder.keypoints ? &folder.keypoints->keypoints : nullptr,
                               validate_options);
  return folder;
}

}  // namespace kinefit::internal
