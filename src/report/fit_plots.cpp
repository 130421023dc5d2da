#include "report/fit_plots.hpp"

#include <cmath>
#include <map>

#include "kinefit/report.hpp"
#include "model/workspace.hpp"
#include "physics/ground.hpp"
#include "physics/physics_checks.hpp"
#include "util/angles.hpp"

namespace kinefit::internal {
namespace {

const char* const kColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf"};

double thresholdOf(const FitFolder& folder, const std::string& check) {
  for (const CheckSummary& s : folder.validation.checks) {
    if (s.name == check) return s.threshold;
  }
  return NAN;
}

std::vector<double> scaled(std::vector<double> values, double k) {
  for (double& v : values) v *= k;
  return values;
}

}  // namespace

std::vector<double> perFrameValues(const FitFolder& folder, const std::string& key) {
  const nlohmann::json& frames = folder.validation.report["per_frame"];
  std::vector<double> values(folder.qpos.rows(), NAN);
  if (!frames.contains(key)) return values;
  const nlohmann::json& array = frames[key];
  for (size_t f = 0; f < array.size() && f < values.size(); ++f) {
    if (array[f].is_number()) values[f] = array[f].get<double>();
  }
  return values;
}

std::vector<std::string> jointAnglePlots(const FitFolder& folder) {
  std::vector<std::string> plots;
  for (const JointInfo& joint : folder.model->joints()) {
    if (joint.type == "free") continue;
    const bool slide = joint.type == "slide";
    const double k = slide ? 1.0 : kDegreesPerRadian;
    LinePlot plot;
    plot.title = joint.name;
    plot.unit = slide ? "m" : "deg";
    plot.x_step = 1 / folder.fps;
    plot.width = 300;
    plot.height = 150;
    PlotSeries series;
    series.label = "";
    for (int f = 0; f < folder.qpos.rows(); ++f) series.values.push_back(k * folder.qpos(f, joint.qpos));
    plot.series.push_back(series);
    if (joint.limited) plot.bands.push_back({k * joint.lower, k * joint.upper, "range"});
    plots.push_back(svgLinePlot(plot));
  }
  return plots;
}

std::string linkErrorPlot(const FitFolder& folder) {
  if (!folder.keypoints) return "";
  LinePlot plot;
  plot.title = "Link-direction error per frame";
  plot.unit = "deg";
  plot.x_step = 1 / folder.fps;
  plot.series.push_back({"mean over links", scaled(perFrameValues(folder, "link_angle_rad"), kDegreesPerRadian), kColours[0]});
  const double threshold = thresholdOf(folder, "link_angle");
  if (std::isfinite(threshold)) plot.lines.push_back({degrees(threshold), "mean limit"});
  return svgLinePlot(plot);
}

std::string penetrationPlot(const FitFolder& folder) {
  LinePlot plot;
  plot.title = "Penetration per frame";
  plot.unit = "mm";
  plot.x_step = 1 / folder.fps;
  const std::vector<double> floor = perFrameValues(folder, "floor_penetration_m");
  bool has_floor = false;
  for (double v : floor) has_floor = has_floor || std::isfinite(v);
  if (has_floor) plot.series.push_back({"floor", scaled(floor, 1000), kColours[1]});
  plot.series.push_back({"self", scaled(perFrameValues(folder, "self_penetration_m"), 1000), kColours[3]});
  const double limit = thresholdOf(folder, "floor_penetration");
  if (std::isfinite(limit)) plot.lines.push_back({1000 * limit, "floor limit"});
  const double self_limit = thresholdOf(folder, "self_penetration");
  if (std::isfinite(self_limit) && self_limit != limit) plot.lines.push_back({1000 * self_limit, "self limit"});
  return svgLinePlot(plot);
}

std::string footHeightPlot(const FitFolder& folder) {
  const kinefit::Model& model = *folder.model;
  PhysicsWorkspace ws(model.impl());
  const PhysicsModel physics = makePhysicsModel(model.shared(), {}, &ws);
  if (!physics.has_floor || physics.foot_geoms.empty()) return "";
  const mjModel* m = model.mujoco();
  std::map<int, std::vector<double>> by_body;  // body id -> lowest foot geom height per frame
  for (int g : physics.foot_geoms) by_body[m->geom_bodyid[g]].assign(folder.qpos.rows(), INFINITY);
  mjData* d = ws.ws.data.get();
  for (int f = 0; f < folder.qpos.rows(); ++f) {
    mju_copy(d->qpos, folder.qpos.row(f).data(), m->nq);
    mj_kinematics(m, d);
    for (int g : physics.foot_geoms) {
      double& h = by_body[m->geom_bodyid[g]][f];
      h = std::min(h, 1000 * geomPlaneDistance(m, d, g, physics.floor));
    }
  }
  LinePlot plot;
  plot.title = "Foot height above the floor";
  plot.unit = "mm";
  plot.x_step = 1 / folder.fps;
  int i = 0;
  for (const auto& [body, heights] : by_body) {
    const char* name = mj_id2name(m, mjOBJ_BODY, body);
    plot.series.push_back({name ? name : "body " + std::to_string(body), heights, kColours[i++ % 7]});
  }
  plot.lines.push_back({1000 * physics.foot_contact_tolerance, "contact"});
  return svgLinePlot(plot);
}

std::string footContactTimeline(const FitFolder& folder) {
  const nlohmann::json& frames = folder.validation.report["per_frame"];
  if (!frames.contains("foot_contacts")) return "";
  Timeline timeline;
  timeline.title = "Foot geoms touching the floor";
  timeline.x_step = 1 / folder.fps;
  for (const nlohmann::json& name : folder.validation.report["foot_geoms"]) {
    timeline.rows.push_back(name.is_string() ? name.get<std::string>() : "?");
  }
  timeline.on.assign(timeline.rows.size(), std::vector<char>(folder.qpos.rows(), 0));
  const nlohmann::json& contacts = frames["foot_contacts"];
  for (size_t f = 0; f < contacts.size() && f < static_cast<size_t>(folder.qpos.rows()); ++f) {
    for (const nlohmann::json& name : contacts[f]) {
      for (size_t r = 0; r < timeline.rows.size(); ++r) {
        if (name.is_string() && name.get<std::string>() == timeline.rows[r]) timeline.on[r][f] = 1;
      }
    }
  }
  return svgTimeline(timeline);
}

std::string skatingPlot(const FitFolder& folder) {
  const nlohmann::json& frames = folder.validation.report["per_frame"];
  if (!frames.contains("skating_m_per_frame")) return "";
  LinePlot plot;
  plot.title = "Skating: travel of the fastest planted foot";
  plot.unit = "mm/frame";
  plot.x_step = 1 / folder.fps;
  plot.series.push_back({"planted foot travel", scaled(perFrameValues(folder, "skating_m_per_frame"), 1000), kColours[0]});
  const double speed = folder.validation.report["thresholds"].value("skating_speed_m_s", NAN);
  if (std::isfinite(speed)) plot.lines.push_back({1000 * speed / folder.fps, "skating above"});
  return svgLinePlot(plot);
}

}  // namespace kinefit::internal
