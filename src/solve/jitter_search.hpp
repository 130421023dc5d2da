// The jitter cap's search (SequenceFitOptions::jitter_cap): the windowed refinement run with the
// weakest acceleration prior, in every window and on every joint, under which the fitted sites
// accelerate at most target times as much as the keypoints (jitter_cap.hpp's measure).
#pragma once

#include <ostream>
#include <vector>

#include "kinefit/keypoints.hpp"
#include "kinefit/trajectory.hpp"
#include "model/model.hpp"
#include "model/workspace.hpp"
#include "solve/fast_fit.hpp"
#include "solve/jitter_cap.hpp"
#include "solve/temporal_terms.hpp"

namespace kinefit::internal {

struct JitterSearch {
  double target = 1;  // the cap: highest roughness ratio
  double floor = 0;   // Roughness::ratio's floor [model m/frame^2]
  double scale = 1;   // keypoints to model
  // Progress of each run on the whole sequence ("fit sequence", "fit sequence, jitter cap").
  bool quiet = true;
  std::ostream* log = nullptr;
};

// Refines *qpos (a frame-by-frame result) as refineSequenceFast does with windows and temporal,
// then, when the result is rougher than search.target, again with a stronger acceleration
// prior: up a tenfold ladder from the automatic weight until the cap is met (at most 1e4 times
// it), then by regula falsi on log(weight) towards the weakest weight whose ratio is within 1%
// below the cap (the ratio falls about evenly with log(weight)). On a long sequence (at least
// kProbeFrames frames) the ladder and regula falsi run on three evenly spaced stretches of 100
// frames instead, their ratios scaled by the frame pass's on the whole over theirs, aiming 1.5%
// below the cap, and the whole sequence is refined once at the weight found there; while the
// whole is still too rough, the weight rises by the slope of the ratio (at most three whole runs,
// then the search goes on on the whole sequence). Returns the acceleration
// weight of the second differences of the result's windows (0: none used them); *cap says what
// the cap did.
double refineWithJitterCap(const Model& model, Workspace& ws, const KeypointSequence& keypoints,
                           const FitColumns& columns, const FastFitOptions& windows, const TemporalTerms& temporal,
                           const JitterSearch& search, FastScratch& scratch, QposTrajectory* qpos,
                           std::vector<int>* iterations, JitterCap* cap);

// Sequences at least this long search on stretches (refineWithJitterCap).
constexpr int kProbeFrames = 900;

}  // namespace kinefit::internal
