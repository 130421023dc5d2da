#include "physics/fit_physics.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "kinefit/error.hpp"

namespace kinefit {

namespace {

std::string metres(double value) {
  char text[48];
  std::snprintf(text, sizeof text, "%.4f m", value);
  return text;
}

nlohmann::json finiteOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json nameOrNull(const mjModel* m, mjtObj type, int id) {
  if (id < 0) return nullptr;
  const char* name = mj_id2name(m, type, id);
  return name ? nlohmann::json(name) : nlohmann::json(id);
}

// Millimetres and degrees read better in a table than metres and radians.
double displayScale(const std::string& unit, std::string* shown) {
  if (unit == "m") return *shown = "mm", 1000.0;
  if (unit == "m/frame") return *shown = "mm/frame", 1000.0;
  if (unit == "rad") return *shown = "deg", 180.0 / M_PI;
  *shown = unit;
  return 1.0;
}

std::string number(double value, const char* format = "%.3f") {
  if (!std::isfinite(value)) return "-";
  char text[48];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

}  // namespace

double modelFloorHeight(const Model& model) {
  FloorPlane plane;
  // A tilted floor has no single height; the body then goes to z = 0 like a model without one.
  if (findFloorPlane(model.mj.get(), &plane) && plane.normal.z() > 1 - 1e-9) return plane.offset;
  return 0;
}

FitPhysics::FitPhysics(std::shared_ptr<const Model> model)
    : fitted(model), ws(std::make_unique<PhysicsWorkspace>(*model)) {
  checks = makePhysicsModel(model, PhysicsCheckOptions(), ws.get());
}

std::vector<double> lowestFootPoints(FitPhysics& physics, const QposTrajectory& qpos) {
  const mjModel* m = physics.fitted->mj.get();
  mjData* d = physics.ws->ws.data.get();
  const FloorPlane level;  // z = 0, normal +z: distances are heights
  std::vector<double> lowest(qpos.rows(), std::numeric_limits<double>::infinity());
  for (Eigen::Index f = 0; f < qpos.rows(); ++f) {
    for (int i = 0; i < m->nq; ++i) d->qpos[i] = qpos(f, i);
    mj_kinematics(m, d);
    for (int g : physics.checks.foot_geoms) lowest[f] = std::min(lowest[f], geomPlaneDistance(m, d, g, level));
  }
  return lowest;
}

namespace {

// estimateGround reads soles as scale * z - sole_offset of the foot keypoints; placing every foot
// keypoint of a frame at (lowest + sole_offset) / scale makes that frame's sole the fitted
// body's lowest foot point, so the same statistics (and reliability limits) judge the fitted body.
KeypointSequence fittedSoles(const KeypointSequence& keypoints, const std::vector<double>& lowest,
                             double scale, const std::vector<FootKeypoint>& feet) {
  KeypointSequence soles = keypoints;
  std::fill(soles.xyz.begin(), soles.xyz.end(), std::numeric_limits<double>::quiet_NaN());
  for (int f = 0; f < soles.frames; ++f) {
    if (!std::isfinite(lowest[f])) continue;
    for (const FootKeypoint& foot : feet) {
      soles.point(f, foot.keypoint) = Eigen::Vector3d(0, 0, (lowest[f] + foot.sole_offset) / scale);
    }
  }
  return soles;
}

}  // namespace

GroundPlacement placeOnGround(const Model& model, FitPhysics* physics, const KeypointSequence& keypoints,
                              const GroundSpec& spec, SequenceFit* fit) {
  GroundPlacement placement;
  placement.mode = spec.mode;
  placement.target = modelFloorHeight(model);
  switch (spec.mode) {
    case GroundSpec::Mode::None:
      placement.reason = "--ground none: the height is as fitted (the root follows the root keypoint)";
      return placement;
    case GroundSpec::Mode::Height:
      placement.given_height = spec.height;
      placement.floor_before = fit->scale * spec.height;
      placement.applied = true;
      placement.reason = "--ground " + metres(spec.height) + " in the keypoints' frame, " +
                         metres(placement.floor_before) + " at the model's scale";
      break;
    case GroundSpec::Mode::Auto: {
      if (!physics || physics->fitted.get() != &model) throw std::logic_error("placeOnGround: --ground auto needs the physics of the fitted model");
      const std::vector<FootKeypoint> feet = footKeypoints(model);
      if (feet.empty() || physics->checks.foot_geoms.empty()) {
        placement.reason = "not applied: " +
                           (feet.empty() ? "layout '" + model.layout.name + "' maps no keypoint near the soles of " +
                                               model.name + " (ankle, heel or toe)"
                                         : model.name + " has no colliding foot geoms") +
                           "; give --ground HEIGHT or none";
        return placement;
      }
      placement.keypoint_estimate = estimateGround(model, keypoints, fit->scale);
      placement.keypoint_estimated = true;
      const KeypointSequence soles =
          fittedSoles(keypoints, lowestFootPoints(*physics, fit->qpos), fit->scale, feet);
      placement.estimate = estimateGround(model, soles, fit->scale);
      placement.estimated = true;
      placement.floor_before = placement.estimate.height;
      placement.applied = placement.estimate.reliable;
      placement.reason = placement.estimate.reason + " (lowest foot geom of the fitted body)";
      if (!placement.applied) {
        placement.reason += "; the height is left as fitted";
        return placement;
      }
      break;
    }
  }
  placement.shift = placement.target - placement.floor_before;
  fit->qpos.col(model.root_qpos + 2).array() += placement.shift;
  return placement;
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

int FitChecks::failed() const {
  return static_cast<int>(
      std::count_if(summaries.begin(), summaries.end(), [](const CheckSummary& s) { return !s.pass; }));
}

FitChecks checkFit(FitPhysics& physics, const QposTrajectory& qpos, double fps, const KeypointSequence* keypoints,
                   const CheckThresholds& thresholds) {
  const auto started = std::chrono::steady_clock::now();
  FitChecks checks;
  checks.model = &physics.checks;
  checks.thresholds = thresholds;
  checks.series = checkTrajectory(physics.checks, *physics.ws, qpos, fps, keypoints);
  checks.summaries = summarizeChecks(physics.checks, checks.series, thresholds);
  checks.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return checks;
}

std::string describeCheckFloor(const PhysicsModel& model) {
  if (!model.has_floor) return "no floor";
  const mjModel* m = model.model->mj.get();
  char text[160];
  if (model.floor.geom >= 0) {
    const char* name = mj_id2name(m, mjOBJ_GEOM, model.floor.geom);
    std::snprintf(text, sizeof text, "plane geom '%s', offset %.4f m along its normal", name ? name : "(unnamed)",
                  model.floor.offset);
  } else {
    std::snprintf(text, sizeof text, "horizontal plane at z = %.4f m", model.floor.offset);
  }
  return text;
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
       jitter = json::array(), margin = json::array(), joint = json::array(), link = json::array();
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
    margin.push_back(finiteOrNull(c.joint_margin));
    joint.push_back(nameOrNull(m, mjOBJ_JOINT, c.margin_joint));
    link.push_back(finiteOrNull(c.link_angle));
  }
  json frames = {{"self_penetration_m", self}, {"self_pair", pair},     {"jitter_m_s2", jitter},
                 {"joint_margin", margin},     {"margin_joint", joint}, {"link_angle_rad", link}};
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

void printCheckTable(const std::vector<CheckSummary>& summaries, std::ostream& out) {
  char line[320];
  std::snprintf(line, sizeof line, "%-18s %-9s %10s %6s %10s %10s %-18s %-6s %s\n", "check", "unit", "worst",
                "frame", "mean", "value", "threshold", "result", "detail");
  out << line;
  for (const CheckSummary& s : summaries) {
    std::string unit;
    const double k = displayScale(s.unit, &unit);
    const bool ratio = s.tested == "ratio";
    const std::string threshold = s.tested + (s.at_most ? " <= " : " >= ") +
                                  number(ratio ? s.threshold : s.threshold * k, ratio ? "%.3f" : "%.4g");
    std::snprintf(line, sizeof line, "%-18s %-9s %10s %6s %10s %10s %-18s %-6s %s\n", s.name.c_str(), unit.c_str(),
                  number(s.worst * k).c_str(), s.worst_frame >= 0 ? std::to_string(s.worst_frame).c_str() : "-",
                  number(s.mean * k).c_str(), number(ratio ? s.value : s.value * k).c_str(), threshold.c_str(),
                  s.pass ? "pass" : "FAIL", s.detail.c_str());
    out << line;
  }
}

void printCheckFailures(const std::vector<CheckSummary>& summaries, std::ostream& out) {
  for (const CheckSummary& s : summaries) {
    if (s.pass) continue;
    std::string unit;
    const double k = displayScale(s.unit, &unit);
    out << "FAIL " << s.name << ": worst " << number(s.worst * k) << " " << unit << " at frame " << s.worst_frame;
    if (!s.detail.empty()) out << " (" << s.detail << ")";
    if (s.tested == "ratio") {
      out << "; ratio " << number(s.value) << (s.at_most ? " > " : " < ") << number(s.threshold);
    } else {
      out << "; " << s.tested << " " << number(s.value * k) << " " << unit << (s.at_most ? " > " : " < ")
          << number(s.threshold * k, "%.4g");
    }
    out << "\n";
  }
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

}  // namespace kinefit
