// The stages of a fit that fit() and fitFile() share (api/fit_stages.hpp).
#include "api/fit_stages.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/initial_pose.hpp"
#include "kinefit/error.hpp"
#include "model/mjcf_scaling.hpp"
#include "solve/segment_scales.hpp"
#include "util/atomic_file.hpp"

namespace kinefit::internal {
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

}  // namespace

void checkFitOptions(const Model& model, const KeypointSequence& keypoints, const FitOptions& options) {
  if (!(options.lambda >= 0)) throw Error("fit: --lambda must be zero or positive");
  if (options.smooth_window != 0 && (options.smooth_window < 3 || options.smooth_window % 2 == 0 ||
                                     options.smooth_order < 0 || options.smooth_order >= options.smooth_window)) {
    throw Error("fit: --smooth-window must be odd, at least 3 and larger than --smooth-order");
  }
  if (options.smooth_window > keypoints.frames) {
    throw Error("fit: --smooth-window " + std::to_string(options.smooth_window) + " is longer than the " +
                std::to_string(keypoints.frames) + " frames fitted of " + keypoints.source);
  }
  if (options.contact_sweeps < 0) {
    throw Error("fit: --contact-sweeps must be 0 or more, got " + std::to_string(options.contact_sweeps));
  }
  if (options.jitter_cap != kAutomaticJitterCap && (!(options.jitter_cap >= 0) || !std::isfinite(options.jitter_cap))) {
    throw Error("fit: --jitter-cap must be auto, 0 (off) or a positive ratio, got " + numberText(options.jitter_cap));
  }
  if (options.jitter_cap > 0 && options.algorithm != Algorithm::FastSequence) {
    throw Error("fit: --jitter-cap needs --algorithm sequence (it strengthens the windows' acceleration prior)");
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

std::shared_ptr<const Model> scaledModel(const Model& model, const KeypointSequence& keypoints, const ScaleSpec& spec,
                                         std::string* mjcf_text, nlohmann::json* report) {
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
  const TemporaryFile temporary{uniqueTemporaryPath("kinefit_model_scaled_", ".xml")};
  writeScaledMjcf(model.mjcf_path, body_scale, temporary.path);
  std::shared_ptr<const Model> scaled = loadModel(temporary.path, model.layout);
  *mjcf_text = readWholeFile(temporary.path);
  return scaled;
}

ContactFitOptions contactOptions(const FitOptions& options) {
  ContactFitOptions contact;
  contact.floor = options.contact_terms.floor;
  contact.self = options.contact_terms.self;
  contact.stance = options.contact_terms.stance;
  contact.max_sweeps = options.contact_sweeps;
  return contact;
}

SequenceFitOptions sequenceOptions(const Model& model, const FitOptions& options, bool quiet) {
  SequenceFitOptions sequence;
  sequence.algorithm = options.algorithm;
  sequence.patch_frames = options.patch_frames;
  if (options.initial_qpos.size()) sequence.initial_qpos = checkedPose(model, options.initial_qpos, "initial pose");
  sequence.patch.lambda = options.lambda;
  sequence.quiet = quiet;
  sequence.drop_spikes = !options.keep_spikes;
  sequence.frame.neutral_weight = options.neutral_weight;
  sequence.frame.max_evaluations = options.max_evaluations;
  sequence.jitter_cap = options.jitter_cap;
  return sequence;
}

nlohmann::json jitterCapJson(const FitOptions& options, const SequenceFit& fit, const JitterCapOutput& output) {
  const bool automatic = options.jitter_cap == kAutomaticJitterCap;
  if (!(options.jitter_cap > 0) && !(automatic && options.algorithm == Algorithm::FastSequence)) return nullptr;
  const JitterCap& cap = fit.jitter_cap;
  nlohmann::json json = {{"automatic", automatic},
                         {"length_spread", fit.length_spread},
                         {"length_spread_noise", fit.length_spread_noise},
                         {"max_ratio", automatic ? output.wanted : options.jitter_cap}};
  if (!(cap.target > 0)) return json;  // the automatic cap found nothing to cap
  json["before"] = cap.before;
  json["after"] = cap.after;
  json["acceleration"] = cap.acceleration;
  if (cap.acceleration > 0) {
    json["searched_on_frames"] = cap.stretch_frames > 0 ? cap.stretch_frames : static_cast<int>(fit.qpos.rows());
  }
  json["stretch_runs"] = cap.stretch_runs;
  json["whole_runs"] = cap.whole_runs;
  if (options.contacts) {
    json["after_contacts"] = output.ratio;
    json["fit_target"] = output.target;
    json["refits"] = output.refits;
  }
  return json;
}

nlohmann::json optionsJson(const KeypointSequence& keypoints, const FitOptions& options,
                           const SequenceFitOptions& sequence, const nlohmann::json& scale_report) {
  nlohmann::json options_json = {
      {"fps", keypoints.fps},
      {"first_frame", keypoints.first_frame},
      {"neutral_weight", options.neutral_weight},
      {"max_evaluations", options.max_evaluations},
      {"keep_spikes", options.keep_spikes},
      {"algorithm", algorithmName(sequence)},
      {"lambda", options.lambda},
      {"scale", scaleText(options.scale)},
      {"smooth_window", options.smooth_window},
      {"smooth_order", options.smooth_order},
      {"jitter_cap", options.jitter_cap == kAutomaticJitterCap ? nlohmann::json("auto") : nlohmann::json(options.jitter_cap)},
      {"ground", groundText(options.ground)},
      {"checks", options.checks},
      {"contacts", options.contacts},
      {"contact_sweeps", options.contact_sweeps},
      {"solver", options.algorithm == Algorithm::FastFrames || options.algorithm == Algorithm::FastSequence
                     ? "kinefit_levenberg_marquardt"
                     : "nlopt_slsqp"}};
  if (!scale_report.is_null()) options_json["scaling"] = scale_report;
  if (options.record.is_object()) {
    for (auto it = options.record.begin(); it != options.record.end(); ++it) options_json[it.key()] = it.value();
  }
  return options_json;
}

nlohmann::json initialQposJson(const SequenceFitOptions& sequence) {
  const Eigen::VectorXd& v = sequence.initial_qpos;
  return v.size() ? nlohmann::json(std::vector<double>(v.data(), v.data() + v.size())) : nlohmann::json(nullptr);
}


}  // namespace kinefit::internal
