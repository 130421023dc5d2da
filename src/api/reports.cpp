#include "api/reports.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "util/angles.hpp"
#include "util/median.hpp"

namespace kinefit::internal {
namespace {

nlohmann::json finiteOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json nameOrNull(const mjModel* m, mjtObj type, int id) {
  if (id < 0) return nullptr;
  const char* name = mj_id2name(m, type, id);
  return name ? nlohmann::json(name) : nlohmann::json(id);
}

}  // namespace

void FitTotals::addFrame(const FrameReport& r) {
  ++frames;
  evaluations += r.fit.evaluations;
  if (r.fit.status != "empty") {
    angles_deg.push_back(degrees(r.fit.mean_angle));
    loss_sum += r.fit.loss;
  }
}

void FitTotals::addFrames(const SequenceFit& fit, int begin, int end, int offset) {
  for (int f = begin; f < end; ++f) addFrame(fit.frames[f]);
  for (int f : fit.empty_frames) {
    if (f >= begin && f < end) empty_frames.push_back(f + offset);
  }
  for (Spike spike : fit.spikes) {
    if (spike.frame < begin || spike.frame >= end) continue;
    spike.frame += offset;
    spikes.push_back(spike);
  }
}

void nameScaledModel(const std::string& given_mjcf, nlohmann::json* report) {
  (*report)["model"] = "model_scaled.xml";
  (*report)["model_given"] = given_mjcf;
}

void FitTotals::takeWeights(const SequenceFit& fit) {
  scale = fit.scale;
  lambda = fit.lambda;
  temporal_threshold = fit.temporal_threshold;
  temporal_penalty = fit.temporal_penalty;
  temporal_acceleration = fit.temporal_acceleration;
  unsteady_link_weight = fit.unsteady_link_weight;
  keypoint_noise = fit.keypoint_noise;
  bridges_every_frame = fit.bridges_every_frame;
}

FitTotals fitTotals(const SequenceFit& fit) {
  FitTotals totals;
  totals.addFrames(fit, 0, static_cast<int>(fit.frames.size()), 0);
  totals.seconds = fit.seconds;
  totals.takeWeights(fit);
  totals.root_shift = fit.root_shift;
  totals.limb_restarts = fit.limb_restarts;
  return totals;
}

nlohmann::json fitReport(const Model& model, const KeypointSequence& keypoints, const SequenceFit& fit,
                         const nlohmann::json& options, const nlohmann::json& sections) {
  return fitReport(model, keypoints, fitTotals(fit), options, sections);
}

nlohmann::json fitReport(const Model& model, const KeypointSequence& keypoints, const FitTotals& t,
                         const nlohmann::json& options, const nlohmann::json& sections) {
  const std::vector<double>& angles = t.angles_deg;
  double mean_angle = 0;
  for (double a : angles) mean_angle += a;
  if (!angles.empty()) mean_angle /= angles.size();
  nlohmann::json totals = {
      {"frames", t.frames},
      {"fitted_frames", angles.size()},
      {"empty_frames", t.empty_frames},
      {"mean_link_angle_deg", mean_angle},
      {"median_link_angle_deg", upperMedian(angles)},
      {"max_link_angle_deg", angles.empty() ? 0.0 : *std::max_element(angles.begin(), angles.end())},
      {"mean_loss", angles.empty() ? 0.0 : t.loss_sum / angles.size()},
      {"evaluations", t.evaluations},
      {"seconds", t.seconds},
      {"frames_per_second", t.seconds > 0 ? t.frames / t.seconds : 0.0},
      {"root_scale", t.scale},
      // The shift of the whole trajectory that best places every site on its keypoint, after
      // the root keypoint placed each frame (root_placement.hpp) [model m].
      {"root_shift_m", {t.root_shift.x(), t.root_shift.y(), t.root_shift.z()}},
      {"limb_restarts", t.limb_restarts},
      // The temporal terms the fit used (2_M: --lambda per turn; sequence: autoTemporalTerms,
      // per squared radian), 0 when there was none; the penalty of a change ("huber", "cauchy";
      // "quadratic", empty: none) and its threshold.
      {"temporal_lambda", t.lambda},
      {"temporal_penalty", t.temporal_penalty},
      {"temporal_threshold_rad", t.temporal_threshold},
      {"temporal_acceleration", t.temporal_acceleration},
      // frame and sequence: the weight of the links that are not bones (unsteadyLinkWeight).
      {"unsteady_link_weight", t.unsteady_link_weight},
      // frame and sequence: the keypoints' direction noise the weights were measured from
      // (fourth differences of the link directions, per tangent component) and where the bridges
      // over missing keypoints were targets: "missing" (only there) or "every_frame" (under noise).
      {"keypoint_noise_rad", t.keypoint_noise},
      {"bridges", t.bridges_every_frame ? "every_frame" : "missing"},
      // frame and sequence: keypoints dropped as single-frame spikes (spike_filter.hpp).
      {"spikes_dropped", t.spikes.size()},
  };
  nlohmann::json spikes = nlohmann::json::array();
  for (const Spike& spike : t.spikes) {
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
          {"frame_table", "frames.csv"}};
  if (sections.is_object()) {
    for (auto it = sections.begin(); it != sections.end(); ++it) report[it.key()] = it.value();
  }
  return report;
}

namespace {

// A CSV cell for a number: empty when not measured.
void appendNumber(std::string* row, double value, const char* format = "%.9g") {
  *row += ',';
  if (!std::isfinite(value)) return;
  char text[40];
  std::snprintf(text, sizeof text, format, value);
  *row += text;
}

// A CSV cell for a name: empty for -1; quoted when it holds a comma or a quote.
void appendName(std::string* row, const std::string& name) {
  *row += ',';
  if (name.find_first_of(",\"\n") == std::string::npos) {
    *row += name;
    return;
  }
  *row += '"';
  for (char c : name) *row += c == '"' ? std::string("\"\"") : std::string(1, c);
  *row += '"';
}

std::string objectName(const mjModel* m, mjtObj type, int id) {
  if (id < 0) return "";
  const char* name = mj_id2name(m, type, id);
  return name ? std::string(name) : std::to_string(id);
}

}  // namespace

std::string frameTableHeader(const PhysicsModel* physics, bool contacts) {
  std::string header = "frame,time,status,links,evaluations,loss,mean_link_angle_deg";
  if (physics) {
    if (physics->has_floor) header += ",floor_penetration_m,floor_geom,float_m,lowest_geom,foot_contacts,skating_m_per_frame";
    header += ",self_penetration_m,self_pair,jitter_m_s2,joint_margin,margin_joint,link_angle_rad";
  }
  if (contacts) header += ",contact_iterations";
  return header + "\n";
}

void appendFrameRow(std::string* table, long long frame, double fps, const FrameReport& fit,
                    const PhysicsModel* physics, const FrameChecks* c, const char* foot_contact,
                    int contact_iterations) {
  char start[64];
  std::snprintf(start, sizeof start, "%lld,%.6f,", frame, frame / fps);
  std::string row = start + fit.fit.status + "," + std::to_string(fit.links) + "," + std::to_string(fit.fit.evaluations);
  appendNumber(&row, fit.fit.loss);
  appendNumber(&row, degrees(fit.fit.mean_angle));
  if (physics && c) {
    const mjModel* m = physics->model->mj.get();
    if (physics->has_floor) {
      appendNumber(&row, c->floor_penetration);
      appendName(&row, objectName(m, mjOBJ_GEOM, c->floor_geom));
      appendNumber(&row, c->float_height);
      appendName(&row, objectName(m, mjOBJ_GEOM, c->lowest_geom));
      std::string feet;
      for (size_t i = 0; i < physics->foot_geoms.size(); ++i) {
        if (foot_contact && foot_contact[i]) feet += (feet.empty() ? "" : ";") + objectName(m, mjOBJ_GEOM, physics->foot_geoms[i]);
      }
      appendName(&row, feet);
      appendNumber(&row, c->skating);
    }
    appendNumber(&row, c->self_penetration);
    appendName(&row, c->self_body1 < 0 ? std::string()
                                       : objectName(m, mjOBJ_BODY, c->self_body1) + ";" + objectName(m, mjOBJ_BODY, c->self_body2));
    appendNumber(&row, c->jitter);
    appendNumber(&row, c->joint_margin);
    appendName(&row, objectName(m, mjOBJ_JOINT, c->margin_joint));
    appendNumber(&row, c->link_angle);
  }
  if (contact_iterations >= 0) row += "," + std::to_string(contact_iterations);
  *table += row + "\n";
}

std::string frameTable(const SequenceFit& fit, double fps, const FitChecks* checks,
                       const std::vector<int>* contact_iterations) {
  const PhysicsModel* physics = checks ? checks->model : nullptr;
  std::string table = frameTableHeader(physics, contact_iterations != nullptr);
  const size_t feet = physics ? physics->foot_geoms.size() : 0;
  for (size_t f = 0; f < fit.frames.size(); ++f) {
    const FrameChecks* c = checks ? &checks->series.frames[f] : nullptr;
    const char* contact = checks && feet ? &checks->series.foot_contact[f * feet] : nullptr;
    const int iterations = contact_iterations && f < contact_iterations->size() ? (*contact_iterations)[f] : -1;
    appendFrameRow(&table, static_cast<long long>(f), fps, fit.frames[f], physics, c, contact, iterations);
  }
  return table;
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

nlohmann::json physicsJson(const PhysicsModel& model, const CheckThresholds& thresholds,
                           const std::vector<CheckSummary>& summaries, double fps, double seconds) {
  nlohmann::json checks = nlohmann::json::array();
  bool pass = true;
  for (const CheckSummary& s : summaries) {
    checks.push_back(checkSummaryJson(s));
    pass = pass && s.pass;
  }
  nlohmann::json feet = nlohmann::json::array();
  for (int g : model.foot_geoms) feet.push_back(nameOrNull(model.model->mj.get(), mjOBJ_GEOM, g));
  return {{"floor", describeCheckFloor(model)},
          {"fps", fps},
          {"foot_contact_tolerance_m", model.foot_contact_tolerance},
          {"thresholds", checkThresholdsJson(thresholds)},
          {"pass", pass},
          {"checks", checks},
          {"foot_geoms", feet},
          {"seconds", seconds}};
}

nlohmann::json physicsJson(const FitChecks& checks) {
  return physicsJson(*checks.model, checks.thresholds, checks.summaries, checks.series.fps, checks.seconds);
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
          {"acceleration_ratio", o.acceleration_ratio},
          {"root_smoothing", o.root_smoothing},
          {"sweeps", report.sweeps},
          {"frames_refined", report.frames_refined},
          {"frames_with_floor_terms", report.frames_with_floor_terms},
          {"frames_with_self_terms", report.frames_with_self_terms},
          {"frames_with_stance", report.frames_with_stance},
          {"iterations", report.iterations},
          {"seconds", report.seconds}};
}

}  // namespace kinefit::internal
