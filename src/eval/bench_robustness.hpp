// `kinefit bench --suite robustness`: the paper's protocol (kineposeProtocol, main sequences)
// with its keypoints corrupted as a 3D pose estimator corrupts them (corruption.hpp): Gaussian
// noise of 1, 2 and 5 cm, 10% and 30% of the keypoints missing, bone lengths varying +-10% from
// frame to frame; MPJAS_14 per mode against the hidden truth, scored as the protocol bench does.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "eval/bench.hpp"
#include "kinefit/keypoints.hpp"
#include "model/model.hpp"

namespace kinefit::internal {

struct RobustnessCondition {
  std::string name;          // row label, e.g. "noise 2 cm"
  double noise_sigma = 0;    // [m] (addKeypointNoise)
  double missing_share = 0;  // (dropKeypoints)
  double bone_spread = 0;    // (varyBoneLengths)
  double outlier_share = 0;  // one-frame outliers of 20-40 cm (addSingleFrameOutliers)
};

// The suite's rows: clean, noise 1 / 2 / 5 cm, missing 10% / 30%, bone lengths +-10%, one-frame
// outliers on 1% of the keypoints, and 2 cm of noise with 30% missing.
const std::vector<RobustnessCondition>& robustnessConditions();

// A copy of clean with condition applied to the estimator's keypoints (the layout's input
// keypoints) and the virtual keypoints recomputed from them, as a file read would give them.
// Order: bone lengths, then noise, then outliers, then missing.
KeypointSequence corruptKeypoints(const Model& model, const KeypointSequence& clean,
                                  const RobustnessCondition& condition, uint64_t seed);

// One mode under one condition, pooled over the protocol's main sequences.
struct RobustnessCell {
  double mpjas = 0;          // over the rotating bodies and every frame of the sequences that fitted [rad]
  long frames = 0;           // frames in the protocol
  long completed_frames = 0; // frames with a finite pose (sequences that failed contribute none)
  long empty_frames = 0;     // frames with no link to fit (they keep the previous pose)
  int failed_sequences = 0;  // fitSequence threw
  std::string first_error;
};

struct RobustnessResult {
  std::string model_name, model_path, layout;
  uint64_t seed = 1;
  int sequences = 0, frames_per_sequence = 0, threads = 1;
  std::vector<std::string> algorithms;
  std::vector<RobustnessCondition> conditions;
  std::vector<std::vector<RobustnessCell>> cells;  // [condition][algorithm]
  std::vector<std::string> sequence_names;         // the protocol's main sequences, in order
  // Per fit, [algorithm][condition][sequence] flattened in that order: MPJAS, NaN where it failed.
  std::vector<double> sequence_mpjas;
  double seconds = 0;                              // wall time of the suite [s]
};

// Generates the protocol on command.model (seed, sequences_per_speed), corrupts every main
// sequence per condition (seeds derived from command.seed, the condition and the sequence), fits
// each with each algorithm (2_M with benchLambda) on command.threads threads and scores it. The
// result does not depend on the thread count. Throws kinefit::Error for a bad command.
RobustnessResult runRobustnessBench(const BenchCommand& command, std::ostream& err);

// The MPJAS table (rows: conditions, columns: modes), completion per condition, and the issue's
// targets checked per mode.
std::string robustnessBenchMarkdown(const BenchCommand& command, const RobustnessResult& result);

// Every fit's MPJAS as CSV (algorithm, condition, sequence, mpjas_rad; empty where the fit
// failed): which sequences a pooled row comes from.
std::string robustnessSequencesCsv(const RobustnessResult& result);

}  // namespace kinefit::internal
