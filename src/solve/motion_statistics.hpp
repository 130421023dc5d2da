// What a sequence's keypoints say about how to weigh the fit's terms, measured before fitting:
// how far the link directions move per frame, how noisy they are, and whether the bones keep
// their lengths; and the rules that turn these into the temporal terms' weights and the weight
// of the links that depend on bone lengths. docs/method.md ("Automatic weights") and
// docs/decisions/2026-12-15-automatic-temporal-weights.md give the reasoning and the
// measurements behind the constants.
#pragma once

#include <cstddef>

#include "kinefit/keypoints.hpp"
#include "model/model.hpp"
#include "solve/temporal_terms.hpp"

namespace kinefit::internal {

struct MotionStatistics {
  // Median change of an observed local link direction per frame [rad], from its change over
  // three frames with the noise's share taken out, so that noise alone does not pass for motion.
  double step = 0;
  // Deviation of one link direction's noise per tangent component [rad], from fourth
  // differences: white noise has 70 times its variance there, smooth motion almost nothing.
  // Only on the links that no bend joint turns: a shin's or a forearm's direction jumps where its
  // limb snaps straight, and with keypoints missing the few stretches left may all span such
  // jumps (a clean sequence with 30% of its keypoints dropped read 0.45 rad). Over any five
  // frames that show the link within kNoiseSpan frames (divided differences), so that gaps
  // leave samples. 0 (not measured) from fewer than kNoiseSamples of them.
  double noise = 0;
  // Stretches in which a local link was seen: five frames that show it within kNoiseSpan (gaps
  // allowed; with 30% of the keypoints missing few links stay seen five frames in a row).
  size_t samples = 0;
  static constexpr size_t kNoiseSamples = 3;
  // Relative frame-to-frame wobble of the bones' lengths (SiteLink::bone) beyond what the noise
  // explains (fourth differences, the same way): a monocular lifter's bone lengths, not noise.
  double length_wobble = 0;
  // The bones' relative length spread over the whole sequence (median over bones of a robust
  // deviation), and the median over the same bones of their direction noise, which white
  // position noise would make about as large: slow changes of length are neither noise nor wobble.
  double length_spread = 0, length_spread_noise = 0;
};
MotionStatistics measureMotion(const Model& model, const KeypointSequence& keypoints);

// The temporal terms of the sequence mode (temporal_terms.hpp) from the keypoints. A MAP
// reading of the fit's cost, c/2 |link residuals|^2 + lambda/2 rho(change), with c the
// weight of one link and link directions of noise sigma:
// - ordinary motion (changes up to the typical step s, at least 0.02 rad: h) is Gaussian:
//   lambda = c sigma^2 / s^2;
// - larger changes (a limb snapping straight, a phase change) are the heavy tail: rho is
//   Cauchy's with scale 3 h, whose cost grows only logarithmically beyond it, so that a jump is
//   neither spread over its neighbours nor shrunk (a Huber penalty, linear beyond h, shrinks
//   every jump by a constant slope, and under noise that slope is what limits lambda);
// - the slope lambda h at h is held at or below 3 c sigma, a Laplace scale of a third of the
//   noise: when the noise swamps the motion, s is a small difference of two large numbers, and
//   trusting it would freeze every jump;
// - lambda stays within [3e-5, 10]; the acceleration term has weight 1e-3 and the same penalty.
// An input without a stretch of any link (MotionStatistics::samples) gets a weak quadratic
// first-order term (lambda 1e-3, threshold 0) and no acceleration term. With only one or two
// the noise is unmeasured (0) and the rule above applies: a quadratic term there turned a knee
// that snaps straight in frames missing its keypoints into a ramp.
TemporalTerms autoTemporalTerms(const Model& model, const MotionStatistics& stats);

// ResidualOptions::unsteady_link_weight: a link that is not a bone tilts when bone lengths
// wobble by w (relative), so it gets (sigma^2 + t^2) / (sigma^2 + t^2 + w^2), t = 0.001. Some
// directions only these links see: on the paper's chain the shoulders' distances from the spine
// alone split the trunk's twist from the clavicles'. There an error in them is taken whole, not
// averaged against the bones, so without noise (sigma) they go almost as soon as the lengths
// wobble at all (lengths within +-1%, w = 0.6%, leave them 1/34; w = 6%, 1/3600). Rigid input
// keeps weight 1 (docs/decisions/2026-12-15-unsteady-link-weight.md).
double unsteadyLinkWeight(const MotionStatistics& stats);

// Whether the bridges over missing keypoints are targets in every frame (BridgeUse::EveryFrame):
// where white noise explains at least half of the links' misfit (noise >= kRigidMismatch, the
// rigid model's share), their longer baselines point more steadily than the bones they span. On
// a lifter's smooth output they would only repeat the bones' directions, at twice the cost.
bool bridgesEveryFrame(const MotionStatistics& stats);

// The jitter cap the fit applies unless told otherwise (SequenceFitOptions::jitter_cap): 1 (no
// jitter the keypoints lack) where the bones' lengths spread over the sequence more than 1%
// and more than twice their direction noise, which white position noise alone would make about
// as large. That marks keypoints that are smooth and yet not those of a rigid skeleton: a
// monocular lifter's, or markers low-passed after triangulation; a rigid model that follows
// them exactly turns their inconsistencies into motion. Elsewhere 0 (off): on exact or merely
// noisy keypoints the fit is no rougher than they are, and a stronger prior only costs accuracy.
double automaticJitterCap(const MotionStatistics& stats);

// The windows' stopping rule for keypoints of noise sigma (FastFitOptions::
// window_cost_tolerance, per frame): noise alone leaves a frame's link terms a cost of about
// sigma^2, and an iteration that gains less than share sigma^2 per frame only moves the fit
// within that noise, along directions the keypoints barely fix (on estimator output the
// windows otherwise run to their iteration cap). At most cap: heavy noise is what the
// temporal terms smooth out over many iterations, and stopping them early would keep it.
// Clean input (sigma near 0) keeps given (docs/decisions/2026-12-18-noise-scaled-window-stop.md).
double windowStopCost(const MotionStatistics& stats, double given, double share, double cap);

}  // namespace kinefit::internal
