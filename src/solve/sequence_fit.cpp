#include "solve/sequence_fit.hpp"

#include <algorithm>

#include <chrono>
#include <cmath>

#include "kinefit/error.hpp"
#include "solve/jitter_search.hpp"
#include "solve/limb_restart.hpp"
#include "solve/motion_statistics.hpp"
#include "solve/multi_start.hpp"
#include "solve/patch_fit.hpp"
#include "util/progress.hpp"
#include "solve/root_alignment.hpp"
#include "solve/root_placement.hpp"
#include "solve/spike_filter.hpp"
#include "model/observable_joints.hpp"
#include "model/workspace.hpp"

namespace kinefit::internal {

double estimateKeypointScale(const Model& model, const KeypointSequence& keypoints) {
  Workspace ws(model);
  return estimateKeypointScale(model, ws, keypoints);
}

double estimateKeypointScale(const Model& model, Workspace& ws, const KeypointSequence& keypoints) {
  const mjModel* m = model.mj.get();
  ws.qpos = Eigen::Map<const Eigen::VectorXd>(m->qpos0, m->nq);
  updateSitePositions(model, ws);
  const mjData* d = ws.data.get();
  double model_sum = 0, keypoint_sum = 0;
  std::vector<double> lengths;
  for (const SiteLink& link : model.local_links) {
    if (link.bridge()) continue;  // its length follows the bend it bridges
    // A link that points a model site at another keypoint's site (a layout override) has no
    // length in common with its keypoints.
    if (link.site_from != model.keypoint_site[link.keypoint_from] ||
        link.site_to != model.keypoint_site[link.keypoint_to]) {
      continue;
    }
    lengths.clear();
    for (int f = 0; f < keypoints.frames; ++f) {
      if (keypoints.present(f, link.keypoint_from) && keypoints.present(f, link.keypoint_to)) {
        lengths.push_back((keypoints.point(f, link.keypoint_to) - keypoints.point(f, link.keypoint_from)).norm());
      }
    }
    if (lengths.empty()) continue;
    std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
    keypoint_sum += lengths[lengths.size() / 2];
    const Eigen::Map<const Eigen::Vector3d> a(d->site_xpos + 3 * link.site_from);
    const Eigen::Map<const Eigen::Vector3d> b(d->site_xpos + 3 * link.site_to);
    model_sum += (b - a).norm();
  }
  return keypoint_sum > 0 ? model_sum / keypoint_sum : 1.0;
}

namespace {

// The first frame of a pass from the rest pose: the best of frameStarts (multi_start.hpp).
Eigen::VectorXd bestFirstFrameStart(const Model& model, Workspace& ws, const KeypointSequence& keypoints, int frame,
                                    const FrameSolve& solve) {
  return bestOfStarts(model, ws, keypoints, frame, frameStarts(model), solve);
}

// Frame-by-frame fits (1a: every frame from the initial pose; 1b: from the previous result).
void fitFrameByFrame(const Model& model, const KeypointSequence& keypoints, const SequenceFitOptions& options,
                     Workspace& ws, SequenceFit* fit, std::ostream& log) {
  const mjModel* m = model.mj.get();
  const Eigen::VectorXd initial = options.initial_qpos.size() == m->nq
                                      ? options.initial_qpos
                                      : Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(m->qpos0, m->nq));
  const bool from_rest = options.initial_qpos.size() != m->nq;
  const bool restart_every_frame = options.algorithm == Algorithm::FromInitialPose;
  FrameTargets targets;
  Eigen::VectorXd previous = initial;
  Eigen::VectorXd solved(m->nq);
  bool aligned = false;
  const std::vector<Eigen::VectorXd> starts = restart_every_frame ? frameStarts(model) : std::vector<Eigen::VectorXd>();
  const FrameSolve solveFrame = [&](Eigen::VectorXd* q) {
    Eigen::VectorXd out;
    const double loss = fitFrame(model, ws, targets, *q, options.frame, &out).loss;
    *q = out;
    return loss;
  };
  Progress progress(restart_every_frame ? "fit 1a" : "fit 1b", keypoints.frames, options.quiet, log);
  for (int f = 0; f < keypoints.frames; ++f) {
    observedTargets(model, keypoints, f, &targets);
    FrameReport& report = fit->frames[f];
    report.links = targets.local_count + targets.global_count;
    Eigen::VectorXd start = restart_every_frame ? initial : previous;
    // Starting from the rest pose, the root may face any way: turn it towards the keypoints
    // first, or the fit can settle in a local minimum facing the wrong way. 1a starts from
    // rest (and tries the others only where that fails, below); 1b's first frame tries several.
    if (from_rest && (restart_every_frame || !aligned) && !targets.empty()) {
      if (restart_every_frame || !options.multi_start) {
        alignRootOrientation(model, ws, keypoints, f, &start);
      } else {
        start = bestFirstFrameStart(model, ws, keypoints, f, solveFrame);
      }
      aligned = true;
    }
    report.fit = fitFrame(model, ws, targets, start, options.frame, &solved);
    // 1a's rest start can end in a wrong basin (an arm raised overhead stuck on the shoulder's
    // bounds), and with every frame started alike, all similar frames end there: where the fit
    // misses its keypoints (the frame's links or one limb's more than 1 deg off on average), the
    // frame is solved from the other starts too.
    if (restart_every_frame && from_rest && options.multi_start && !targets.empty() &&
        (report.fit.mean_angle > kStuckLimbAngle || someLimbOff(model, ws, targets))) {
      const Eigen::VectorXd rest_solution = solved;
      const std::vector<Eigen::VectorXd> others(starts.begin() + 1, starts.end());
      start = bestOfStarts(model, ws, keypoints, f, others, solveFrame, &rest_solution, report.fit.loss);
      const int evaluations = report.fit.evaluations;
      report.fit = fitFrame(model, ws, targets, start, options.frame, &solved);
      report.fit.evaluations += evaluations;
    }
    if (targets.empty()) fit->empty_frames.push_back(f);
    fit->qpos.row(f) = solved.transpose();
    previous = solved;
    progress.update(f + 1);
  }
  progress.finish();
}

// Algorithm 2_M: consecutive patches of M frames, each started from the frame-by-frame result and
// stitched to the previous patch's last frame and to the next frame's frame-by-frame pose.
void refineInPatches(const Model& model, const KeypointSequence& keypoints, const SequenceFitOptions& options,
                     Workspace& ws, SequenceFit* fit, std::ostream& log) {
  const int frames = keypoints.frames;
  std::vector<FrameTargets> targets;
  QposTrajectory solved;
  Eigen::VectorXd previous;
  Progress progress("fit 2_" + std::to_string(options.patch_frames), frames, options.quiet, log);
  for (int first = 0; first < frames; first += options.patch_frames) {
    const int count = std::min(options.patch_frames, frames - first);
    targets.resize(count);
    for (int k = 0; k < count; ++k) observedTargets(model, keypoints, first + k, &targets[k]);
    const QposTrajectory start = fit->qpos.middleRows(first, count);
    const Eigen::VectorXd next =
        first + count < frames ? Eigen::VectorXd(fit->qpos.row(first + count).transpose()) : Eigen::VectorXd();
    const PatchFitResult result = fitPatch(model, ws, targets, start, first > 0 ? &previous : nullptr,
                                           next.size() ? &next : nullptr, options.patch, &solved);
    for (int k = 0; k < count; ++k) {
      FrameReport& report = fit->frames[first + k];
      ws.qpos = solved.row(k).transpose();
      updateKinematics(model, ws);
      report.fit.mean_angle = meanLinkAngle(model, ws, targets[k]);
      report.fit.loss = linkDirectionLoss(model, ws, targets[k], options.frame.angle_smoothing, nullptr);
      report.fit.evaluations += result.evaluations / count;  // the patch's share
      report.fit.status = targets[k].empty() ? "empty" : result.status;
    }
    fit->qpos.middleRows(first, count) = solved;
    previous = solved.row(count - 1).transpose();
    progress.update(first + count);
  }
  progress.finish();
}

// The jitter cap of a fit: the options', or where they ask for the automatic one, the rule's.
double jitterCapFor(const SequenceFitOptions& options, const MotionStatistics& motion) {
  return options.jitter_cap == kAutomaticJitterCap ? automaticJitterCap(motion) : options.jitter_cap;
}

// kinefit's solver frame by frame, each frame from the previous result; then, for the sequence
// mode, the windowed temporal refinement.
void fitFast(const Model& model, const KeypointSequence& keypoints, const MotionStatistics& motion,
             const SequenceFitOptions& options, Workspace& ws, SequenceFit* fit, std::ostream& log) {
  const mjModel* m = model.mj.get();
  const FitColumns columns = fitColumns(model);
  FastScratch scratch(model, columns, std::max(options.fast.window, 2));
  const bool from_rest = options.initial_qpos.size() != m->nq;
  Eigen::VectorXd qpos = from_rest ? Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(m->qpos0, m->nq))
                                   : options.initial_qpos;
  FrameTargets targets;
  bool aligned = false, started = false;
  // The first fitted frame starts from no estimate of its own pose: no pull towards its start.
  // The frame solver's options for the frame and backward passes: in sequence mode they stop
  // within a small share of the keypoints' noise (FastFitOptions::frame_noise_stop_share).
  FastFitOptions frames_fast = options.fast;
  if (options.algorithm == Algorithm::FastSequence) {
    frames_fast.cost_tolerance = windowStopCost(motion, options.fast.cost_tolerance,
                                                options.fast.frame_noise_stop_share, options.fast.noise_stop_cap);
  }
  FastFitOptions cold = frames_fast;
  cold.start_pull = 0;
  std::vector<int> iterations(keypoints.frames, 0);
  LimbWatch watch(model);
  int first_fitted = -1;
  Progress progress("fit frames", keypoints.frames, options.quiet, log);
  for (int f = 0; f < keypoints.frames; ++f) {
    observedTargets(model, keypoints, f, &targets, frames_fast.bridges);
    if (from_rest && !aligned && !targets.empty()) {
      if (options.multi_start) {
        qpos = bestFirstFrameStart(model, ws, keypoints, f, [&](Eigen::VectorXd* q) {
          solveFrameFast(model, ws, targets, columns, cold, scratch, q);
          ws.qpos = *q;
          updateKinematics(model, ws);
          return linkDirectionLoss(model, ws, targets, 0, nullptr);
        });
      } else {
        alignRootOrientation(model, ws, keypoints, f, &qpos);
      }
      aligned = true;
    }
    const FastFrameResult result =
        solveFrameFast(model, ws, targets, columns, started ? frames_fast : cold, scratch, &qpos);
    started = started || !targets.empty();
    FrameReport& report = fit->frames[f];
    report.links = targets.local_count + targets.global_count;
    report.fit.evaluations = result.iterations;
    report.fit.status = targets.empty() ? "empty" : (result.converged ? "converged" : "max_iterations");
    if (targets.empty()) fit->empty_frames.push_back(f);
    fit->qpos.row(f) = qpos.transpose();
    if (first_fitted < 0 && !targets.empty()) first_fitted = f;
    if (options.restart_stuck_limbs &&
        recoverStuckLimbs(model, ws, keypoints, columns, options.fast, scratch, targets, f, first_fitted, &watch,
                          &fit->qpos) > 0) {
      qpos = fit->qpos.row(f).transpose();
      ++fit->limb_restarts;
    }
    progress.update(f + 1);
  }
  progress.finish();
  if (options.algorithm == Algorithm::FastSequence && static_cast<int>(fit->empty_frames.size()) < keypoints.frames) {
    // A backward pass: twist the opening frames could not see comes from the first frames that
    // show it, before the windows refine (SPEC.md, boundary case 2).
    Progress backward("fit backwards", keypoints.frames - 1, options.quiet, log);
    FastFitOptions backward_fast = frames_fast;
    backward_fast.tolerance = std::max(frames_fast.tolerance, options.fast.backward_tolerance);
    resolveBackwards(model, ws, keypoints, columns, backward_fast, scratch, watch, keypoints.frames - 1, 0, false,
                     &fit->qpos, &backward);
    backward.finish();
    // The automatic terms, each replaced by the options' value where that is set.
    TemporalTerms temporal = autoTemporalTerms(model, motion);
    if (options.fast.lambda >= 0) temporal.lambda = options.fast.lambda;
    if (options.fast.temporal_huber >= 0) {
      temporal.penalty = TemporalPenalty::Huber;
      temporal.threshold = temporal.acceleration_threshold = options.fast.temporal_huber;
    }
    if (options.fast.acceleration >= 0) {
      temporal.acceleration = options.fast.acceleration;
      temporal.acceleration_everywhere = false;  // a weight set by hand keeps its documented windows
    }
    fit->lambda = temporal.lambda;
    fit->temporal_threshold = temporal.threshold;
    fit->temporal_penalty = temporal.threshold > 0 ? penaltyName(temporal.penalty) : "quadratic";
    FastFitOptions windows = options.fast;
    windows.window_cost_tolerance = windowStopCost(motion, options.fast.window_cost_tolerance,
                                                   options.fast.noise_stop_share, options.fast.noise_stop_cap);
    const double cap = jitterCapFor(options, motion);
    if (cap > 0) {
      const JitterSearch search{cap, jitterFloor(options, keypoints), fit->scale, options.quiet, &log};
      fit->temporal_acceleration = refineWithJitterCap(model, ws, keypoints, columns, windows, temporal, search, scratch,
                                                       &fit->qpos, &iterations, &fit->jitter_cap);
    } else {
      Progress refine("fit sequence", keypoints.frames, options.quiet, log);
      const int with_acceleration = refineSequenceFast(model, ws, keypoints, columns, windows, temporal, scratch,
                                                       &fit->qpos, &iterations, &refine);
      refine.finish();
      fit->temporal_acceleration = with_acceleration > 0 ? temporal.acceleration : 0.0;
    }
    for (int f = 0; f < keypoints.frames; ++f) fit->frames[f].fit.evaluations += iterations[f];
  }
  // Report the paper's frame loss and mean link angle of the result.
  for (int f = 0; f < keypoints.frames; ++f) {
    observedTargets(model, keypoints, f, &targets);
    ws.qpos = fit->qpos.row(f).transpose();
    updateKinematics(model, ws);
    fit->frames[f].fit.loss = linkDirectionLoss(model, ws, targets, 0, nullptr);
    fit->frames[f].fit.mean_angle = meanLinkAngle(model, ws, targets);
  }
}

}  // namespace

double jitterFloor(const SequenceFitOptions& options, const KeypointSequence& keypoints) {
  if (options.jitter_floor >= 0) return options.jitter_floor;
  return CheckThresholds().jitter_floor / (keypoints.fps * keypoints.fps);
}

std::string algorithmName(const SequenceFitOptions& options) {
  return kinefit::algorithmName(options.algorithm, options.patch_frames);
}

SequenceFit fitSequence(const Model& model, const KeypointSequence& given, const SequenceFitOptions& options,
                        std::ostream& log) {
  const mjModel* m = model.mj.get();
  const auto started = std::chrono::steady_clock::now();
  SequenceFit fit;
  // kinefit's own modes fit without the tracks' single-frame spikes (spike_filter.hpp); the
  // paper's algorithms see the input as the paper's did.
  const bool own_solver = options.algorithm == Algorithm::FastFrames || options.algorithm == Algorithm::FastSequence;
  if (own_solver && options.drop_spikes) {
    fit.spikes = findSingleFrameSpikes(given, SpikeOptions(), model.layout.input_keypoints);
  }
  if (!fit.spikes.empty()) fit.despiked = withoutSpikes(model.layout, given, fit.spikes);
  const KeypointSequence& keypoints = fittedKeypoints(fit, given);
  if (keypoints.keypoints != static_cast<int>(model.layout.keypoints.size())) {
    throw Error(keypoints.source + ": has " + std::to_string(keypoints.keypoints) +
                " keypoints per frame, layout '" + model.layout.name + "' has " +
                std::to_string(model.layout.keypoints.size()));
  }
  if (options.algorithm == Algorithm::Patches && options.patch_frames < 2) {
    throw Error("algorithm 2_M needs a patch of M >= 2 frames, got " + std::to_string(options.patch_frames));
  }
  fit.qpos.resize(keypoints.frames, m->nq);
  fit.frames.resize(keypoints.frames);
  Workspace ws(model);
  fit.scale = options.scale > 0 ? options.scale : estimateKeypointScale(model, ws, keypoints);

  if (options.algorithm == Algorithm::FastFrames || options.algorithm == Algorithm::FastSequence) {
    // The keypoints' motion, noise and bone-length wobble set the weights of the fit's terms.
    const MotionStatistics motion = measureMotion(model, keypoints);
    SequenceFitOptions weighed = options;
    fit.length_spread = motion.length_spread;
    fit.length_spread_noise = motion.length_spread_noise;
    fit.keypoint_noise = motion.noise;
    if (options.bridges_under_noise && bridgesEveryFrame(motion)) {
      weighed.fast.bridges = BridgeUse::EveryFrame;
      fit.bridges_every_frame = true;
    }
    if (options.weigh_unsteady_links) weighed.fast.residual.unsteady_link_weight = unsteadyLinkWeight(motion);
    fit.unsteady_link_weight = weighed.fast.residual.unsteady_link_weight;
    if (options.weigh_links_by_length && weighed.fast.residual.local_link_weight.empty()) {
      setLinkLengthWeights(model, ws, motion.noise, &weighed.fast.residual);
    }
    if (options.joint_prior && weighed.fast.residual.prior_weight.size() == 0) {
      setJointPrior(model, motion.noise, &weighed.fast.residual);
    }
    fitFast(model, keypoints, motion, weighed, ws, &fit, log);
  } else {
    fitFrameByFrame(model, keypoints, options, ws, &fit, log);
  }
  if (static_cast<int>(fit.empty_frames.size()) == keypoints.frames) {
    throw Error(keypoints.source + ": no frame has enough keypoints to fit (every frame lacks the pairs of layout '" +
                model.layout.name + "' that make its link vectors)");
  }
  if (options.algorithm == Algorithm::Patches) {
    fit.lambda = options.patch.lambda;
    refineInPatches(model, keypoints, options, ws, &fit, log);
  }

  // Place the root where the keypoints are.
  placeRoots(model, ws, keypoints, fit.scale, &fit.qpos);
  fit.root_shift = options.root_shift.allFinite() ? options.root_shift
                                                  : keypointShift(model, ws, keypoints, fit.qpos, fit.scale);
  fit.qpos.middleCols<3>(model.root_qpos).rowwise() += fit.root_shift.transpose();
  fit.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return fit;
}

void remeasureFrames(const Model& model, const KeypointSequence& keypoints, SequenceFit* fit) {
  Workspace ws(model);
  FrameTargets targets;
  for (int f = 0; f < keypoints.frames; ++f) {
    if (fit->frames[f].fit.status == "empty") continue;
    observedTargets(model, keypoints, f, &targets);
    ws.qpos = fit->qpos.row(f).transpose();
    updateKinematics(model, ws);
    fit->frames[f].fit.loss = linkDirectionLoss(model, ws, targets, 0, nullptr);
    fit->frames[f].fit.mean_angle = meanLinkAngle(model, ws, targets);
  }
}

}  // namespace kinefit::internal

namespace kinefit {

std::string algorithmName(Algorithm algorithm, int patch_frames) {
  switch (algorithm) {
    case Algorithm::FromInitialPose: return "1a";
    case Algorithm::FromPreviousFrame: return "1b";
    case Algorithm::Patches: return "2_" + std::to_string(patch_frames);
    case Algorithm::FastFrames: return "frame";
    case Algorithm::FastSequence: return "sequence";
  }
  return "?";
}

}  // namespace kinefit
