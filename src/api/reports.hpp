// Layer api/: the public functions of include/kinefit/, composed from the layers below, and the
// JSON reports they write. May include util/, model/, io/, solve/, physics/ and include/kinefit/.
//
// The JSON documents kinefit writes: fit.json (fitReport, with its ground, physics and contacts
// sections) and validation.json (the same check fields). A fit's physics section and a
// validation.json have the same fields, so that one script reads both.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "kinefit/fit.hpp"
#include "kinefit/keypoints.hpp"
#include "model/model.hpp"
#include "physics/contact_fit.hpp"
#include "physics/fit_physics.hpp"
#include "physics/physics_checks.hpp"
#include "solve/sequence_fit.hpp"

namespace kinefit::internal {

// What fit.json says about a fit as a whole, gathered from one SequenceFit or frame block by frame
// block from the chunks of a long fit (only one number per frame is kept: the link angle, for
// the median).
struct FitTotals {
  int frames = 0;
  std::vector<double> angles_deg;  // mean link angle of each frame with links [deg]
  double loss_sum = 0;             // over the frames with links
  long evaluations = 0;
  std::vector<int> empty_frames;
  std::vector<Spike> spikes;
  double seconds = 0;
  double scale = 1;
  Eigen::Vector3d root_shift = Eigen::Vector3d::Zero();
  double lambda = 0, temporal_threshold = 0, temporal_acceleration = 0, unsteady_link_weight = 1;
  double keypoint_noise = 0;
  bool bridges_every_frame = false;
  std::string temporal_penalty;  // sequence: "huber" or "cauchy"
  int limb_restarts = 0;

  // Frames [begin, end) of fit's frame reports; frame numbers in the totals are shifted by offset.
  void addFrames(const SequenceFit& fit, int begin, int end, int offset);
  void addFrame(const FrameReport& frame);
  // The weights fit chose for itself (scale, lambda, the temporal penalty and its scale, the
  // acceleration weight, the unsteady links' weight).
  void takeWeights(const SequenceFit& fit);
};

// The totals of a whole fit: every frame, its empty frames, spikes and settings.
FitTotals fitTotals(const SequenceFit& fit);

// A fit onto a model scaled to the keypoints (--scale): fit.json's "model" names the
// model_scaled.xml written beside it (the scaled MJCF was loaded from a temporary file that is
// gone), "model_given" the model it was scaled from.
void nameScaledModel(const std::string& given_mjcf, nlohmann::json* report);

// fit.json content: totals, the spikes, the options (copied verbatim) and the kinefit version;
// then every member of sections (an object, e.g. ground and physics) as a top-level field.
// Per-frame detail goes to frames.csv (frameTable).
nlohmann::json fitReport(const Model& model, const KeypointSequence& keypoints, const FitTotals& totals,
                         const nlohmann::json& options, const nlohmann::json& sections = nlohmann::json::object());
nlohmann::json fitReport(const Model& model, const KeypointSequence& keypoints, const SequenceFit& fit,
                         const nlohmann::json& options, const nlohmann::json& sections = nlohmann::json::object());

// frames.csv, the per-frame table beside fit.json (README "Output files"): the header for a fit
// with checks against physics (null without checks) and, with contacts, the contact stage's
// iterations; then rows, one per frame, frame numbers from first_frame.
std::string frameTableHeader(const PhysicsModel* physics, bool contacts);
// One row: the fit's report of the frame, its checks and foot contact flags (null without
// checks), the contact stage's iterations (< 0 without the stage).
void appendFrameRow(std::string* table, long long frame, double fps, const FrameReport& fit,
                    const PhysicsModel* physics, const FrameChecks* checks, const char* foot_contact,
                    int contact_iterations);
// The whole table of a fit held in memory.
std::string frameTable(const SequenceFit& fit, double fps, const FitChecks* checks,
                       const std::vector<int>* contact_iterations);

// fit.json's "ground" section.
nlohmann::json groundJson(const GroundPlacement& placement);

// validation.json's fields: one summary object per check, and per-frame arrays (SI units, null
// where not measured).
nlohmann::json checkSummaryJson(const CheckSummary& summary);
nlohmann::json checkFramesJson(const PhysicsModel& model, const CheckSeries& series);
nlohmann::json checkThresholdsJson(const CheckThresholds& thresholds);

// fit.json's "physics" section: floor, fps, thresholds, pass, checks, foot_geoms, seconds (the
// per-frame values are in frames.csv).
nlohmann::json physicsJson(const PhysicsModel& model, const CheckThresholds& thresholds,
                           const std::vector<CheckSummary>& summaries, double fps, double seconds);
nlohmann::json physicsJson(const FitChecks& checks);

// fit.json's "contacts" section: the options of the contact stage and what it did (its
// iterations per frame are in frames.csv).
nlohmann::json contactReportJson(const ContactModel& model, const ContactFitReport& report);

}  // namespace kinefit::internal
