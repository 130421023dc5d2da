// kinefit::fit: subject scaling, the fit, smoothing, the floor, the contact stage and the checks,
// composed from the layers below (kinefit/fit.hpp).
#include "kinefit/fit.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "api/reports.hpp"
#include "io/initial_pose.hpp"
#include "kinefit/error.hpp"
#include "model/mjcf_scaling.hpp"
#include "physics/contact_fit.hpp"
#include "physics/fit_physics.hpp"
#include "solve/segment_scales.hpp"
#include "solve/sequence_fit.hpp"
#include "solve/smoothing.hpp"
#include "util/atomic_file.hpp"

namespace kinefit {
namespace fs = std::filesystem;
namespace {

// Removes a temporary file when the fit is done with it, successfully or not.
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

// The shortest of %.15g and %.17g that reads back as the same double.
std::string numberText(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.15g", value);
  if (std::strtod(text, nullptr) != value) std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

// The option as a user would type it, for fit.json.
std::string scaleText(const ScaleSpec& spec) {
  switch (spec.mode) {
    case ScaleSpec::Mode::None: return "none";
    case ScaleSpec::Mode::Auto: return "auto";
    case ScaleSpec::Mode::Uniform: return numberText(spec.factor);
    case ScaleSpec::Mode::PerBody: break;
  }
  std::string text;
  for (const auto& [body, factor] : spec.bodies) text += (text.empty() ? "" : ",") + body + "=" + numberText(factor);
  return text;
}

std::string groundText(const GroundSpec& spec) {
  if (spec.mode == GroundSpec::Mode::Auto) return "auto";
  if (spec.mode == GroundSpec::Mode::None) return "none";
  return numberText(spec.height);
}

void checkOptions(const internal::Model& model, const KeypointSequence& keypoints, const FitOptions& options) {
  if (!(options.lambda >= 0)) throw Error("fit: --lambda must be zero or positive");
  if (options.smooth_window != 0 && (options.smooth_window < 3 || options.smooth_window % 2 == 0 ||
                                     options.smooth_order < 0 || options.smooth_order >= options.smooth_window)) {
    throw Error("fit: --smooth-window must be odd, at least 3 and larger than --smooth-order");
  }
  if (options.smooth_window > keypoints.frames) {
    throw Error("fit: --smooth-window " + std::to_string(options.smooth_window) + " is longer than the " +
                std::to_string(keypoints.frames) + " frames fitted of " + keypoints.source);
  }
  if (model.layout.keypoints.empty()) throw Error("fit: model " + model.mjcf_path + " was loaded without a layout");
  if (keypoints.keypoints != static_cast<int>(model.layout.keypoints.size()) ||
      keypoints.xyz.size() != static_cast<size_t>(keypoints.frames) * keypoints.keypoints * 3) {
    throw Error("fit: " + keypoints.source + " holds " + std::to_string(keypoints.keypoints) +
                " keypoints per frame; layout " + model.layout.name + " needs its " +
                std::to_string(model.layout.keypoints.size()) +
                " (virtual ones included: prepare the keypoints with readKeypoints or prepareKeypoints)");
  }
}

// The scaled copy of the model for options.scale, loaded through a temporary file; its text
// goes to result->scaled_mjcf and its report to *report.
std::shared_ptr<const internal::Model> scaledModel(const internal::Model& model, const KeypointSequence& keypoints,
                                                   const ScaleSpec& spec, FitResult* result, nlohmann::json* report) {
  std::map<std::string, double> body_scale;
  switch (spec.mode) {
    case ScaleSpec::Mode::None: return nullptr;
    case ScaleSpec::Mode::Uniform: body_scale = internal::uniformBodyScale(model, spec.factor); break;
    case ScaleSpec::Mode::PerBody: body_scale = spec.bodies; break;
    case ScaleSpec::Mode::Auto: {
      const internal::ScaleEstimate estimate = internal::estimateSegmentScales(model, keypoints);
      body_scale = estimate.body_scale;
      nlohmann::json segments = nlohmann::json::array();
      for (const internal::SegmentScale& s : estimate.segments) {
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
  const TemporaryFile temporary{internal::uniqueTemporaryPath("kinefit_model_scaled_", ".xml")};
  internal::writeScaledMjcf(model.mjcf_path, body_scale, temporary.path);
  std::shared_ptr<const internal::Model> scaled = internal::loadModel(temporary.path, model.layout);
  result->scaled_mjcf = readWholeFile(temporary.path);
  return scaled;
}

internal::ContactFitOptions contactOptions(const ContactTerms& terms) {
  internal::ContactFitOptions options;
  options.floor = terms.floor;
  options.self = terms.self;
  options.stance = terms.stance;
  return options;
}

nlohmann::json vectorJson(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

}  // namespace

FitResult fit(const Model& given, const KeypointSequence& keypoints, const FitOptions& options, std::ostream* progress) {
  checkOptions(given.impl(), keypoints, options);
  std::ostream silent(nullptr);
  std::ostream& log = progress ? *progress : silent;
  const bool quiet = progress == nullptr;

  FitResult result(given);
  nlohmann::json scale_report;
  std::shared_ptr<const internal::Model> model = given.shared();
  if (auto scaled = scaledModel(*model, keypoints, options.scale, &result, &scale_report)) model = scaled;
  result.model = Model(model);

  internal::SequenceFitOptions sequence;
  sequence.algorithm = options.algorithm;
  sequence.patch_frames = options.patch_frames;
  if (options.initial_qpos.size()) sequence.initial_qpos = internal::checkedPose(*model, options.initial_qpos, "initial pose");
  sequence.patch.lambda = options.lambda;
  sequence.quiet = quiet;
  sequence.drop_spikes = !options.keep_spikes;
  sequence.frame.neutral_weight = options.neutral_weight;
  sequence.frame.max_evaluations = options.max_evaluations;
  internal::SequenceFit fit = internal::fitSequence(*model, keypoints, sequence, log);
  // Everything after the fit (floor, contacts, remeasured errors, checks) sees the keypoints the
  // fit saw: without the single-frame spikes it dropped.
  const KeypointSequence& fitted = internal::fittedKeypoints(fit, keypoints);
  if (options.smooth_window > 0) {
    fit.qpos = internal::savitzkyGolay(*model, fit.qpos, options.smooth_window, options.smooth_order);
  }
  // After smoothing: a constant shift commutes with it, and the keyframe and exports see it.
  std::unique_ptr<internal::FitPhysics> physics;
  if (options.checks || options.contacts || options.ground.mode == GroundSpec::Mode::Auto) {
    physics = std::make_unique<internal::FitPhysics>(model);
  }
  result.ground = internal::placeOnGround(*model, physics.get(), fitted, options.ground, &fit);
  // On the floor first: the contact terms hold the body on the floor the checks use.
  nlohmann::json contacts_json = nullptr;
  if (options.contacts) {
    const internal::ContactModel contact_model(model, physics->checks, contactOptions(options.contact_terms));
    internal::ContactWorkspace contact_ws(contact_model);
    const internal::ContactFitReport contact_report =
        internal::refineContacts(contact_model, contact_ws, fitted, &fit.qpos, quiet, log);
    contacts_json = internal::contactReportJson(contact_model, contact_report);
  }
  if (options.contacts || options.smooth_window > 0) internal::remeasureFrames(*model, fitted, &fit);

  std::unique_ptr<internal::FitChecks> checks;
  if (options.checks) {
    checks = std::make_unique<internal::FitChecks>(internal::checkFit(*physics, fit.qpos, keypoints.fps, &fitted));
    result.checks = checks->summaries;
    result.check_floor = internal::describeCheckFloor(*checks->model);
  }

  nlohmann::json options_json = {
      {"fps", keypoints.fps},
      {"first_frame", keypoints.first_frame},
      {"neutral_weight", options.neutral_weight},
      {"max_evaluations", options.max_evaluations},
      {"keep_spikes", options.keep_spikes},
      {"algorithm", internal::algorithmName(sequence)},
      {"lambda", options.lambda},
      {"scale", scaleText(options.scale)},
      {"smooth_window", options.smooth_window},
      {"smooth_order", options.smooth_order},
      {"ground", groundText(options.ground)},
      {"checks", options.checks},
      {"contacts", options.contacts},
      {"solver", options.algorithm == Algorithm::FastFrames || options.algorithm == Algorithm::FastSequence
                     ? "kinefit_levenberg_marquardt"
                     : "nlopt_slsqp"}};
  if (!scale_report.is_null()) options_json["scaling"] = scale_report;
  if (options.record.is_object()) {
    for (auto it = options.record.begin(); it != options.record.end(); ++it) options_json[it.key()] = it.value();
  }
  nlohmann::json sections = {{"ground", internal::groundJson(result.ground)},
                             {"physics", checks ? internal::physicsJson(*checks) : nlohmann::json(nullptr)},
                             {"contacts", contacts_json}};
  sections["derived_keypoints"] = keypoints.derived;
  sections["initial_qpos"] = sequence.initial_qpos.size() ? vectorJson(sequence.initial_qpos) : nlohmann::json(nullptr);
  result.report = internal::fitReport(*model, keypoints, fit, options_json, sections);

  result.fps = keypoints.fps;
  result.qpos = std::move(fit.qpos);
  result.empty_frames = fit.empty_frames;
  result.spikes = fit.spikes;
  for (const internal::FrameReport& frame : fit.frames) {
    result.frames.push_back(
        {frame.fit.loss, frame.fit.mean_angle, frame.links, frame.fit.evaluations, frame.fit.status});
  }
  return result;
}

}  // namespace kinefit
