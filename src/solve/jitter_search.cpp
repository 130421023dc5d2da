#include "solve/jitter_search.hpp"

#include <algorithm>
#include <cmath>

#include "solve/root_placement.hpp"

namespace kinefit::internal {
namespace {

constexpr int kStretches = 3, kStretchFrames = 100;
// The stretches aim this far below the cap: the whole sequence differs a little from them. A
// whole sequence still too rough aims lower again.
constexpr double kStretchAim = 0.985, kWholeAim = 0.97;
// Whole-sequence runs at the stretches' weight and its corrections, at most.
constexpr int kWholeRuns = 3;

// Frames [first, first + count) of keypoints.
KeypointSequence framesOf(const KeypointSequence& keypoints, int first, int count) {
  KeypointSequence part = keypoints;
  part.frames = count;
  part.first_frame = keypoints.first_frame + first;
  const size_t row = static_cast<size_t>(keypoints.keypoints);
  part.xyz.assign(keypoints.xyz.begin() + first * row * 3, keypoints.xyz.begin() + (first + count) * row * 3);
  if (!keypoints.confidence.empty()) {
    part.confidence.assign(keypoints.confidence.begin() + first * row,
                           keypoints.confidence.begin() + (first + count) * row);
  }
  return part;
}

// The roughness of qpos once its roots are placed on the keypoints (a constant shift changes no
// acceleration).
Roughness placedRoughness(const Model& model, Workspace& ws, const KeypointSequence& keypoints, double scale,
                          QposTrajectory qpos) {
  placeRoots(model, ws, keypoints, scale, &qpos);
  return measureRoughness(model, ws, keypoints, qpos, scale);
}

void add(Roughness* sum, const Roughness& part) {
  sum->sites += part.sites;
  sum->points += part.points;
  sum->frames += part.frames;
}

struct Trial {
  double weight = 0, ratio = 0;
};

// Up a ladder of factor from low (whose ratio is over target) until a weight meets target or
// reaches largest, then up to three regula-falsi steps on log(weight) towards 0.995 target
// while the best ratio is under 0.99 target. run(weight) refines and returns the ratio; keep()
// makes the last run the result: every rung of the ladder (the strongest tried when none meets
// the cap), and each regula-falsi run that meets it. Returns the weight and ratio kept; *under
// (if given) receives the strongest weight tried that missed the cap.
template <class Run, class Keep>
Trial searchWeight(Trial low, double target, double factor, double largest, Run run, Keep keep,
                   Trial* under = nullptr) {
  Trial high = low;
  while (high.ratio > target && high.weight < largest) {
    low = high;
    high.weight *= factor;
    high.ratio = run(high.weight);
    keep();
  }
  for (int step = 0; step < 3 && high.ratio <= target && high.ratio < 0.99 * target; ++step) {
    const double t = (low.ratio - 0.995 * target) / (low.ratio - high.ratio);
    const Trial middle{std::exp(std::log(low.weight) + t * (std::log(high.weight) - std::log(low.weight))), 0.0};
    const double ratio = run(middle.weight);
    if (ratio > target) {
      low = {middle.weight, ratio};
    } else {
      high = {middle.weight, ratio};
      keep();
    }
  }
  if (under) *under = low;
  return high;
}

}  // namespace

double refineWithJitterCap(const Model& model, Workspace& ws, const KeypointSequence& keypoints,
                           const FitColumns& columns, const FastFitOptions& windows, const TemporalTerms& temporal,
                           const JitterSearch& search, FastScratch& scratch, QposTrajectory* qpos,
                           std::vector<int>* iterations, JitterCap* cap) {
  const int frames = keypoints.frames;
  *cap = JitterCap();
  cap->target = search.target;
  // The capped windows: second differences in every window (not only near straight limbs) and
  // on every joint.
  FastFitOptions everywhere = windows;
  everywhere.straight_bend = M_PI;
  everywhere.bend_acceleration = true;
  everywhere.exact_acceleration_solve = true;
  // After their first steps the capped windows creep along what the keypoints barely see, each
  // iteration gaining well under 0.1% of the cost: stopping there takes a third of the
  // iterations and moves no measure (docs/decisions/2026-12-24-automatic-jitter-cap.md).
  everywhere.tolerance = 1e-3;
  const double automatic = std::max(temporal.acceleration, 1e-6), largest = 1e4 * automatic;
  std::ostream silent(nullptr);
  std::ostream& log = search.log ? *search.log : silent;
  // The windows (options, acceleration weight) over part from *refined; its roughness.
  auto runWindows = [&](const KeypointSequence& part, const FastFitOptions& options, double acceleration,
                        QposTrajectory* refined, std::vector<int>* counts, Progress* progress) {
    TemporalTerms stronger = temporal;
    stronger.acceleration = acceleration;
    counts->assign(part.frames, 0);
    refineSequenceFast(model, ws, part, columns, options, stronger, scratch, refined, counts, progress);
    return placedRoughness(model, ws, part, search.scale, *refined);
  };
  // A capped run on the whole sequence, with progress; returns the ratio.
  auto refine = [&](const KeypointSequence& part, double acceleration, QposTrajectory* refined,
                    std::vector<int>* counts) {
    Progress progress("fit sequence, jitter cap", part.frames, search.quiet, log);
    const Roughness roughness = runWindows(part, everywhere, acceleration, refined, counts, &progress);
    progress.finish();
    return roughness.ratio(search.floor);
  };
  const QposTrajectory start = *qpos;
  std::vector<int> counts(frames, 0);
  QposTrajectory result = start, trial;
  std::vector<int> trial_counts;
  Trial found;
  // The search on the whole sequence from low (too rough; *qpos its result): each rung from the
  // one below, each regula-falsi run from the best result that met the cap (starting near the
  // answer halves the iterations). The iterations of the result kept add to *iterations.
  auto searchWhole = [&](Trial low) {
    std::vector<int> kept_counts;
    const Trial kept = searchWeight(
        low, search.target, 10.0, largest,
        [&](double weight) {
          trial = *qpos;
          ++cap->whole_runs;
          return refine(keypoints, weight, &trial, &trial_counts);
        },
        [&] {
          qpos->swap(trial);
          kept_counts.swap(trial_counts);
        });
    for (size_t f = 0; f < kept_counts.size(); ++f) (*iterations)[f] += kept_counts[f];
    cap->after = kept.ratio;
    cap->acceleration = kept.weight;
  };

  if (frames >= kProbeFrames) {
    // Three stretches of the frame-by-frame result, evenly spaced.
    std::vector<KeypointSequence> parts;
    std::vector<QposTrajectory> starts;
    for (int i = 0; i < kStretches; ++i) {
      const int first = static_cast<int>((i + 0.5) * frames / kStretches) - kStretchFrames / 2;
      parts.push_back(framesOf(keypoints, first, kStretchFrames));
      starts.push_back(start.middleRows(first, kStretchFrames));
    }
    // The stretches' ratios count as many times the whole's as the frame pass's are (measured
    // on both for a few kinematics passes): three stretches see some phases of a motion more
    // than others.
    Roughness raw;
    for (int i = 0; i < kStretches; ++i) add(&raw, placedRoughness(model, ws, parts[i], search.scale, starts[i]));
    const double raw_stretches = raw.ratio(search.floor);
    const double raw_whole = placedRoughness(model, ws, keypoints, search.scale, start).ratio(search.floor);
    const double calibration = raw_stretches > 0 && raw_whole > 0 ? raw_whole / raw_stretches : 1.0;
    QposTrajectory refined;
    std::vector<int> part_counts;
    auto stretchRatio = [&](double acceleration, bool capped) {
      Roughness sum;
      for (int i = 0; i < kStretches; ++i) {
        refined = starts[i];
        add(&sum, runWindows(parts[i], capped ? everywhere : windows, acceleration, &refined, &part_counts, nullptr));
      }
      ++cap->stretch_runs;
      return calibration * sum.ratio(search.floor);
    };
    cap->stretch_frames = kStretches * kStretchFrames;
    cap->before = stretchRatio(temporal.acceleration, false);
    if (cap->before > search.target) {
      Trial missed;
      found = searchWeight({automatic, cap->before}, kStretchAim * search.target, 10.0, largest,
                           [&](double weight) { return stretchRatio(weight, true); }, [] {}, &missed);
      // How fast the ratio falls with log(weight) on the stretches.
      const double stretch_slope = (missed.ratio - found.ratio) / std::log(found.weight / missed.weight);
      // The whole sequence at the weight found, each run from the one before. While it is
      // rougher than the cap the weight rises towards kWholeAim by the slope of the last two
      // whole runs (the stretches' after the first; by 1.1 to 10 times, twice without a slope);
      // after kWholeRuns the search goes on on the whole sequence from the last run.
      result = start;
      Trial last_miss;
      bool met = false;
      for (int run = 0; run < kWholeRuns; ++run) {
        found.ratio = refine(keypoints, found.weight, &result, &counts);
        ++cap->whole_runs;
        met = found.ratio <= search.target || found.weight >= largest;
        if (met) break;
        double slope = stretch_slope;
        if (last_miss.weight > 0 && last_miss.ratio > found.ratio) {
          slope = (last_miss.ratio - found.ratio) / std::log(found.weight / last_miss.weight);
        }
        last_miss = found;
        const double step = slope > 0 ? (found.ratio - kWholeAim * search.target) / slope : std::log(2.0);
        found.weight = std::min(largest, found.weight * std::exp(std::clamp(step, std::log(1.1), std::log(10.0))));
      }
      *qpos = std::move(result);
      iterations->swap(counts);
      if (met) {
        cap->after = found.ratio;
        cap->acceleration = found.weight;
      } else {
        searchWhole(last_miss);
      }
      return cap->acceleration;
    }
  }
  // The windows as they are, on the whole sequence.
  Progress progress("fit sequence", frames, search.quiet, log);
  const int with_acceleration =
      refineSequenceFast(model, ws, keypoints, columns, windows, temporal, scratch, &result, &counts, &progress);
  progress.finish();
  ++cap->whole_runs;
  const double ratio = placedRoughness(model, ws, keypoints, search.scale, result).ratio(search.floor);
  // The stretches said the windows meet the cap, or there were none: the whole sequence decides.
  cap->before = cap->after = ratio;
  cap->stretch_frames = 0;
  *qpos = result;
  iterations->swap(counts);
  if (ratio <= search.target) return with_acceleration > 0 ? temporal.acceleration : 0.0;
  searchWhole({automatic, ratio});
  return cap->acceleration;
}

}  // namespace kinefit::internal
