#include "summary_command.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

#include "kinefit/error.hpp"
#include "kinefit/outputs.hpp"
#include "shards.hpp"

namespace kinefit::cli {
namespace fs = std::filesystem;
namespace {

// A CSV cell: quoted when it holds a comma, a quote or a line break.
std::string cell(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

std::string number(const nlohmann::json& value) {
  if (value.is_boolean()) return value.get<bool>() ? "true" : "false";
  if (value.is_number_integer()) return std::to_string(value.get<long long>());
  if (!value.is_number()) return "";
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", value.get<double>());
  return text;
}

struct Row {
  std::string folder, input, status;
  nlohmann::json fit;  // null unless status is fitted
};

Row readRow(const fs::path& folder, const std::string& input) {
  Row row{folder.string(), input, "missing", nullptr};
  std::ifstream in(folder / "fit.json");
  if (!in) return row;
  try {
    in >> row.fit;
    row.status = "fitted";
    if (row.input.empty()) row.input = row.fit.value("input", "");
  } catch (const nlohmann::json::exception&) {
    row.status = "unreadable";
    row.fit = nullptr;
  }
  return row;
}

std::vector<Row> findRows(const SummaryCommand& command) {
  std::vector<Row> rows;
  if (!command.inputs.empty()) {
    for (const std::string& input : readInputList(command.inputs)) {
      rows.push_back(readRow(fs::path(command.dir) / fs::path(input).stem(), input));
    }
    return rows;
  }
  if (fs::exists(fs::path(command.dir) / "fit.json")) rows.push_back(readRow(command.dir, ""));
  std::vector<fs::path> folders;
  for (const auto& entry : fs::directory_iterator(command.dir)) {
    if (entry.is_directory() && fs::exists(entry.path() / "fit.json")) folders.push_back(entry.path());
  }
  std::sort(folders.begin(), folders.end());
  for (const fs::path& folder : folders) rows.push_back(readRow(folder, ""));
  return rows;
}

}  // namespace

int runSummary(const SummaryCommand& command, std::ostream& out, std::ostream& err) {
  if (!fs::is_directory(command.dir)) throw Error("summary: " + command.dir + " is not a folder");
  const std::vector<Row> rows = findRows(command);
  if (rows.empty()) throw Error("summary: " + command.dir + " holds no fit.json, nor does any folder in it");

  // The checks in the order the first fits list them.
  std::vector<std::string> checks;
  for (const Row& row : rows) {
    if (row.fit.is_null() || !row.fit["physics"].is_object()) continue;
    for (const auto& check : row.fit["physics"]["checks"]) {
      const std::string name = check.value("name", "");
      if (std::find(checks.begin(), checks.end(), name) == checks.end()) checks.push_back(name);
    }
  }
  std::string csv =
      "folder,input,status,frames,fitted_frames,empty_frames,mean_link_angle_deg,median_link_angle_deg,"
      "max_link_angle_deg,seconds,frames_per_second,root_scale,spikes_dropped,ground_applied,ground_shift_m,"
      "physics_pass,checks_failed";
  for (const std::string& name : checks) csv += "," + name + "," + name + "_pass";
  csv += "\n";
  int missing = 0;
  for (const Row& row : rows) {
    csv += cell(row.folder) + "," + cell(row.input) + "," + row.status;
    if (row.fit.is_null()) {
      ++missing;
      csv += std::string(14 + 2 * checks.size(), ',') + "\n";
      continue;
    }
    const nlohmann::json& totals = row.fit["totals"];
    const nlohmann::json empty = totals.value("empty_frames", nlohmann::json());
    csv += "," + number(totals.value("frames", nlohmann::json())) + "," +
           number(totals.value("fitted_frames", nlohmann::json())) + "," +
           (empty.is_array() ? std::to_string(empty.size()) : number(empty));
    for (const char* key : {"mean_link_angle_deg", "median_link_angle_deg", "max_link_angle_deg", "seconds",
                            "frames_per_second", "root_scale", "spikes_dropped"}) {
      csv += "," + number(totals.value(key, nlohmann::json()));
    }
    const nlohmann::json& ground = row.fit["ground"];
    csv += "," + number(ground.is_object() ? ground.value("applied", nlohmann::json()) : nlohmann::json()) + "," +
           number(ground.is_object() ? ground.value("shift_m", nlohmann::json()) : nlohmann::json());
    const nlohmann::json& physics = row.fit["physics"];
    int failed = 0;
    std::vector<std::string> values(2 * checks.size());
    if (physics.is_object()) {
      for (const auto& check : physics["checks"]) {
        failed += check.value("pass", true) ? 0 : 1;
        const size_t k = std::find(checks.begin(), checks.end(), check.value("name", "")) - checks.begin();
        values[2 * k] = number(check.value("value", nlohmann::json()));
        values[2 * k + 1] = number(check.value("pass", nlohmann::json()));
      }
    }
    csv += "," + (physics.is_object() ? number(physics.value("pass", nlohmann::json())) : "") + "," +
           (physics.is_object() ? std::to_string(failed) : "");
    for (const std::string& value : values) csv += "," + value;
    csv += "\n";
  }
  const std::string path = command.out.empty() ? (fs::path(command.dir) / "summary.csv").string() : command.out;
  writeTextFile(path, csv);
  out << "summary: " << rows.size() - missing << " fitted input(s)";
  if (missing) out << ", " << missing << " without a result";
  out << "; wrote " << path << "\n";
  if (missing) {
    for (const Row& row : rows) {
      if (row.fit.is_null()) err << "summary: " << row.input << ": " << row.status << " (" << row.folder << "/fit.json)\n";
    }
  }
  return missing ? 1 : 0;
}

}  // namespace kinefit::cli
