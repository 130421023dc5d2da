#include "validate.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "atomic_file.hpp"
#include "error.hpp"
#include "fit_physics.hpp"
#include "keypoint_input.hpp"
#include "keypoint_io.hpp"
#include "layout.hpp"
#include "model.hpp"
#include "npy.hpp"
#include "paths.hpp"

namespace kinefit {
namespace fs = std::filesystem;

namespace {

std::string lowercase(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

std::string trim(const std::string& text) {
  const size_t begin = text.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return "";
  return text.substr(begin, text.find_last_not_of(" \t\r") - begin + 1);
}

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream stream(line);
  std::string cell;
  while (std::getline(stream, cell, ',')) cells.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') cells.push_back("");
  return cells;
}

bool parseNumber(const std::string& text, double* value) {
  if (text.empty()) return false;
  char* end = nullptr;
  *value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size();
}

// The order in which a CSV's value columns fill qpos: by name when the header names exactly the
// model's qpos columns (any order), by position when it names none of them.
std::vector<int> columnOrder(const std::string& path, const std::vector<std::string>& header,
                             const std::vector<std::string>& names) {
  std::vector<int> order(names.size());
  int matched = 0;
  for (size_t c = 0; c < header.size(); ++c) {
    const auto it = std::find(names.begin(), names.end(), header[c]);
    order[c] = it == names.end() ? -1 : static_cast<int>(it - names.begin());
    matched += it != names.end();
  }
  if (matched == 0) {
    for (size_t c = 0; c < order.size(); ++c) order[c] = static_cast<int>(c);
    return order;
  }
  std::vector<char> seen(names.size(), 0);
  for (int k : order) {
    if (k >= 0) seen[k] = 1;
  }
  std::string missing;
  for (size_t k = 0; k < names.size(); ++k) {
    if (!seen[k]) missing += (missing.empty() ? "" : ", ") + names[k];
  }
  if (!missing.empty()) {
    throw Error(path + ": the header names some of the model's qpos columns but not " + missing +
                " (a trajectory of another model?)");
  }
  return order;
}

// Reads qpos.csv as kinefit writes it (fit_output.cpp, qposCsv): an optional header whose
// leading frame/time/index columns are skipped, then nq values per row.
QposTrajectory readQposCsv(const std::string& path, const Model& model, double* time_step) {
  std::ifstream file(path);
  if (!file) throw Error(path + ": cannot open the qpos file");
  const std::vector<std::string> names = model.qposNames();
  const int nq = model.mj->nq;
  std::vector<std::vector<std::string>> rows;
  std::vector<int> lines;
  std::string line;
  for (int number = 1; std::getline(file, line); ++number) {
    if (trim(line).empty()) continue;
    rows.push_back(splitCsv(line));
    lines.push_back(number);
  }
  if (rows.empty()) throw Error(path + ": the qpos file is empty");
  double probe = 0;
  const bool has_header = !parseNumber(rows[0][0], &probe);
  std::vector<std::string> header = has_header ? rows[0] : std::vector<std::string>();
  size_t skip = 0;
  int time_column = -1;
  while (skip < header.size()) {
    const std::string name = lowercase(header[skip]);
    if (name != "frame" && name != "time" && name != "index") break;
    if (name == "time") time_column = static_cast<int>(skip);
    ++skip;
  }
  const size_t columns = has_header ? header.size() : rows[0].size();
  if (columns - skip != static_cast<size_t>(nq)) {
    throw Error(path + ": has " + std::to_string(columns - skip) + " qpos columns" +
                (skip ? " (after " + std::to_string(skip) + " frame/time columns)" : std::string()) +
                ", but model '" + model.name + "' (" + model.mjcf_path + ") has nq = " + std::to_string(nq) +
                "; expected a header \"frame,time,<" + std::to_string(nq) + " qpos names>\" as kinefit writes");
  }
  const std::vector<int> order =
      has_header ? columnOrder(path, std::vector<std::string>(header.begin() + skip, header.end()), names)
                 : columnOrder(path, {}, names);
  const size_t first = has_header ? 1 : 0;
  if (rows.size() == first) throw Error(path + ": has a header but no frames");
  QposTrajectory qpos(static_cast<Eigen::Index>(rows.size() - first), nq);
  std::vector<double> times;
  for (size_t r = first; r < rows.size(); ++r) {
    const std::string where = path + ":" + std::to_string(lines[r]);
    if (rows[r].size() != columns) {
      throw Error(where + ": has " + std::to_string(rows[r].size()) + " columns, the file's first row has " +
                  std::to_string(columns));
    }
    for (size_t c = skip; c < columns; ++c) {
      double value = 0;
      if (!parseNumber(rows[r][c], &value) || !std::isfinite(value)) {
        throw Error(where + ": column " + std::to_string(c + 1) + " is '" + rows[r][c] + "', expected a finite number");
      }
      qpos(static_cast<Eigen::Index>(r - first), order[c - skip]) = value;
    }
    double time = 0;
    if (time_column >= 0 && parseNumber(rows[r][time_column], &time)) times.push_back(time);
  }
  *time_step = times.size() >= 2 && times.size() == rows.size() - first
                   ? (times.back() - times.front()) / (times.size() - 1)
                   : 0;
  return qpos;
}

QposTrajectory readQposNpy(const std::string& path, const Model& model) {
  const NpyArray array = readNpy(path);
  const int nq = model.mj->nq;
  std::string shape;
  for (size_t d : array.shape) shape += (shape.empty() ? "" : " x ") + std::to_string(d);
  const bool one_frame = array.shape.size() == 1 && array.shape[0] == static_cast<size_t>(nq);
  if (!one_frame && (array.shape.size() != 2 || array.shape[1] != static_cast<size_t>(nq))) {
    throw Error(path + ": has shape " + (shape.empty() ? "()" : shape) + ", but model '" + model.name + "' (" +
                model.mjcf_path + ") has nq = " + std::to_string(nq) + "; expected frames x " + std::to_string(nq));
  }
  const Eigen::Index frames = one_frame ? 1 : static_cast<Eigen::Index>(array.shape[0]);
  if (frames == 0) throw Error(path + ": has no frames");
  QposTrajectory qpos(frames, nq);
  for (Eigen::Index i = 0; i < qpos.size(); ++i) {
    if (!std::isfinite(array.data[i])) {
      throw Error(path + ": frame " + std::to_string(i / nq) + " has a non-finite value in column " +
                  std::to_string(i % nq));
    }
    qpos.data()[i] = array.data[i];
  }
  return qpos;
}

QposTrajectory readQpos(const std::string& path, const Model& model, double* time_step) {
  std::error_code ec;
  if (path.empty()) throw Error("validate: --qpos FILE is required");
  if (!fs::is_regular_file(path, ec)) throw Error(path + ": qpos file not found");
  *time_step = 0;
  if (lowercase(fs::path(path).extension().string()) == ".npy") return readQposNpy(path, model);
  return readQposCsv(path, model, time_step);
}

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
  if (lowercase(fs::path(command.out).extension().string()) == ".json") return command.out;
  return (fs::path(command.out) / "validation.json").string();
}

// Display scale and unit for the table: millimetres and degrees read better than m and rad.
}  // namespace

int runValidate(const ValidateCommand& command, std::ostream& out, std::ostream& err) {
  if (!(command.fps > 0)) throw Error("validate: --fps must be positive");
  const std::string model_path = resolveDataPath(command.model);
  // A layout is needed only for keypoints; the scene includes the humanoid, so its mapping is
  // found by site names (loadModel).
  const std::shared_ptr<const Model> model =
      command.keypoints.empty() ? modelWithoutLayout(loadMjcf(model_path), model_path)
                                : loadModel(model_path, findLayout(command.layout, modelsDirectory()));
  double time_step = 0;
  const QposTrajectory qpos = readQpos(command.qpos, *model, &time_step);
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
