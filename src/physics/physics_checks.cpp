#include "physics/physics_checks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

#include "kinefit/error.hpp"
#include "kinefit/interrupt.hpp"
#include "solve/jitter_cap.hpp"
#include "solve/sequence_fit.hpp"

namespace kinefit::internal {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Geoms that can touch anything: contype or conaffinity set. Visual-only geoms (both 0) are
// decoration and never count as penetrating.
bool collides(const mjModel* m, int geom) { return (m->geom_contype[geom] | m->geom_conaffinity[geom]) != 0; }

std::string geomName(const mjModel* m, int geom) {
  const char* name = mj_id2name(m, mjOBJ_GEOM, geom);
  return name ? name : "geom " + std::to_string(geom);
}

std::string bodyName(const mjModel* m, int body) {
  const char* name = mj_id2name(m, mjOBJ_BODY, body);
  return name ? name : "body " + std::to_string(body);
}

std::string jointName(const mjModel* m, int joint) {
  const char* name = mj_id2name(m, mjOBJ_JOINT, joint);
  return name ? name : "joint " + std::to_string(joint);
}

std::string geomList(const mjModel* m) {
  std::string list;
  for (int g = 0; g < m->ngeom; ++g) list += (g ? ", " : "") + geomName(m, g);
  return list.empty() ? "(none)" : list;
}

std::vector<int> footGeomsByName(const mjModel* m, const std::vector<int>& body_geoms,
                                 const std::vector<std::string>& names) {
  std::vector<int> feet;
  for (const std::string& name : names) {
    const int g = mj_name2id(m, mjOBJ_GEOM, name.c_str());
    if (g < 0 || std::find(body_geoms.begin(), body_geoms.end(), g) == body_geoms.end()) {
      throw Error("foot geom '" + name + "' is not a colliding geom of a moving body; the model's geoms are: " +
                  geomList(m));
    }
    feet.push_back(g);
  }
  return feet;
}

// The colliding geoms of the bodies that are lowest when standing at qpos0 (within 1 cm of the
// lowest point: the heel, sole and toe bodies of a human) and of their descendants.
std::vector<int> footGeomsAtRest(const mjModel* m, mjData* d, const std::vector<int>& body_geoms) {
  mju_copy(d->qpos, m->qpos0, m->nq);
  mj_kinematics(m, d);
  const FloorPlane ground;
  std::vector<double> body_lowest(m->nbody, kInfinity);
  double lowest = kInfinity;
  for (int g : body_geoms) {
    const double z = geomPlaneDistance(m, d, g, ground);
    body_lowest[m->geom_bodyid[g]] = std::min(body_lowest[m->geom_bodyid[g]], z);
    lowest = std::min(lowest, z);
  }
  constexpr double kFootBand = 0.01;  // m; the shank's lowest point is 6 cm up in the humanoid
  std::vector<char> foot(m->nbody, 0);
  for (int b = 1; b < m->nbody; ++b) {
    // Bodies are numbered parents first, so the parent's flag is already final.
    foot[b] = body_lowest[b] <= lowest + kFootBand || foot[m->body_parentid[b]];
  }
  std::vector<int> feet;
  for (int g : body_geoms) {
    if (foot[m->geom_bodyid[g]]) feet.push_back(g);
  }
  return feet;
}

// Distance to the nearer end of a limited joint's range [rad, m for slides]; negative outside.
double jointMargin(const mjModel* m, const mjData* d, int joint) {
  const mjtNum* range = m->jnt_range + 2 * joint;
  const mjtNum* q = d->qpos + m->jnt_qposadr[joint];
  if (m->jnt_type[joint] == mjJNT_BALL) {
    // A ball joint's range is [0, largest rotation angle].
    const double angle = 2 * std::atan2(std::sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3]), std::abs(q[0]));
    return range[1] - angle;
  }
  return std::min(q[0] - range[0], range[1] - q[0]);
}

Eigen::Map<const Eigen::Vector3d> geomCentre(const mjData* d, int geom) {
  return Eigen::Map<const Eigen::Vector3d>(d->geom_xpos + 3 * geom);
}

}  // namespace

PhysicsModel makePhysicsModel(std::shared_ptr<const Model> model, const PhysicsCheckOptions& options,
                              PhysicsWorkspace* scratch) {
  PhysicsModel checks;
  const mjModel* m = model->mj.get();
  checks.model = std::move(model);
  checks.foot_contact_tolerance = options.foot_contact_tolerance;
  if (options.floor) {
    checks.has_floor = true;
    if (!(options.use_model_floor && findFloorPlane(m, &checks.floor))) {
      checks.floor = FloorPlane();
      checks.floor.offset = options.floor_height;
    }
  }
  for (int g = 0; g < m->ngeom; ++g) {
    const int type = m->geom_type[g];
    if (m->geom_bodyid[g] > 0 && collides(m, g) && type != mjGEOM_PLANE && type != mjGEOM_HFIELD) {
      checks.body_geoms.push_back(g);
    }
  }
  if (!options.foot_geoms.empty()) {
    checks.foot_geoms = footGeomsByName(m, checks.body_geoms, options.foot_geoms);
  } else if (scratch) {
    checks.foot_geoms = footGeomsAtRest(m, scratch->ws.data.get(), checks.body_geoms);
  } else {
    std::unique_ptr<mjData, void (*)(mjData*)> d(mj_makeData(m), mj_deleteData);
    checks.foot_geoms = footGeomsAtRest(m, d.get(), checks.body_geoms);
  }
  for (int j = 0; j < m->njnt; ++j) {
    if (m->jnt_limited[j] && m->jnt_type[j] != mjJNT_FREE) checks.limited_joints.push_back(j);
  }
  for (int s = 0; s < m->nsite; ++s) {
    if (m->site_bodyid[s] > 0) checks.jitter_sites.push_back(s);
  }
  return checks;
}

PhysicsWorkspace::PhysicsWorkspace(const Model& model) : ws(model), made_for(model.mj.get()) {}

void checkFrame(const PhysicsModel& model, PhysicsWorkspace& ws, FrameChecks* checks, char* contact) {
  const mjModel* m = model.model->mj.get();
  const mjData* d = ws.ws.data.get();

  // Floor: PhysDiff's penetration and floating (Yuan et al. 2023, "PhysDiff: Physics-Guided
  // Human Motion Diffusion Model") measure the lowest body point below and above the ground;
  // here the body's surface is its collision geoms, so the lowest geom point decides both.
  if (model.has_floor && !model.body_geoms.empty()) {
    double lowest = kInfinity;
    for (int g : model.body_geoms) {
      const double distance = geomPlaneDistance(m, d, g, model.floor);
      if (distance < lowest) {
        lowest = distance;
        checks->lowest_geom = g;
      }
    }
    checks->floor_penetration = std::max(0.0, -lowest);
    checks->floor_geom = lowest < 0 ? checks->lowest_geom : -1;
    checks->float_height = std::max(0.0, lowest);
    checks->foot_contacts = 0;
    for (size_t i = 0; i < model.foot_geoms.size(); ++i) {
      const bool touching = geomPlaneDistance(m, d, model.foot_geoms[i], model.floor) <= model.foot_contact_tolerance;
      if (contact) contact[i] = touching;
      checks->foot_contacts += touching;
    }
  }

  // Self-penetration: the deepest of MuJoCo's contacts between two moving bodies; UHC (Luo et
  // al. 2021, "Dynamics-Regulated Kinematic Policy for Egocentric Pose Estimation") and PhysDiff
  // count such body-body interpenetration as a physical artefact of kinematic motion.
  checks->self_penetration = 0;
  checks->self_body1 = checks->self_body2 = -1;
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    const int b1 = m->geom_bodyid[c.geom1];
    const int b2 = m->geom_bodyid[c.geom2];
    if (b1 == 0 || b2 == 0 || !(-c.dist > checks->self_penetration)) continue;
    checks->self_penetration = -c.dist;
    checks->self_body1 = b1;
    checks->self_body2 = b2;
  }

  checks->joint_margin = kInfinity;
  checks->margin_joint = -1;
  for (int j : model.limited_joints) {
    const double margin = jointMargin(m, d, j);
    if (margin < checks->joint_margin) {
      checks->joint_margin = margin;
      checks->margin_joint = j;
    }
  }
}

namespace {

// For frame f - 1 once frame f is placed: the mean |second difference| * fps^2 over the mapped
// keypoints present in frames f - 2, f - 1 and f, of their sites and of the keypoints scaled to
// the model (series->keypoint_scale).
void keypointJitter(const Model& model, const KeypointSequence& keypoints, PhysicsWorkspace& ws, int f,
                    CheckSeries* series) {
  Eigen::Matrix3Xd& now = ws.keypoint_sites[f % 3];
  keypointSites(model, ws.ws.data.get(), &now);
  if (f < 2) return;
  double sites = 0, points = 0;
  if (!meanAccelerations(model, keypoints, f - 1, series->keypoint_scale, ws.keypoint_sites[(f - 2) % 3],
                         ws.keypoint_sites[(f - 1) % 3], now, &sites, &points)) {
    return;
  }
  const double fps2 = series->fps * series->fps;
  series->frames[f - 1].site_jitter = sites * fps2;
  series->frames[f - 1].keypoint_jitter = points * fps2;
}

}  // namespace

CheckSeries checkTrajectory(const PhysicsModel& model, PhysicsWorkspace& ws, const QposTrajectory& qpos,
                            double fps, const KeypointSequence* keypoints,
                            double keypoint_scale) {
  const Model& kinefit_model = *model.model;
  const mjModel* m = kinefit_model.mj.get();
  mjData* d = ws.ws.data.get();
  if (qpos.cols() != m->nq) {
    throw Error("physics checks: the trajectory has " + std::to_string(qpos.cols()) + " columns, model " +
                kinefit_model.mjcf_path + " has nq = " + std::to_string(m->nq));
  }
  if (!(fps > 0)) throw Error("physics checks: fps must be positive");
  if (ws.made_for != m) {
    throw Error("physics checks: the workspace was made for another model than " + kinefit_model.mjcf_path);
  }
  if (keypoints) {
    if (keypoints->frames != qpos.rows()) {
      throw Error(keypoints->source + ": has " + std::to_string(keypoints->frames) + " frames, the trajectory " +
                  std::to_string(qpos.rows()));
    }
    if (keypoints->keypoints != static_cast<int>(kinefit_model.layout.keypoints.size())) {
      throw Error(keypoints->source + ": has " + std::to_string(keypoints->keypoints) +
                  " keypoints per frame, layout '" + kinefit_model.layout.name + "' has " +
                  std::to_string(kinefit_model.layout.keypoints.size()));
    }
  }
  const int frames = static_cast<int>(qpos.rows());
  const size_t feet = model.foot_geoms.size();
  const int sites = static_cast<int>(model.jitter_sites.size());
  for (Eigen::Matrix3Xd& buffer : ws.sites) buffer.setZero(3, sites);
  ws.feet_previous.setZero(3, static_cast<Eigen::Index>(feet));
  ws.contact_previous.assign(feet, 0);
  CheckSeries series;
  series.fps = fps;
  series.frames.assign(frames, FrameChecks());
  series.foot_contact.assign(static_cast<size_t>(frames) * feet, 0);
  // A chunk of a long file is checked at the scale of the whole (the first chunk's), not its own.
  if (keypoints) {
    series.keypoint_scale =
        keypoint_scale > 0 ? keypoint_scale : estimateKeypointScale(kinefit_model, ws.ws, *keypoints);
  }

  for (int f = 0; f < frames; ++f) {
    throwIfStopRequested();
    FrameChecks& checks = series.frames[f];
    char* contact = feet ? &series.foot_contact[f * feet] : nullptr;
    mju_copy(d->qpos, qpos.row(f).data(), m->nq);
    mj_kinematics(m, d);
    mj_collision(m, d);
    checkFrame(model, ws, &checks, contact);

    // Foot skating: horizontal travel of a foot that touches the floor in both frames, as in
    // GMD's skating ratio (Karunratanakul et al. 2023, "Guided Motion Diffusion for Controllable
    // Human Motion Synthesis"), PhysDiff's "skate" and UHC's foot sliding; measured on foot geom
    // centres projected onto the floor plane.
    if (model.has_floor) {
      if (f > 0) checks.skating = 0;
      for (size_t i = 0; i < feet; ++i) {
        const Eigen::Map<const Eigen::Vector3d> centre = geomCentre(d, model.foot_geoms[i]);
        if (f > 0 && contact[i] && ws.contact_previous[i]) {
          const Eigen::Vector3d step = centre - ws.feet_previous.col(i);
          const double travel = (step - model.floor.normal * model.floor.normal.dot(step)).norm();
          if (travel > checks.skating) {
            checks.skating = travel;
            checks.skating_geom = model.foot_geoms[i];
          }
        }
        ws.feet_previous.col(i) = centre;
        ws.contact_previous[i] = contact[i];
      }
    }

    // Jitter: the mean over sites of |p(f+1) - 2 p(f) + p(f-1)| * fps^2, the acceleration
    // magnitude that UHC and PhysDiff report as "accel" (there in mm/frame^2: multiply by
    // 1000 / fps^2). Computed for frame f - 1 once frame f is known.
    Eigen::Matrix3Xd& now = ws.sites[f % 3];
    for (int s = 0; s < sites; ++s) now.col(s) = Eigen::Map<const Eigen::Vector3d>(d->site_xpos + 3 * model.jitter_sites[s]);
    if (f >= 2 && sites > 0) {
      const Eigen::Matrix3Xd& middle = ws.sites[(f - 1) % 3];
      const Eigen::Matrix3Xd& before = ws.sites[(f - 2) % 3];
      double sum = 0;
      for (int s = 0; s < sites; ++s) sum += (now.col(s) - 2 * middle.col(s) + before.col(s)).norm();
      series.frames[f - 1].jitter = sum / sites * fps * fps;
    }

    if (keypoints) {
      observedTargets(kinefit_model, *keypoints, f, &ws.targets);
      if (!ws.targets.empty()) checks.link_angle = meanLinkAngle(kinefit_model, ws.ws, ws.targets);
      keypointJitter(kinefit_model, *keypoints, ws, f, &series);
    }
  }
  return series;
}

namespace {

// Fills value and pass from the statistic named in summary->tested.
void judge(CheckSummary* summary) {
  if (summary->tested == "worst") summary->value = summary->worst;
  if (summary->tested == "mean") summary->value = summary->mean;
  if (!std::isfinite(summary->value)) {
    summary->pass = true;  // nothing measured: nothing to fail
    return;
  }
  summary->pass = summary->at_most ? summary->value <= summary->threshold : summary->value >= summary->threshold;
}

CheckSummary makeSummary(const std::string& name, const std::string& unit, const std::string& tested,
                         double threshold) {
  CheckSummary summary;
  summary.name = name;
  summary.unit = unit;
  summary.tested = tested;
  summary.threshold = threshold;
  return summary;
}

// The per-frame value of each statistic, in CheckAccumulator's order.
double statisticValue(int statistic, const FrameChecks& c) {
  switch (statistic) {
    case 0: return c.floor_penetration;
    case 1: return c.float_height;
    case 2: return c.self_penetration;
    case 3: return c.skating;
    case 4: return c.jitter;
    case 5: return c.joint_margin;
    case 6: return c.link_angle;
    default: return c.site_jitter;
  }
}

}  // namespace

CheckAccumulator::CheckAccumulator(const PhysicsModel& model, const CheckThresholds& thresholds, double fps)
    : model_(&model), thresholds_(thresholds), skating_limit_(thresholds.skating_speed / fps) {}

void CheckAccumulator::add(const FrameChecks& checks, int frame) {
  for (int k = 0; k < kStatistics; ++k) {
    Statistic& s = statistics_[k];
    const double v = statisticValue(k, checks);
    if (!std::isfinite(v)) continue;
    s.sum += v;
    ++s.count;
    // The joint margin's worst is its smallest; on a tie the first frame stays.
    if (s.worst_frame < 0 || (k == 5 ? v < s.worst : v > s.worst)) {
      s.worst = v;
      s.worst_frame = frame;
      s.at_worst = checks;
    }
  }
  if (std::isfinite(checks.skating)) skating_frames_ += checks.skating > skating_limit_;
  if (std::isfinite(checks.site_jitter) && std::isfinite(checks.keypoint_jitter)) {
    site_jitter_sum_ += checks.site_jitter;
    keypoint_jitter_sum_ += checks.keypoint_jitter;
    ++jitter_frames_;
  }
}

std::vector<CheckSummary> CheckAccumulator::summaries() const {
  const mjModel* m = model_->model->mj.get();
  const CheckThresholds& thresholds = thresholds_;
  std::vector<CheckSummary> summaries;
  // worst, worst_frame and mean of a statistic, and the frame checks at its worst (null if none).
  auto fill = [&](int k, CheckSummary* summary) -> const FrameChecks* {
    const Statistic& s = statistics_[k];
    summary->worst = s.worst;
    summary->worst_frame = s.worst_frame;
    if (s.count > 0) summary->mean = s.sum / s.count;
    return s.worst_frame >= 0 ? &s.at_worst : nullptr;
  };

  if (model_->has_floor) {
    CheckSummary floor = makeSummary("floor_penetration", "m", "worst", thresholds.max_floor_penetration);
    if (const FrameChecks* w = fill(0, &floor); w && w->floor_geom >= 0) floor.detail = geomName(m, w->floor_geom);
    judge(&floor);
    summaries.push_back(floor);

    CheckSummary high = makeSummary("float", "m", "mean", thresholds.max_mean_float);
    if (const FrameChecks* w = fill(1, &high); w && w->lowest_geom >= 0) high.detail = geomName(m, w->lowest_geom);
    judge(&high);
    summaries.push_back(high);
  }

  CheckSummary self = makeSummary("self_penetration", "m", "worst", thresholds.max_self_penetration);
  if (const FrameChecks* w = fill(2, &self); w && w->self_body1 >= 0) {
    self.detail = bodyName(m, w->self_body1) + " / " + bodyName(m, w->self_body2);
  }
  judge(&self);
  summaries.push_back(self);

  if (model_->has_floor) {
    // GMD's skating ratio: the share of adjacent-frame pairs in which a foot in contact moves
    // faster than the threshold speed.
    CheckSummary skate = makeSummary("skating", "m/frame", "ratio", thresholds.max_skating_ratio);
    if (const FrameChecks* w = fill(3, &skate); w && w->skating_geom >= 0) skate.detail = geomName(m, w->skating_geom);
    const int pairs = statistics_[3].count;
    if (pairs > 0) skate.value = static_cast<double>(skating_frames_) / pairs;
    judge(&skate);
    summaries.push_back(skate);
  }

  if (jitter_frames_ > 0) {
    // The keypoints' own acceleration is the yardstick: the mapped sites' over the keypoints',
    // summed over the frames that have both.
    CheckSummary jitter = makeSummary("jitter", "m/s^2", "ratio", thresholds.max_jitter_ratio);
    fill(7, &jitter);
    const double floor = thresholds.jitter_floor * jitter_frames_;
    jitter.value = site_jitter_sum_ / std::max(keypoint_jitter_sum_, floor);
    char detail[128];
    std::snprintf(detail, sizeof detail, "keypoints' own: mean %.3f m/s^2%s", keypoint_jitter_sum_ / jitter_frames_,
                  keypoint_jitter_sum_ < floor ? " (counted as the floor)" : "");
    jitter.detail = detail;
    judge(&jitter);
    summaries.push_back(jitter);
  } else {
    CheckSummary jitter = makeSummary("jitter", "m/s^2", "mean", thresholds.max_mean_jitter);
    fill(4, &jitter);
    judge(&jitter);
    summaries.push_back(jitter);
  }

  CheckSummary range = makeSummary("joint_range", "rad", "worst", -thresholds.joint_range_tolerance);
  range.at_most = false;
  if (const FrameChecks* w = fill(5, &range); w && w->margin_joint >= 0) range.detail = jointName(m, w->margin_joint);
  judge(&range);
  summaries.push_back(range);

  if (statistics_[6].count > 0) {
    CheckSummary link = makeSummary("link_angle", "rad", "mean", thresholds.max_mean_link_angle);
    fill(6, &link);
    judge(&link);
    summaries.push_back(link);
  }
  return summaries;
}

std::vector<CheckSummary> summarizeChecks(const PhysicsModel& model, const CheckSeries& series,
                                          const CheckThresholds& thresholds) {
  CheckAccumulator accumulator(model, thresholds, series.fps);
  for (size_t f = 0; f < series.frames.size(); ++f) accumulator.add(series.frames[f], static_cast<int>(f));
  return accumulator.summaries();
}

}  // namespace kinefit::internal
