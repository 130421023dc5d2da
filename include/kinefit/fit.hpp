// Fitting a keypoint sequence: options in, result out. The stages run in this order: subject
// scaling, the fit itself, smoothing, the floor, the contact stage, the physical checks.
#pragma once

#include <nlohmann/json.hpp>

#include <Eigen/Core>
#include <map>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "kinefit/keypoints.hpp"
#include "kinefit/model.hpp"
#include "kinefit/trajectory.hpp"
#include "kinefit/validate.hpp"

namespace kinefit {

// How frames are fitted. docs/method.md has each one's design and measured accuracy.
enum class Algorithm {
  FromInitialPose,    // the paper's 1a: every frame from the initial pose (NLopt SLSQP)
  FromPreviousFrame,  // the paper's 1b: frame f from the result of frame f-1 (SLSQP)
  Patches,            // the paper's 2_M: patches of M frames with its temporal term, from 1b (SLSQP)
  FastFrames,         // "frame": kinefit's Levenberg-Marquardt frame by frame
  FastSequence,       // "sequence" (default): FastFrames, then overlapping windows solved jointly
                      // with temporal terms, looking ahead and back
};

// "1a", "1b", "2_M", "frame" or "sequence".
std::string algorithmName(Algorithm algorithm, int patch_frames);

// Subject scaling: none, per-segment factors estimated from the keypoints, one factor for the
// whole model, or a factor per body (a body not listed takes its parent's).
struct ScaleSpec {
  enum class Mode { None, Auto, Uniform, PerBody };
  Mode mode = Mode::None;
  double factor = 1;                     // Uniform
  std::map<std::string, double> bodies;  // PerBody
};

// The terms of the contact stage (FitOptions::contacts).
struct ContactTerms {
  bool floor = true;   // no geom below the floor
  bool self = true;    // no two bodies the model lets collide overlap
  bool stance = true;  // a planted foot keeps its place
};

// FitOptions::jitter_cap's default: the cap at 1 where the keypoints' bone lengths spread well
// beyond their noise (smooth keypoints that are not a rigid skeleton's), else none.
constexpr double kAutomaticJitterCap = -1;

struct FitOptions {
  Algorithm algorithm = Algorithm::FastSequence;
  int patch_frames = 5;         // M of 2_M (>= 2)
  double lambda = 0.5;          // temporal weight of 2_M per turn (radians / 2 pi) of change
  Eigen::VectorXd initial_qpos; // (nq) first frame's start (readInitialPose); empty: the rest pose
                                // turned to face the keypoints
  ScaleSpec scale;              // the scaled copy is fitted and checked (FitResult::model)
  int smooth_window = 0;        // Savitzky-Golay window of the output: 0 or odd, >= 3
  int smooth_order = 2;         // its polynomial order, < window
  // sequence only: at most this ratio of the mapped sites' mean acceleration to the keypoints'
  // (both at model scale; validate's jitter ratio). A rougher fit is refined again with the
  // weakest stronger acceleration prior that meets it, before the contact stage (which keeps the
  // last word on contacts and may add some roughness back; fit.json "jitter_cap"). 0: off.
  // 1 asks for no jitter the keypoints lack. kAutomaticJitterCap: 1 where the keypoints call for
  // it (smooth, yet not a rigid skeleton's), else off; the other algorithms then fit uncapped.
  double jitter_cap = kAutomaticJitterCap;
  GroundSpec ground;
  bool checks = true;           // the physical checks of validate on the result
  bool contacts = false;        // refine every frame with contact_terms after the floor
  ContactTerms contact_terms;
  // The contact stage's sweeps between both neighbours after its forward pass, at most (0: the
  // forward pass alone, each frame pulled towards the previous one's correction; cheaper,
  // rougher). Each costs about as much as the forward pass.
  int contact_sweeps = 16;
  double neutral_weight = 1e-3; // pull of joints the keypoints cannot see towards the rest pose
  int max_evaluations = 400;    // objective evaluations per frame at most (SLSQP)
  bool keep_spikes = false;     // frame and sequence: fit single-frame spikes instead of dropping them
  // Fields fit.json's "options" records on top of the fit's own (the CLI records its flags as
  // given, Python its arguments).
  nlohmann::json record = nlohmann::json::object();
};

// One fitted frame.
struct FrameResult {
  double loss = 0;             // the objective at the solution
  double mean_link_angle = 0;  // mean angle between model and keypoint link vectors [rad]
  int links = 0;               // link vectors present
  int evaluations = 0;
  std::string status;          // the solver's result; "empty" for a frame without links
};

// A keypoint that leapt off its track for one frame and was left out of the fit.
struct Spike {
  int frame = 0;        // 0-based in the fitted frames
  int keypoint = 0;     // index into Model::keypointNames()
  double distance = 0;  // its distance from the midpoint of its neighbours [keypoint metres]
};

// The floor under a sequence as estimated from its lowest foot points (model metres, z up).
struct GroundEstimate {
  double height = 0;       // floor height [m]
  double confidence = 0;   // share of frames with feet whose lowest point is in contact (0..1)
  int contact_frames = 0;  // frames whose lowest point is within the contact tolerance of height
  int foot_frames = 0;     // frames with at least one foot point
  double spread = 0;       // median height of the per-frame lowest point above height [m]
  bool reliable = false;   // confidence and spread both within their limits
  std::string reason;      // one line: why it is (not) reliable, with the numbers
};

// What the floor placement did.
struct GroundPlacement {
  GroundSpec::Mode mode = GroundSpec::Mode::Auto;
  GroundEstimate estimate;           // Auto: over the fitted body's feet; decides and is applied
  bool estimated = false;
  GroundEstimate keypoint_estimate;  // Auto: over the scaled foot keypoints, for comparison
  bool keypoint_estimated = false;
  double given_height = 0;  // Height: as given, in the keypoints' frame [input metres]
  double floor_before = 0;  // the floor under the fitted body before the shift [model m]
  double target = 0;        // where it is moved to: the model's floor, else z = 0 [model m]
  double shift = 0;         // added to every frame's root z [m]; 0 when not applied
  bool applied = false;
  std::string reason;       // one line
};

struct FitResult {
  explicit FitResult(Model fitted) : model(std::move(fitted)) {}

  Model model;               // the model fitted: the one given, or its scaled copy
  std::string scaled_mjcf;   // the scaled copy's MJCF text (model_scaled.xml); empty without scaling
  QposTrajectory qpos;       // frames x nq, after smoothing, the floor and the contact stage
  double fps = 30;
  std::vector<FrameResult> frames;
  std::vector<int> empty_frames;  // frames without any link vector: they keep the previous pose
  std::vector<Spike> spikes;
  GroundPlacement ground;
  std::vector<CheckSummary> checks;  // the physical checks; empty when FitOptions::checks is off
  std::string check_floor;           // the floor the checks used, e.g. "plane geom 'floor', ..."
  // fit.json: the totals, the options, the scaling, the floor, the contact stage and the checks'
  // summaries (README "fit.json"); no per-frame detail, so that it stays small for any length.
  nlohmann::json report;
  // frames.csv: one row per frame with the fit's and the checks' per-frame values (README
  // "Output files").
  std::string frame_table;
};

// Fits keypoints (prepared for model: readKeypoints or prepareKeypoints) with options. Progress
// (frames done, frames/s, time left) goes to progress when it is not null. Throws kinefit::Error
// for bad options (naming the option) and for a sequence in which no frame can be fitted.
FitResult fit(const Model& model, const KeypointSequence& keypoints, const FitOptions& options = {},
              std::ostream* progress = nullptr);

// The threads a batch of fits uses by default: every core (hardware_concurrency), 1 if unknown.
int defaultThreadCount();

}  // namespace kinefit
