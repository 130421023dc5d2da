#include "solve/motion_statistics.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "solve/link_residuals.hpp"
#include "util/median.hpp"

namespace kinefit::internal {
namespace {

// Median norms of Gaussian noise of deviation 1: |x| in 1-D, |(x, y)| in 2-D.
constexpr double kMedianAbs1 = 0.6745;
constexpr double kMedianNorm2 = 1.177;
constexpr int kStepLag = 3;
// The acceleration term's weight over lambda under noise: (typical step / typical change of
// step)^2 (autoTemporalTerms).
constexpr double kAccelerationPerStep = 30;
// The temporal penalty's scale over the typical step (autoTemporalTerms).
constexpr double kCauchyScale = 3;
// A bone's length spread counts from this many frames in which it is seen.
constexpr size_t kSpreadFrames = 10;

// The link's vector at frame f, false when either keypoint is missing or they coincide.
bool linkVector(const KeypointSequence& keypoints, const SiteLink& link, int f, Eigen::Vector3d* v) {
  if (!keypoints.present(f, link.keypoint_from) || !keypoints.present(f, link.keypoint_to)) return false;
  *v = keypoints.point(f, link.keypoint_to) - keypoints.point(f, link.keypoint_from);
  return v->norm() > 1e-9;
}

double fourthDifference(const double* x) { return x[0] - 4 * x[1] + 6 * x[2] - 4 * x[3] + x[4]; }

// The fourth divided difference of a link's directions at five present frames t[0] < ... < t[4]
// (gaps allowed), scaled to unit noise gain: |sum c_i d_i| / |c| with c_i = 1 / prod_{j != i}
// (t_i - t_j). It cancels motion up to a cubic and, for white noise of sigma per tangent
// component, is Rayleigh-distributed with scale sigma; on consecutive frames it is the plain
// fourth difference over sqrt(70).
double gappedFourthDifference(const int* t, const Eigen::Vector3d* d) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double norm2 = 0;
  for (int i = 0; i < 5; ++i) {
    double c = 1;
    for (int j = 0; j < 5; ++j) {
      if (j != i) c /= t[i] - t[j];
    }
    sum += c * d[i];
    norm2 += c * c;
  }
  return sum.norm() / std::sqrt(norm2);
}

// The longest span of five present frames that gappedFourthDifference reads: a cubic follows
// ordinary motion over a third of a second at 30 frames/s.
constexpr int kNoiseSpan = 8;

}  // namespace

MotionStatistics measureMotion(const Model& model, const KeypointSequence& keypoints) {
  const int frames = keypoints.frames;
  MotionStatistics stats;
  std::vector<double> lagged, steady_wiggles;
  size_t stretches = 0;  // spans of five frames within kNoiseSpan in which a local link was seen
  // Per bone: the square of its length wobble minus that of its direction noise.
  std::vector<double> excess;
  // Per bone: its lengths' relative spread over the whole sequence, and its direction noise.
  std::vector<double> spreads, spread_noises;
  for (const SiteLink& link : model.local_links) {
    if (link.bridge()) continue;  // measured on the bones it bridges
    // The link's vector in every frame that shows it.
    std::vector<char> present(frames, 0);
    std::vector<Eigen::Vector3d> vectors(frames);
    std::vector<int> seen;
    for (int f = 0; f < frames; ++f) {
      present[f] = linkVector(keypoints, link, f, &vectors[f]);
      if (present[f]) seen.push_back(f);
    }
    for (int f = 0; f + kStepLag < frames; ++f) {
      if (present[f] && present[f + kStepLag]) {
        lagged.push_back((vectors[f + kStepLag].normalized() - vectors[f].normalized()).norm());
      }
    }
    std::vector<double> lengths, length_wiggles, direction_wiggles;
    for (int f : seen) lengths.push_back(vectors[f].norm());
    const double typical = lengths.empty() ? 0.0 : upperMedian(lengths);
    // A bone's wiggles over five frames in a row.
    for (int f = 2; link.bone && f + 2 < frames; ++f) {
      bool ok = true;
      for (int k = 0; k < 5 && ok; ++k) ok = present[f - 2 + k];
      if (!ok) continue;
      double l[5];
      Eigen::Vector3d d[5];
      for (int k = 0; k < 5; ++k) {
        l[k] = vectors[f - 2 + k].norm();
        d[k] = vectors[f - 2 + k] / l[k];
      }
      direction_wiggles.push_back((d[0] - 4 * d[1] + 6 * d[2] - 4 * d[3] + d[4]).norm());
      length_wiggles.push_back(std::abs(fourthDifference(l)) / typical);
    }
    // Five present frames close enough count as a stretch, so that missing keypoints leave
    // samples. The noise: on the links no bend joint turns (a shin's direction jumps where the
    // knee snaps straight, which fourth differences read as noise).
    std::vector<Eigen::Vector3d> units;
    for (int f : seen) units.push_back(vectors[f].normalized());
    for (size_t k = 0; k + 4 < seen.size(); ++k) {
      if (seen[k + 4] - seen[k] > kNoiseSpan) continue;
      ++stretches;
      if (!link.turned_by_bend) steady_wiggles.push_back(gappedFourthDifference(&seen[k], &units[k]));
    }
    // A bone's direction noise, where it has enough fourth differences (-1: not measured).
    const double direction_noise = direction_wiggles.size() >= 3
                                       ? upperMedian(direction_wiggles) / (kMedianNorm2 * std::sqrt(70.0))
                                       : -1.0;
    if (link.bone && lengths.size() >= kSpreadFrames) {
      std::vector<double> deviations(lengths.size());
      for (size_t i = 0; i < lengths.size(); ++i) deviations[i] = std::abs(lengths[i] - typical);
      spreads.push_back(upperMedian(deviations) / (kMedianAbs1 * typical));
      spread_noises.push_back(direction_noise);  // unmeasured: the sequence's, below
    }
    if (length_wiggles.size() < 3) continue;
    // White position noise moves a bone's relative length as much as its direction (sigma
    // sqrt(2) / length along the bone and across it); a lifter's length estimate only the first.
    const double length_noise = upperMedian(length_wiggles) / (kMedianAbs1 * std::sqrt(70.0));
    excess.push_back(length_noise * length_noise - direction_noise * direction_noise);
  }
  stats.samples = stretches;
  if (stretches == 0) return stats;
  if (steady_wiggles.size() >= MotionStatistics::kNoiseSamples) stats.noise = upperMedian(steady_wiggles) / kMedianNorm2;
  if (!spreads.empty()) {
    for (double& noise : spread_noises) noise = noise < 0 ? stats.noise : noise;
    stats.length_spread = upperMedian(spreads);
    stats.length_spread_noise = upperMedian(spread_noises);
  }
  if (!lagged.empty()) {
    // Two independent noisy directions differ by noise of sqrt(2) sigma per component.
    const double change = upperMedian(lagged);
    const double noise_part = kMedianNorm2 * std::sqrt(2.0) * stats.noise;
    stats.step = std::sqrt(std::max(change * change - noise_part * noise_part, 0.0)) / kStepLag;
  }
  if (!excess.empty()) stats.length_wobble = std::sqrt(std::max(upperMedian(excess), 0.0));

  return stats;
}

TemporalTerms autoTemporalTerms(const Model& model, const MotionStatistics& stats) {
  TemporalTerms terms;
  if (stats.samples == 0) {
    terms.lambda = 1e-3;  // too short to tell a jump from motion: weak and quadratic
    return terms;
  }
  const double link_weight = 1.0 / std::max<size_t>(model.layout_local_links, 1);
  const double sigma = stats.noise, step = stats.step;
  // Changes up to h are ordinary motion; the Cauchy penalty's scale, 3 h, puts the point where
  // a change stops costing more quadratically (its slope peaks at the scale) well past them.
  const double h = std::max(step, 0.02);
  terms.penalty = TemporalPenalty::Cauchy;
  terms.threshold = terms.acceleration_threshold = kCauchyScale * h;
  terms.acceleration = 1e-3;
  if (!(step > 1e-12) && !(sigma > 1e-12)) {
    terms.lambda = 10.0;  // no motion and no noise: hold still
    return terms;
  }
  const double gaussian = step > 1e-12 ? link_weight * sigma * sigma / (step * step)
                                       : std::numeric_limits<double>::infinity();
  const double slope_bound = 3 * link_weight * sigma / h;
  terms.lambda = std::clamp(std::min(gaussian, slope_bound), 3e-5, 10.0);
  // Under noise the second differences smooth best: ordinary motion changes its speed by about
  // s / sqrt(30) per frame (a period of about 34 frames), so mu = 30 lambda, weighed by the share
  // of the links' misfit that white noise explains (a lifter's smooth output has little noise
  // and its misfit is the rigid model's). Once that is above the straight limbs' 1e-3 it goes
  // into every window.
  const double explained = sigma * sigma / (sigma * sigma + kRigidMismatch * kRigidMismatch);
  const double smoothing = kAccelerationPerStep * terms.lambda * explained;
  if (smoothing > terms.acceleration) {
    terms.acceleration = smoothing;
    terms.acceleration_everywhere = true;
  }
  return terms;
}

bool bridgesEveryFrame(const MotionStatistics& stats) { return stats.noise >= kRigidMismatch; }

double unsteadyLinkWeight(const MotionStatistics& stats) {
  // The relative length error below which these links still split the trunk's twist right.
  const double trusted = 0.001;
  const double seen = stats.noise * stats.noise + trusted * trusted;
  return seen / (seen + stats.length_wobble * stats.length_wobble);
}

double automaticJitterCap(const MotionStatistics& stats) {
  const bool unexplained = stats.length_spread > 0.01 && stats.length_spread > 2 * stats.length_spread_noise;
  return unexplained ? 1.0 : 0.0;
}

double windowStopCost(const MotionStatistics& stats, double given, double share, double cap) {
  return std::max(given, std::min(cap, share * stats.noise * stats.noise));
}

}  // namespace kinefit::internal
