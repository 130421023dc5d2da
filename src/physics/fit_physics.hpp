// What a fit does with physics after the fit: puts the fitted body on the floor
// (`--ground auto|none|HEIGHT`) and runs the checks of validate on the result.
#pragma once

#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "physics/contact_fit.hpp"
#include "physics/ground.hpp"
#include "kinefit/keypoints.hpp"
#include "model/model.hpp"
#include "physics/physics_checks.hpp"
#include "solve/sequence_fit.hpp"

namespace kinefit::internal {

// The physics of one fitted model, made once: the resolved checks model and its workspace (an
// mjData is slow to make for a model with a large njmax, so placement and checks share it).
struct FitPhysics {
  explicit FitPhysics(std::shared_ptr<const Model> model);
  std::shared_ptr<const Model> fitted;
  std::unique_ptr<PhysicsWorkspace> ws;
  PhysicsModel checks;  // the model's plane geom as floor, else a horizontal plane at z = 0
};

// Where the fitted body's floor belongs: the height of the model's horizontal plane geom, else 0.
double modelFloorHeight(const Model& model);

// The lowest point [m, world z] of the foot geoms (FitPhysics::checks.foot_geoms) per frame of qpos.
std::vector<double> lowestFootPoints(FitPhysics& physics, const QposTrajectory& qpos);

// Decides and applies the floor shift to fit->qpos (root translation z of every frame):
//  - Auto: estimateGround's statistics (low percentile refined to the stance cluster, share of
//    frames in contact, spread) over the lowest foot geom point of each fitted frame, applied
//    only when reliable. The fitted body, not the keypoints, is measured: its legs have the
//    model's lengths, not the scaled keypoints', and a pointed foot lowers the toes below the
//    rest-pose sole offset that the keypoint estimate assumes
//    (docs/decisions/2026-12-14-floor-from-the-fitted-body.md).
//  - Height: spec.height is the floor's z in the keypoints' frame (after --up and --units, input
//    metres), so in the fitted body's frame it is fit->scale * height;
//  - None: nothing.
// A layout without foot keypoints, or a model without foot geoms, makes Auto report instead of
// throwing (auto is the default). physics (of model) is needed for Auto only.
GroundPlacement placeOnGround(const Model& model, FitPhysics* physics, const KeypointSequence& keypoints,
                              const GroundSpec& spec, SequenceFit* fit);

// --ground auto's decision from the estimate over the fitted body's lowest foot points and the
// one over the foot keypoints (for comparison): placement's estimates, floor_before, applied,
// reason and, when applied, shift (to placement->target). placeOnGround and a chunked fit, which
// gathers the estimates' per-frame values a chunk at a time, share it.
void decideAutoGround(const GroundEstimate& fitted, const GroundEstimate& keypoints, GroundPlacement* placement);

// The physical checks of a fitted trajectory, as `kinefit validate` runs them.
struct FitChecks {
  const PhysicsModel* model = nullptr;  // FitPhysics::checks
  CheckThresholds thresholds;
  CheckSeries series;
  std::vector<CheckSummary> summaries;
  double seconds = 0;
  int failed() const;
};

// Checks qpos (frames x nq) at fps against physics.checks' floor; with keypoints (same frames,
// the model's layout, z up) the link-direction error too.
FitChecks checkFit(FitPhysics& physics, const QposTrajectory& qpos, double fps, const KeypointSequence* keypoints,
                   const CheckThresholds& thresholds = {});

// The floor the checks used, e.g. "plane geom 'floor', offset 0.0000 m along its normal".
std::string describeCheckFloor(const PhysicsModel& model);

}  // namespace kinefit::internal
