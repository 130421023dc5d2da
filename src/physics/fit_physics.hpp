// What `kinefit fit` does with physics after the fit: puts the fitted body on the floor
// (`--ground auto|none|HEIGHT`) and runs the checks of `kinefit validate` on the result, for
// fit.json and the summary table.
//
// The table and JSON helpers here produce the same rows and fields as validate.cpp's, so that a
// fit's `physics` section and a validation.json can be read by the same script.
#pragma once

#include <nlohmann/json.hpp>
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

namespace kinefit {

// The physics of one fitted model, made once: the resolved checks model and its workspace (an
// mjData of the humanoid takes ~0.1 s to make, so placement and checks share it).
struct FitPhysics {
  explicit FitPhysics(std::shared_ptr<const Model> model);
  std::shared_ptr<const Model> fitted;
  std::unique_ptr<PhysicsWorkspace> ws;
  PhysicsModel checks;  // the model's plane geom as floor, else a horizontal plane at z = 0
};

// What --ground did to a fit.
struct GroundPlacement {
  GroundSpec::Mode mode = GroundSpec::Mode::Auto;
  // Auto: estimateGround over the fitted body's soles (see placeOnGround), model metres, before
  // the shift; this is what decides and what is applied.
  GroundEstimate estimate;
  bool estimated = false;
  // Auto: estimateGround over the keypoints themselves, for comparison (it assumes the model's
  // feet are where the scaled foot keypoints are, with the rest pose's sole offsets).
  GroundEstimate keypoint_estimate;
  bool keypoint_estimated = false;
  double given_height = 0;    // Height: as given, in the keypoints' frame [input metres]
  double floor_before = 0;    // the floor under the fitted body before the shift [model m]
  double target = 0;          // where it is moved to: the model's floor, else z = 0 [model m]
  double shift = 0;           // added to every frame's root z [m]; 0 when not applied
  bool applied = false;
  std::string reason;         // one line for fit.json and stderr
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
//    rest-pose sole offset that the keypoint estimate assumes (on synthetic motion 13 cm).
//  - Height: spec.height is the floor's z in the keypoints' frame (after --up and --units, input
//    metres), so in the fitted body's frame it is fit->scale * height;
//  - None: nothing.
// A layout without foot keypoints, or a model without foot geoms, makes Auto report instead of
// throwing (auto is the default). physics (of model) is needed for Auto only.
GroundPlacement placeOnGround(const Model& model, FitPhysics* physics, const KeypointSequence& keypoints,
                              const GroundSpec& spec, SequenceFit* fit);

// fit.json's "ground" section.
nlohmann::json groundJson(const GroundPlacement& placement);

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

// validation.json's fields: one summary object per check, and per-frame arrays (SI units, null
// where not measured).
nlohmann::json checkSummaryJson(const CheckSummary& summary);
nlohmann::json checkFramesJson(const PhysicsModel& model, const CheckSeries& series);
nlohmann::json checkThresholdsJson(const CheckThresholds& thresholds);

// fit.json's "physics" section: floor, thresholds, pass, checks, foot_geoms, per_frame, seconds.
nlohmann::json physicsJson(const FitChecks& checks);

// fit.json's "contacts" section: the options of the contact stage and what it did.
nlohmann::json contactReportJson(const ContactModel& model, const ContactFitReport& report);

// The summary table (one row per check, mm and degrees), as validate prints it.
void printCheckTable(const std::vector<CheckSummary>& summaries, std::ostream& out);

// One "FAIL <check>: ..." line per failed check.
void printCheckFailures(const std::vector<CheckSummary>& summaries, std::ostream& out);

}  // namespace kinefit
