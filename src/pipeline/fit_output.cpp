#include "pipeline/fit_output.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "util/atomic_file.hpp"
#include "kinefit/error.hpp"
#include "util/median.hpp"
#include "util/npy.hpp"

namespace kinefit {
namespace fs = std::filesystem;

std::string qposCsv(const Model& model, const QposTrajectory& qpos, double fps) {
  std::string text = "frame,time";
  for (const std::string& name : model.qposNames()) text += "," + name;
  text += "\n";
  char number[40];
  for (Eigen::Index f = 0; f < qpos.rows(); ++f) {
    std::snprintf(number, sizeof number, "%lld,%.6f", static_cast<long long>(f), f / fps);
    text += number;
    for (Eigen::Index k = 0; k < qpos.cols(); ++k) {
      std::snprintf(number, sizeof number, ",%.17g", qpos(f, k));
      text += number;
    }
    text += "\n";
  }
  return text;
}

namespace {

double degrees(double radians) { return radians * 180.0 / M_PI; }

}  // namespace

nlohmann::json fitReport(const Model& model, const KeypointSequence& keypoints, const SequenceFit& fit,
                         const nlohmann::json& options, const nlohmann::json& sections) {
  nlohmann::json frames = nlohmann::json::array();
  std::vector<double> angles;
  double loss_sum = 0;
  long evaluations = 0;
  for (size_t f = 0; f < fit.frames.size(); ++f) {
    const FrameReport& r = fit.frames[f];
    frames.push_back({{"frame", f},
                      {"loss", r.fit.loss},
                      {"mean_link_angle_deg", degrees(r.fit.mean_angle)},
                      {"links", r.links},
                      {"evaluations", r.fit.evaluations},
                      {"status", r.fit.status}});
    evaluations += r.fit.evaluations;
    if (r.fit.status != "empty") {
      angles.push_back(degrees(r.fit.mean_angle));
      loss_sum += r.fit.loss;
    }
  }
  double mean_angle = 0;
  for (double a : angles) mean_angle += a;
  if (!angles.empty()) mean_angle /= angles.size();
  const int n = static_cast<int>(fit.frames.size());
  nlohmann::json totals = {
      {"frames", n},
      {"fitted_frames", angles.size()},
      {"empty_frames", fit.empty_frames},
      {"mean_link_angle_deg", mean_angle},
      {"median_link_angle_deg", upperMedian(angles)},
      {"max_link_angle_deg", angles.empty() ? 0.0 : *std::max_element(angles.begin(), angles.end())},
      {"mean_loss", angles.empty() ? 0.0 : loss_sum / angles.size()},
      {"evaluations", evaluations},
      {"seconds", fit.seconds},
      {"frames_per_second", fit.seconds > 0 ? n / fit.seconds : 0.0},
      {"root_scale", fit.scale},
      {"limb_restarts", fit.limb_restarts},
      // The temporal terms the fit used (2_M: --lambda per turn; sequence: autoTemporalTerms,
      // per squared radian), 0 when there was none.
      {"temporal_lambda", fit.lambda},
      {"temporal_huber_rad", fit.temporal_huber},
      {"temporal_acceleration", fit.temporal_acceleration},
      // frame and sequence: the weight of the links that are not bones (unsteadyLinkWeight).
      {"unsteady_link_weight", fit.unsteady_link_weight},
      // frame and sequence: keypoints dropped as single-frame spikes (spike_filter.hpp).
      {"spikes_dropped", fit.spikes.size()},
  };
  nlohmann::json spikes = nlohmann::json::array();
  for (const Spike& spike : fit.spikes) {
    spikes.push_back({{"frame", spike.frame},
                      {"keypoint", model.layout.keypoints[spike.keypoint]},
                      {"off_track", spike.distance}});
  }
  nlohmann::json report = {{"kinefit_version", KINEFIT_VERSION},
          {"input", keypoints.source},
          {"model", model.mjcf_path},
          {"model_name", model.name},
          {"layout", model.layout.name},
          {"algorithm", options.value("algorithm", "1b")},
          {"fps", keypoints.fps},
          {"options", options},
          {"totals", totals},
          {"spikes", spikes},
          {"frames", frames}};
  if (sections.is_object()) {
    for (auto it = sections.begin(); it != sections.end(); ++it) report[it.key()] = it.value();
  }
  return report;
}

void writeFitOutputs(const std::string& dir, const Model& model, const KeypointSequence& keypoints,
                     const SequenceFit& fit, const nlohmann::json& options, const nlohmann::json& sections) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec)) throw Error(dir + ": cannot create the output folder");
  const fs::path base(dir);
  writeFileAtomically((base / "qpos.csv").string(), qposCsv(model, fit.qpos, keypoints.fps));
  std::vector<double> data(fit.qpos.data(), fit.qpos.data() + fit.qpos.size());
  writeNpy((base / "qpos.npy").string(), {static_cast<size_t>(fit.qpos.rows()), static_cast<size_t>(fit.qpos.cols())},
           data);
  writeFileAtomically((base / "fit.json").string(), fitReport(model, keypoints, fit, options, sections).dump(1) + "\n");
}

}  // namespace kinefit
