#include "pipeline/commands.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <nlohmann/json.hpp>
#include <vector>

#include "util/atomic_file.hpp"
#include "physics/contact_fit.hpp"
#include "kinefit/error.hpp"
#include "pipeline/fit_output.hpp"
#include "physics/fit_physics.hpp"
#include "physics/ground.hpp"
#include "io/initial_pose.hpp"
#include "model/inspect.hpp"
#include "io/keypoint_input.hpp"
#include "io/keypoint_io.hpp"
#include "io/keypoint_write.hpp"
#include "model/layout.hpp"
#include "model/model.hpp"
#include "model/mjcf_scaling.hpp"
#include "solve/segment_scales.hpp"
#include "io/motion_export.hpp"
#include "util/npy.hpp"
#include "util/paths.hpp"
#include "solve/sequence_fit.hpp"
#include "solve/smoothing.hpp"
#include "eval/synthetic.hpp"
#include "util/text.hpp"
#include "solve/spike_filter.hpp"
#include "model/virtual_keypoints.hpp"

#include <unistd.h>
#include <map>

namespace kinefit {
namespace fs = std::filesystem;


namespace {

ContactFitOptions parseContactTerms(const std::string& text) {
  ContactFitOptions options;
  options.floor = options.self = options.stance = false;
  for (const std::string& item : splitCells(text, ',')) {
    if (item == "floor") {
      options.floor = true;
    } else if (item == "self") {
      options.self = true;
    } else if (item == "stance") {
      options.stance = true;
    } else if (!item.empty()) {
      throw Error("fit: --contact-terms takes a comma list of floor, self and stance, got '" + item + "'");
    }
  }
  return options;
}

MotionExportOptions parseExports(const std::string& text, int keyframe) {
  MotionExportOptions options;
  options.mot = options.poses = options.velocities = false;
  options.keyframe = keyframe;
  for (const std::string& item : splitCells(text, ',')) {
    if (item == "all") {
      options.mot = options.poses = options.velocities = true;
    } else if (item == "mot") {
      options.mot = true;
    } else if (item == "poses") {
      options.poses = true;
    } else if (item == "velocities") {
      options.velocities = true;
    } else if (!item.empty()) {
      throw Error("fit: unknown --export '" + item + "'; expected mot, poses, velocities or all");
    }
  }
  return options;
}

// A scaled copy of the model for --scale: estimated from the keypoints or given. Written to a
// temporary file (moved into the output folder only when the fit succeeds).
std::shared_ptr<const Model> scaledModel(const Model& model, const KeypointSequence& keypoints, const std::string& spec_text,
                                         const std::string& temporary_path, nlohmann::json* report) {
  const ScaleSpec spec = parseScaleSpec(spec_text);
  std::map<std::string, double> body_scale;
  switch (spec.mode) {
    case ScaleSpec::Mode::None: return nullptr;
    case ScaleSpec::Mode::Uniform: body_scale = uniformBodyScale(model, spec.factor); break;
    case ScaleSpec::Mode::PerBody: body_scale = spec.bodies; break;
    case ScaleSpec::Mode::Auto: {
      const ScaleEstimate estimate = estimateSegmentScales(model, keypoints);
      body_scale = estimate.body_scale;
      nlohmann::json segments = nlohmann::json::array();
      for (const SegmentScale& s : estimate.segments) {
        segments.push_back({{"from", s.keypoint_from},
                            {"to", s.keypoint_to},
                            {"model_length_m", s.model_length},
                            {"keypoint_length_m", s.keypoint_length},
                            {"factor", s.factor},
                            {"scaled_length_m", s.scaled_length},
                            {"implausible", s.implausible}});
      }
      (*report)["segments"] = segments;
      (*report)["median_factor"] = estimate.median_factor;
      break;
    }
  }
  (*report)["body_scale"] = body_scale;
  writeScaledMjcf(model.mjcf_path, body_scale, temporary_path);
  return loadModel(temporary_path, model.layout);
}

}  // namespace

namespace {

// Removes a temporary file when the fit leaves runFit, successfully or not.
struct TemporaryFile {
  std::string path;
  ~TemporaryFile() {
    std::error_code ec;
    if (!path.empty()) fs::remove(path, ec);
  }
};

std::string readWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot read the scaled model");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

GroundSpec parseFitGround(const std::string& text) {
  try {
    return parseGround(text);
  } catch (const Error& e) {
    throw Error(std::string("fit: ") + e.what());
  }
}

nlohmann::json vectorJson(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

}  // namespace

int runFit(const FitCommand& command, std::ostream& out, std::ostream& err) {
  // Every option is checked before any work, so that a typo costs no fitting time.
  if (command.out.empty()) throw Error("fit: --out DIR is required");
  if (command.fps < 0) throw Error("fit: --fps must be positive");
  if (!(command.lambda >= 0)) throw Error("fit: --lambda must be zero or positive");
  SequenceFitOptions options;
  parseAlgorithm(command.algorithm, &options);
  const MotionExportOptions exports = parseExports(command.exports, command.keyframe);
  if (command.keyframe < -1) throw Error("fit: --keyframe must be a frame number (0-based), got " + std::to_string(command.keyframe));
  if (command.smooth_window != 0 && (command.smooth_window < 3 || command.smooth_window % 2 == 0 ||
                                     command.smooth_order < 0 || command.smooth_order >= command.smooth_window)) {
    throw Error("fit: --smooth-window must be odd, at least 3 and larger than --smooth-order");
  }
  parseScaleSpec(command.scale);
  const GroundSpec ground = parseFitGround(command.ground);
  std::shared_ptr<const Model> model = loadModelAndLayout(command.model, command.layout);

  KeypointInputOptions input_options;
  input_options.format = command.format;
  input_options.up = command.up;
  input_options.units = command.units;
  input_options.fps = command.fps;
  input_options.min_confidence = command.min_confidence;
  input_options.frames = command.frames;
  const KeypointInput input = loadKeypoints(*model, command.keypoints, input_options);
  const KeypointSequence& keypoints = input.keypoints;
  if (command.smooth_window > keypoints.frames) {
    throw Error("fit: --smooth-window " + std::to_string(command.smooth_window) + " is longer than the " +
                std::to_string(keypoints.frames) + " frames fitted of " + command.keypoints);
  }
  if (command.keyframe >= keypoints.frames) {
    throw Error("fit: --keyframe " + std::to_string(command.keyframe) + " is outside the " +
                std::to_string(keypoints.frames) + " frames fitted (0.." + std::to_string(keypoints.frames - 1) +
                ") of " + command.keypoints);
  }

  nlohmann::json scale_report;
  TemporaryFile scaled_temporary{uniqueTemporaryPath("kinefit_model_scaled_", ".xml")};
  if (auto scaled = scaledModel(*model, keypoints, command.scale, scaled_temporary.path, &scale_report)) model = scaled;

  if (!command.init.empty()) options.initial_qpos = readInitialPose(*model, command.init);
  options.patch.lambda = command.lambda;
  options.quiet = command.quiet;
  options.drop_spikes = !command.keep_spikes;
  options.frame.neutral_weight = command.neutral_weight;
  options.frame.max_evaluations = command.max_evaluations;
  SequenceFit fit = fitSequence(*model, input.keypoints, options, err);
  // Everything after the fit (floor, contacts, remeasured errors, checks) sees the keypoints the
  // fit saw: without the single-frame spikes it dropped.
  const KeypointSequence& fitted = fittedKeypoints(fit, input.keypoints);
  if (command.smooth_window > 0) fit.qpos = savitzkyGolay(*model, fit.qpos, command.smooth_window, command.smooth_order);
  // After smoothing: a constant shift commutes with it, and the keyframe and exports see it.
  std::unique_ptr<FitPhysics> physics;
  if (command.checks || command.contacts || ground.mode == GroundSpec::Mode::Auto) {
    physics = std::make_unique<FitPhysics>(model);
  }
  const GroundPlacement placement = placeOnGround(*model, physics.get(), fitted, ground, &fit);
  // On the floor first: the contact terms hold the body on the floor the checks use.
  nlohmann::json contacts_json = nullptr;
  if (command.contacts) {
    const ContactModel contact_model(model, physics->checks, parseContactTerms(command.contact_terms));
    ContactWorkspace contact_ws(contact_model);
    const ContactFitReport contact_report =
        refineContacts(contact_model, contact_ws, fitted, &fit.qpos, command.quiet, err);
    contacts_json = contactReportJson(contact_model, contact_report);
  }
  if (command.contacts || command.smooth_window > 0) remeasureFrames(*model, fitted, &fit);

  for (int f : fit.empty_frames) {
    if (!command.quiet) err << "frame " << f << ": no link vector to fit (keypoints missing); kept the previous pose\n";
  }
  if (!fit.spikes.empty() && !command.quiet) {
    err << "dropped " << fit.spikes.size() << " single-frame spike(s) of keypoint tracks (--keep-spikes fits them):";
    for (size_t i = 0; i < fit.spikes.size() && i < 5; ++i) {
      const Spike& spike = fit.spikes[i];
      char line[160];
      // Frames count from 0 in the fitted range, as everywhere else in the output.
      std::snprintf(line, sizeof line, "%s frame %d %s %.3f m off its track", i ? ";" : "", spike.frame,
                    model->layout.keypoints[spike.keypoint].c_str(), spike.distance);
      err << line;
    }
    err << (fit.spikes.size() > 5 ? "; ... (fit.json \"spikes\")\n" : "\n");
  }
  if (input.dropped_low_confidence > 0 && !command.quiet) {
    err << "dropped " << input.dropped_low_confidence << " keypoints below confidence " << command.min_confidence << "\n";
  }
  if (!command.quiet && ground.mode != GroundSpec::Mode::None) {
    char shift[96] = "";
    if (placement.applied) std::snprintf(shift, sizeof shift, "; moved the body by %+.4f m", placement.shift);
    err << "ground: " << placement.reason << shift << "\n";
  }

  std::unique_ptr<FitChecks> checks;
  if (command.checks) checks = std::make_unique<FitChecks>(checkFit(*physics, fit.qpos, keypoints.fps, &fitted));

  nlohmann::json options_json = {
      {"keypoints", command.keypoints}, {"out", command.out},       {"model", command.model},
      {"layout", command.layout},       {"format", command.format}, {"up", command.up},
      {"units", command.units},         {"units_used", input.units}, {"fps", keypoints.fps},
      {"min_confidence", command.min_confidence}, {"frames", command.frames},
      {"first_frame", keypoints.first_frame},
      {"neutral_weight", command.neutral_weight}, {"max_evaluations", command.max_evaluations},
      {"keep_spikes", command.keep_spikes},
      {"algorithm", algorithmName(options)}, {"lambda", command.lambda}, {"init", command.init},
      {"scale", command.scale}, {"smooth_window", command.smooth_window}, {"smooth_order", command.smooth_order},
      {"exports", command.exports}, {"keyframe", command.keyframe}, {"ground", command.ground},
      {"checks", command.checks}, {"contacts", command.contacts},
      {"solver", options.algorithm == Algorithm::FastFrames || options.algorithm == Algorithm::FastSequence
                     ? "kinefit_levenberg_marquardt"
                     : "nlopt_slsqp"}};
  if (!scale_report.is_null()) options_json["scaling"] = scale_report;
  nlohmann::json sections = {{"ground", groundJson(placement)},
                             {"physics", checks ? physicsJson(*checks) : nlohmann::json(nullptr)},
                             {"contacts", contacts_json}};
  sections["initial_qpos"] = options.initial_qpos.size() ? vectorJson(options.initial_qpos) : nlohmann::json(nullptr);
  const std::string scaled_text = scale_report.is_null() ? std::string() : readWholeFile(scaled_temporary.path);

  // Everything is computed; only writing is left.
  writeFitOutputs(command.out, *model, keypoints, fit, options_json, sections);
  writeMotionExports(command.out, *model, fit.qpos, keypoints.fps, exports);
  if (!scale_report.is_null()) writeFileAtomically((fs::path(command.out) / "model_scaled.xml").string(), scaled_text);

  const nlohmann::json report = fitReport(*model, keypoints, fit, options_json);
  const auto& totals = report["totals"];
  char line[512];
  std::snprintf(line, sizeof line,
                "fitted %d frames (%d empty) of %s onto %s: mean link-direction error %.2f deg (median %.2f, max "
                "%.2f), %.0f frames/s\n",
                totals["frames"].get<int>(), static_cast<int>(fit.empty_frames.size()), command.keypoints.c_str(),
                model->name.c_str(), totals["mean_link_angle_deg"].get<double>(),
                totals["median_link_angle_deg"].get<double>(), totals["max_link_angle_deg"].get<double>(),
                totals["frames_per_second"].get<double>());
  out << line;
  if (checks) {
    if (!command.quiet) {
      out << "physics checks (" << describeCheckFloor(*checks->model) << "):\n";
      printCheckTable(checks->summaries, out);
    }
    printCheckFailures(checks->summaries, out);
    const int failed = checks->failed();
    const int total = static_cast<int>(checks->summaries.size());
    out << "physics: "
        << (failed ? std::to_string(failed) + " of " + std::to_string(total) + " checks FAIL"
                   : "all " + std::to_string(total) + " checks pass")
        << " (fit.json \"physics\")\n";
  }
  out << "wrote " << (fs::path(command.out) / "qpos.csv").string() << ", qpos.npy, fit.json"
      << (scale_report.is_null() ? "" : ", model_scaled.xml") << "\n";
  return 0;
}

int runInspect(const InspectCommand& command, std::ostream& out) {
  const std::string path = resolveDataPath(command.model);
  const auto mj = loadMjcf(path);
  if (command.layout.empty()) {
    out << describeModel(mj.get(), path, nullptr);
  } else {
    const Layout layout = findLayout(command.layout, modelsDirectory());
    out << describeModel(mj.get(), path, &layout);
  }
  return 0;
}

int runSynth(const SynthCommand& command, std::ostream& out, std::ostream& err) {
  if (command.out.empty()) throw Error("synth: --out DIR is required");
  if (command.frames < 1) throw Error("synth: --frames must be at least 1");
  if (!(command.fps > 0)) throw Error("synth: --fps must be positive");
  if (command.format != "csv" && command.format != "npy" && command.format != "txt") {
    throw Error("synth: unknown --format '" + command.format + "'; expected csv, npy or txt");
  }
  const auto model = loadModelAndLayout(command.model, command.layout);
  SyntheticOptions options;
  options.frames = command.frames;
  options.fps = command.fps;
  options.seed = command.seed;
  options.max_step = command.max_step_deg * M_PI / 180;
  const SyntheticMotion motion = synthesizeMotion(*model, options);

  std::error_code ec;
  fs::create_directories(command.out, ec);
  if (!fs::is_directory(command.out, ec)) throw Error(command.out + ": cannot create the output folder");
  const fs::path base(command.out);
  const std::string keypoint_file = (base / ("keypoints." + command.format)).string();
  KeypointSequence written = motion.keypoints;
  dropVirtualKeypoints(model->layout, written);  // files hold only what an estimator emits
  writeKeypoints(keypoint_file, written, model->layout.inputNames());
  std::vector<double> truth(motion.qpos.data(), motion.qpos.data() + motion.qpos.size());
  writeNpy((base / "truth_qpos.npy").string(),
           {static_cast<size_t>(motion.qpos.rows()), static_cast<size_t>(motion.qpos.cols())}, truth);
  if (!command.quiet) {
    err << "synth: " << motion.moving_joints.size() << " of " << model->scalar_joints.size()
        << " joints move (the ones the layout's keypoints can see)\n";
  }
  out << "wrote " << keypoint_file << " (" << command.frames << " frames of layout " << model->layout.name
      << " from " << model->name << ", z up, metres) and " << (base / "truth_qpos.npy").string() << "\n";
  return 0;
}

}  // namespace kinefit
