#include "api/reports.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "util/median.hpp"

namespace kinefit::internal {
namespace {

nlohmann::json finiteOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json nameOrNull(const mjModel* m, mjtObj type, int id) {
  if (id < 0) return nullptr;
  const char* name = mj_id2name(m, type, id);
  return name ? nlohmann::json(name) : nlohmann::json(id);
}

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

nlohmann::json groundJson(const GroundPlacement& p) {
  const char* mode = p.mode == GroundSpec::Mode::Auto ? "auto" : p.mode == GroundSpec::Mode::None ? "none" : "height";
  nlohmann::json json = {{"mode", mode},
                         {"applied", p.applied},
                         {"shift_m", p.shift},
                         {"floor_z_m", p.target},
                         {"reason", p.reason}};
  // Before the shift, in the fitted body's frame (model metres): what was moved onto floor_z_m.
  json["height_m"] = p.mode == GroundSpec::Mode::Height || p.estimated ? nlohmann::json(p.floor_before)
                                                                       : nlohmann::json(nullptr);
  if (p.mode == GroundSpec::Mode::Height) json["given_height_m"] = p.given_height;
  if (p.estimated) {
    json["confidence"] = p.estimate.confidence;
    json["reliable"] = p.estimate.reliable;
    json["contact_frames"] = p.estimate.contact_frames;
    json["foot_frames"] = p.estimate.foot_frames;
    json["spread_m"] = p.estimate.spread;
  } else {
    json["confidence"] = nullptr;
    json["reliable"] = p.mode == GroundSpec::Mode::Height ? nlohmann::json(true) : nlohmann::json(nullptr);
  }
  if (p.keypoint_estimated) {
    json["keypoint_estimate"] = {{"height_m", p.keypoint_estimate.height},
                                 {"confidence", p.keypoint_estimate.confidence},
                                 {"reliable", p.keypoint_estimate.reliable},
                                 {"reason", p.keypoint_estimate.reason}};
  }
  return json;
}

nlohmann::json checkSummaryJson(const CheckSummary& s) {
  return {{"name", s.name},   {"unit", s.unit},     {"worst", finiteOrNull(s.worst)}, {"worst_frame", s.worst_frame},
          {"mean", finiteOrNull(s.mean)}, {"tested", s.tested}, {"value", finiteOrNull(s.value)},
          {"threshold", s.threshold}, {"comparison", s.at_most ? "<=" : ">="}, {"pass", s.pass},
          {"detail", s.detail}};
}

nlohmann::json checkFramesJson(const PhysicsModel& model, const CheckSeries& series) {
  const mjModel* m = model.model->mj.get();
  using nlohmann::json;
  json floor = json::array(), floor_geom = json::array(), height = json::array(), lowest = json::array(),
       self = json::array(), pair = json::array(), feet = json::array(), skating = json::array(),
       jitter = json::array(), margin = json::array(), joint = json::array(), link = json::array(),
       site_jitter = json::array(), keypoint_jitter = json::array();
  const size_t nfeet = model.foot_geoms.size();
  for (size_t f = 0; f < series.frames.size(); ++f) {
    const FrameChecks& c = series.frames[f];
    floor.push_back(finiteOrNull(c.floor_penetration));
    floor_geom.push_back(nameOrNull(m, mjOBJ_GEOM, c.floor_geom));
    height.push_back(finiteOrNull(c.float_height));
    lowest.push_back(nameOrNull(m, mjOBJ_GEOM, c.lowest_geom));
    self.push_back(c.self_penetration);
    pair.push_back(c.self_body1 < 0 ? json(nullptr)
                                    : json::array({nameOrNull(m, mjOBJ_BODY, c.self_body1),
                                                   nameOrNull(m, mjOBJ_BODY, c.self_body2)}));
    json touching = json::array();
    for (size_t i = 0; i < nfeet; ++i) {
      if (series.foot_contact[f * nfeet + i]) touching.push_back(nameOrNull(m, mjOBJ_GEOM, model.foot_geoms[i]));
    }
    feet.push_back(touching);
    skating.push_back(finiteOrNull(c.skating));
    jitter.push_back(finiteOrNull(c.jitter));
    site_jitter.push_back(finiteOrNull(c.site_jitter));
    keypoint_jitter.push_back(finiteOrNull(c.keypoint_jitter));
    margin.push_back(finiteOrNull(c.joint_margin));
    joint.push_back(nameOrNull(m, mjOBJ_JOINT, c.margin_joint));
    link.push_back(finiteOrNull(c.link_angle));
  }
  json frames = {{"self_penetration_m", self}, {"self_pair", pair},     {"jitter_m_s2", jitter},
                 {"joint_margin", margin},     {"margin_joint", joint}, {"link_angle_rad", link},
                 {"site_jitter_m_s2", site_jitter}, {"keypoint_jitter_m_s2", keypoint_jitter}};
  if (model.has_floor) {
    frames["floor_penetration_m"] = floor;
    frames["floor_geom"] = floor_geom;
    frames["float_m"] = height;
    frames["lowest_geom"] = lowest;
    frames["foot_contacts"] = feet;
    frames["skating_m_per_frame"] = skating;
  }
  return frames;
}

nlohmann::json checkThresholdsJson(const CheckThresholds& t) {
  return {{"max_floor_penetration_m", t.max_floor_penetration},
          {"max_self_penetration_m", t.max_self_penetration},
          {"max_mean_float_m", t.max_mean_float},
          {"skating_speed_m_s", t.skating_speed},
          {"max_skating_ratio", t.max_skating_ratio},
          {"max_mean_jitter_m_s2", t.max_mean_jitter},
          {"max_jitter_ratio", t.max_jitter_ratio},
          {"jitter_floor_m_s2", t.jitter_floor},
          {"joint_range_tolerance", t.joint_range_tolerance},
          {"max_mean_link_angle_rad", t.max_mean_link_angle}};
}

nlohmann::json physicsJson(const FitChecks& checks) {
  nlohmann::json summaries = nlohmann::json::array();
  for (const CheckSummary& s : checks.summaries) summaries.push_back(checkSummaryJson(s));
  nlohmann::json feet = nlohmann::json::array();
  for (int g : checks.model->foot_geoms) feet.push_back(nameOrNull(checks.model->model->mj.get(), mjOBJ_GEOM, g));
  return {{"floor", describeCheckFloor(*checks.model)},
          {"fps", checks.series.fps},
          {"foot_contact_tolerance_m", checks.model->foot_contact_tolerance},
          {"thresholds", checkThresholdsJson(checks.thresholds)},
          {"pass", checks.failed() == 0},
          {"checks", summaries},
          {"foot_geoms", feet},
          {"seconds", checks.seconds},
          {"per_frame", checkFramesJson(*checks.model, checks.series)}};
}

nlohmann::json contactReportJson(const ContactModel& model, const ContactFitReport& report) {
  const ContactFitOptions& o = model.options;
  return {{"floor", o.floor},
          {"self", o.self},
          {"stance", o.stance},
          {"clearance_m", o.clearance},
          {"margin_m", o.margin},
          {"floor_weight", o.floor_weight},
          {"self_weight", o.self_weight},
          {"stance_weight", o.stance_weight},
          {"pose_weight", o.pose_weight},
          {"position_weight", o.position_weight},
          {"smooth_ratio", o.smooth_ratio},
          {"frames_refined", report.frames_refined},
          {"frames_with_floor_terms", report.frames_with_floor_terms},
          {"frames_with_self_terms", report.frames_with_self_terms},
          {"frames_with_stance", report.frames_with_stance},
          {"iterations", report.iterations},
          {"per_frame_iterations", report.frame_iterations},
          {"seconds", report.seconds}};
}

}  // namespace kinefit::internal
