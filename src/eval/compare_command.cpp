// `kinefit compare`: a fit's joint-angle curves against a reference's (OpenSim's inverse
// kinematics, another fit, a synthetic truth), joint by joint.
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "eval/bench_text.hpp"
#include "eval/curve_agreement.hpp"
#include "eval/score.hpp"
#include "io/coordinate_map.hpp"
#include "io/qpos_file.hpp"
#include "io/storage_file.hpp"
#include "kinefit/error.hpp"
#include "kinefit/evaluation.hpp"
#include "kinefit/model.hpp"
#include "model/model.hpp"
#include "util/angles.hpp"
#include "util/atomic_file.hpp"
#include "util/text.hpp"

namespace kinefit {
using namespace internal;

namespace {

// The reference's curves, one column per match, in radians (the model's sign), frames x matches.
struct ReferenceCurves {
  std::vector<CoordinateMatch> matches;
  Eigen::MatrixXd values;
  std::vector<std::string> notes;  // said once on stderr
};

bool isStorageFile(const std::string& path) {
  const std::string extension = lowerExtension(path);
  return extension == ".mot" || extension == ".sto";
}

ReferenceCurves storageCurves(const internal::Model& model, const CompareCommand& command) {
  const StorageTable table = readStorageFile(command.reference);
  ReferenceCurves curves;
  std::vector<CoordinateMatch> wanted =
      command.map.empty() ? matchJointsByName(model, table.columns) : readCoordinateMap(command.map, model);
  std::vector<std::string> absent;
  for (const CoordinateMatch& match : wanted) {
    if (table.column(match.reference) >= 0) curves.matches.push_back(match);
    else absent.push_back(match.reference);
  }
  if (!absent.empty()) {
    curves.notes.push_back(std::to_string(absent.size()) + " mapped column(s) are not in " + command.reference +
                           " and are left out: " + nameList(absent));
  }
  if (!table.declares_units) {
    curves.notes.push_back(command.reference + " has no inDegrees line: its angles are read as radians, as OpenSim does");
  }
  const double unit = table.in_degrees ? radians(1) : 1.0;
  curves.values.resize(table.rows(), static_cast<Eigen::Index>(curves.matches.size()));
  for (size_t j = 0; j < curves.matches.size(); ++j) {
    const CoordinateMatch& match = curves.matches[j];
    curves.values.col(j) = match.sign * unit * table.values.col(table.column(match.reference));
  }
  return curves;
}

ReferenceCurves qposCurves(const internal::Model& model, const CompareCommand& command) {
  if (!command.map.empty()) {
    throw Error("compare: --map is for a .mot or .sto reference; " + command.reference +
                " is a qpos of the model, whose joints match by name");
  }
  const QposTrajectory qpos = readQposFile(command.reference, model).qpos;
  ReferenceCurves curves;
  std::vector<std::string> names;
  for (int j = 0; j < model.mj->njnt; ++j) names.push_back(model.jointName(j));
  curves.matches = matchJointsByName(model, names);
  curves.values.resize(qpos.rows(), static_cast<Eigen::Index>(curves.matches.size()));
  for (size_t j = 0; j < curves.matches.size(); ++j) curves.values.col(j) = qpos.col(curves.matches[j].qpos);
  return curves;
}

// The matches --joints names, in its order; every name must be a matched joint.
std::vector<size_t> chosenMatches(const ReferenceCurves& curves, const std::string& joints, const std::string& reference) {
  std::vector<size_t> chosen;
  for (const std::string& name : splitCells(joints, ',')) {
    if (name.empty()) continue;
    size_t j = 0;
    while (j < curves.matches.size() && curves.matches[j].joint != name) ++j;
    if (j == curves.matches.size()) {
      throw Error("compare: --joints names '" + printableCell(name) + "', which " + reference +
                  " has no curve for (a hinge joint of the model; with a .mot, mapped by --map or named alike)");
    }
    chosen.push_back(j);
  }
  if (chosen.empty()) throw Error("compare: --joints '" + printableCell(joints) + "' names no joint");
  return chosen;
}

struct JointResult {
  const CoordinateMatch* match = nullptr;
  CurveAgreement agreement;
  bool pass = false;
};

}  // namespace

int runCompare(const CompareCommand& command, std::ostream& out, std::ostream& err) {
  if (command.qpos.empty()) throw Error("compare: --qpos FILE (the fitted trajectory) is required");
  if (command.reference.empty()) throw Error("compare: --reference FILE (.mot, .sto, or a qpos .csv / .npy) is required");
  if (!(command.min_correlation >= -1 && command.min_correlation <= 1)) {
    throw Error("compare: --min-r must lie in [-1, 1]");
  }
  if (!(command.max_sd_deg >= 0) || !std::isfinite(command.max_sd_deg)) {
    throw Error("compare: --max-sd must be a finite number of degrees >= 0");
  }
  const auto model = kinefit::Model::load(command.model, "").shared();  // the MJCF alone: no keypoints here
  const QposTrajectory fit = readQposFile(command.qpos, *model).qpos;
  const ReferenceCurves curves =
      isStorageFile(command.reference) ? storageCurves(*model, command) : qposCurves(*model, command);
  if (curves.matches.empty()) {
    throw Error("compare: no curve of " + command.reference + " is a hinge joint of model " + model->name +
                (command.map.empty()
                     ? " (for another tool's coordinate names give --map, e.g. models/opensim_coordinates.csv)"
                     : ""));
  }
  if (curves.values.rows() != fit.rows()) {
    throw Error("compare: " + command.qpos + " has " + std::to_string(fit.rows()) + " frames, " + command.reference +
                " has " + std::to_string(curves.values.rows()) + "; compare needs the same frames in both");
  }
  const std::vector<int> frames = parseFrameRange(command.frames, static_cast<int>(fit.rows()));
  auto curveOf = [&](const Eigen::MatrixXd& values, Eigen::Index column) {
    Eigen::VectorXd curve(frames.size());
    for (size_t i = 0; i < frames.size(); ++i) curve[i] = values(frames[i], column);
    return curve;
  };

  // Without --joints every matched joint, less those flat in both trajectories.
  std::vector<size_t> chosen;
  if (command.joints.empty()) {
    for (size_t j = 0; j < curves.matches.size(); ++j) chosen.push_back(j);
  } else {
    chosen = chosenMatches(curves, command.joints, command.reference);
  }
  std::vector<JointResult> results;
  int passed = 0, left_out = 0;
  for (size_t j : chosen) {
    JointResult result;
    result.match = &curves.matches[j];
    result.agreement = curveAgreement(curveOf(fit, result.match->qpos), curveOf(curves.values, j));
    if (command.joints.empty() && result.agreement.fit_range < 1e-9 && result.agreement.reference_range < 1e-9) {
      ++left_out;
      continue;
    }
    result.pass = curvesAgree(result.agreement, command.min_correlation, radians(command.max_sd_deg));
    passed += result.pass;
    results.push_back(result);
  }
  if (results.empty()) throw Error("compare: no joint moves in either trajectory over the frames compared");

  if (!command.quiet) {
    for (const std::string& note : curves.notes) err << "compare: " << note << "\n";
    if (left_out > 0) {
      err << "compare: " << left_out << " joint(s) flat in both trajectories left out (name them in --joints to see them)\n";
    }
  }
  std::ostringstream table;
  table << "## Joint-angle curves: " << command.qpos << " against " << command.reference << "\n\n"
        << frames.size() << " frames. A joint passes with r >= " << command.min_correlation
        << " and an offset-free SD <= " << command.max_sd_deg
        << " deg (the SD of the difference once its mean is taken out; the mean, a different neutral pose, is shown"
           " but not judged). r is not defined for a curve that does not move: for a flat reference the SD alone decides,"
           " a flat fit of a moving reference fails.\n\n"
        << "| joint | reference | r | offset-free SD [deg] | offset [deg] | RMS [deg] | range fit / reference [deg] "
           "| pass |\n"
        << "|---|---|---|---|---|---|---|---|\n";
  for (const JointResult& result : results) {
    const CurveAgreement& a = result.agreement;
    std::string verdict = result.pass ? "yes" : "**no**";
    if (a.correlation < -0.5) verdict += " (opposite sign? check the map's sign)";
    const std::string r = a.reference_flat          ? std::string("flat")
                          : std::isfinite(a.correlation) ? fixedText(a.correlation, 3)
                                                         : std::string("fit flat");
    table << "| " << result.match->joint << " | " << (result.match->sign < 0 ? "-" : "") << result.match->reference
          << " | " << r << " | "
          << fixedText(degrees(a.offset_free_sd), 2) << " | " << fixedText(degrees(a.offset), 2) << " | "
          << fixedText(degrees(a.rms), 2) << " | " << fixedText(degrees(a.fit_range), 1) << " / "
          << fixedText(degrees(a.reference_range), 1) << " | " << verdict << " |\n";
  }
  table << "\n" << passed << " of " << results.size() << " joints pass.\n";
  out << table.str();

  if (!command.json_out.empty()) {
    nlohmann::json joints = nlohmann::json::array();
    for (const JointResult& result : results) {
      const CurveAgreement& a = result.agreement;
      joints.push_back({{"joint", result.match->joint},
                        {"reference", result.match->reference},
                        {"sign", result.match->sign},
                        {"r", std::isfinite(a.correlation) ? nlohmann::json(a.correlation) : nlohmann::json(nullptr)},
                        {"offset_free_sd_deg", degrees(a.offset_free_sd)},
                        {"offset_deg", degrees(a.offset)},
                        {"rms_deg", degrees(a.rms)},
                        {"fit_range_deg", degrees(a.fit_range)},
                        {"reference_range_deg", degrees(a.reference_range)},
                        {"pass", result.pass}});
    }
    const nlohmann::json json = {
        {"inputs", {{"model", command.model}, {"qpos", command.qpos}, {"reference", command.reference},
                    {"map", command.map}, {"joints", command.joints}, {"frames", command.frames}}},
        {"frames", frames.size()},
        {"criteria", {{"min_r", command.min_correlation}, {"max_offset_free_sd_deg", command.max_sd_deg}}},
        {"joints", joints},
        {"compared", results.size()},
        {"passed", passed}};
    writeFileAtomically(command.json_out, json.dump(2) + "\n");
    out << "wrote " << command.json_out << "\n";
  }
  return passed == static_cast<int>(results.size()) ? 0 : 1;
}

}  // namespace kinefit
