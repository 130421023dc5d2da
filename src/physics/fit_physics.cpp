#include "physics/fit_physics.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "kinefit/error.hpp"

namespace kinefit::internal {

namespace {

std::string metres(double value) {
  char text[48];
  std::snprintf(text, sizeof text, "%.4f m", value);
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

void decideAutoGround(const GroundEstimate& fitted, const GroundEstimate& keypoints, GroundPlacement* placement) {
  placement->keypoint_estimate = keypoints;
  placement->keypoint_estimated = true;
  placement->estimate = fitted;
  placement->estimated = true;
  placement->floor_before = fitted.height;
  placement->applied = fitted.reliable;
  placement->reason = fitted.reason + " (lowest foot geom of the fitted body)";
  if (placement->applied) {
    placement->shift = placement->target - placement->floor_before;
  } else {
    placement->reason += "; the height is left as fitted";
  }
}

GroundPlacement placeOnGround(const Model& model, FitPhysics* physics, const KeypointSequence& keypoints,
                              const GroundSpec& spec, SequenceFit* fit) {
  GroundPlacement placement;
  placement.mode = spec.mode;
  placement.target = modelFloorHeight(model);
  switch (spec.mode) {
    case GroundSpec::Mode::None:
      placement.reason = "--ground none: the height is as fitted (the root follows the root keypoint, the whole trajectory shifted to fit every keypoint)";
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
      const KeypointSequence soles =
          fittedSoles(keypoints, lowestFootPoints(*physics, fit->qpos), fit->scale, feet);
      decideAutoGround(estimateGround(model, soles, fit->scale), estimateGround(model, keypoints, fit->scale),
                       &placement);
      if (!placement.applied) return placement;
      break;
    }
  }
  placement.shift = placement.target - placement.floor_before;
  fit->qpos.col(model.root_qpos + 2).array() += placement.shift;
  return placement;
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

}  // namespace kinefit::internal
