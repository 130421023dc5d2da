#include "solve/limb_restart.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "model/observable_joints.hpp"

namespace kinefit::internal {

std::vector<Limb> findLimbs(const Model& model) {
  const mjModel* m = model.mj.get();
  std::vector<Limb> limbs;
  std::vector<int> limb_of_body(m->nbody, -1);
  for (const ScalarJoint& sj : model.scalar_joints) {
    if (!sj.bend) continue;
    const int top = m->body_parentid[m->jnt_bodyid[sj.joint]];
    if (top <= 0 || limb_of_body[top] >= 0) continue;
    limb_of_body[top] = static_cast<int>(limbs.size());
    Limb limb;
    limb.name = mj_id2name(m, mjOBJ_BODY, top) ? mj_id2name(m, mjOBJ_BODY, top) : "body" + std::to_string(top);
    limbs.push_back(limb);
  }
  // Parents come before their children in MuJoCo's body order.
  for (int b = 1; b < m->nbody; ++b) {
    if (limb_of_body[b] < 0) limb_of_body[b] = limb_of_body[m->body_parentid[b]];
  }
  for (int j : model.observable_joints) {
    const int limb = limb_of_body[m->jnt_bodyid[model.scalar_joints[j].joint]];
    if (limb >= 0) limbs[limb].joints.push_back(j);
  }
  for (size_t l = 0; l < model.local_links.size(); ++l) {
    const int limb = limb_of_body[m->site_bodyid[model.local_links[l].site_to]];
    if (limb >= 0) limbs[limb].links.push_back(static_cast<int>(l));
  }
  return limbs;
}

double limbLinkAngle(const Workspace& ws, const Model& model, const FrameTargets& targets, const Limb& limb) {
  double sum = 0;
  int count = 0;
  Eigen::Vector3d unit;
  double length = 0;
  for (int l : limb.links) {
    if (!targets.local_present[l] || !modelLinkVector(ws, model.local_links[l], &unit, &length)) continue;
    sum += std::acos(std::clamp(unit.dot(targets.local[l]), -1.0, 1.0));
    ++count;
  }
  return count ? sum / count : 0.0;
}

bool restartLimb(const Model& model, Workspace& ws, const FrameTargets& targets, const FitColumns& columns,
                 const FastFitOptions& options, FastScratch& scratch, const Limb& limb, uint64_t seed,
                 Eigen::VectorXd* qpos) {
  // Eight draws: enough to reach the right side of every limit of a shoulder or hip (three
  // Cardan hinges each); more only cost time, as this runs on every frame where a limb looks
  // stuck.
  constexpr int kStarts = 8;
  const double current = frameDataCost(model, ws, targets, columns, options, scratch, qpos->data());
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::VectorXd best = *qpos, trial;
  double best_cost = current;
  for (int k = 0; k < kStarts; ++k) {
    trial = *qpos;
    for (int j : limb.joints) {
      const ScalarJoint& sj = model.scalar_joints[j];
      if (!std::isfinite(sj.lower) || !std::isfinite(sj.upper)) continue;
      const double mid = 0.5 * (sj.lower + sj.upper), half = 0.5 * (sj.upper - sj.lower);
      trial[sj.qpos] = mid + 0.8 * half * unit(rng);
    }
    const FastFrameResult result = solveFrameFast(model, ws, targets, columns, options, scratch, &trial);
    if (result.data_cost < best_cost) {
      best_cost = result.data_cost;
      best = trial;
    }
  }
  // Clearly better, and by more than the rounding of a fit that already matches.
  if (!(best_cost < 0.5 * current && current - best_cost > 1e-10)) return false;
  *qpos = best;
  return true;
}

LimbWatch::LimbWatch(const Model& model) : limbs(findLimbs(model)), previous(limbs.size(), -1.0) {
  for (const ScalarJoint& sj : model.scalar_joints) {
    if (sj.bend) bend_qpos.push_back(sj.qpos);
  }
}

void resolveBackwards(const Model& model, Workspace& ws, const KeypointSequence& keypoints, const FitColumns& columns,
                      const FastFitOptions& options, FastScratch& scratch, const LimbWatch& watch, int f, int first,
                      bool stop_when_agreeing, QposTrajectory* qpos, Progress* progress) {
  FrameTargets targets;
  Eigen::VectorXd solved, old;
  for (int g = f - 1; g >= first; --g) {
    if (progress) progress->update(f - g);
    observedTargets(model, keypoints, g, &targets, options.bridges);
    if (targets.empty()) {
      if (stop_when_agreeing) break;
      continue;
    }
    old = qpos->row(g).transpose();
    // Start from the next frame with this frame's own bend: the keypoints see the bend, so it
    // was right, and from there the solve has nothing to change. Started with the next frame's
    // bend instead, straightening an elbow would swing the shoulder round by a radian and more
    // (nothing but a pull of 3e-6 prefers one twist of an extended arm over another).
    solved = qpos->row(g + 1).transpose();
    for (int address : watch.bend_qpos) solved[address] = old[address];
    const double old_cost = frameDataCost(model, ws, targets, columns, options, scratch, old.data());
    const double new_cost = solveFrameFast(model, ws, targets, columns, options, scratch, &solved).data_cost;
    // An extended limb's twist costs nothing either way; "as well" allows for where two solves
    // of the same minimum stop, not for a worse basin.
    if (!(new_cost <= old_cost * 1.05 + 1e-10)) {
      if (stop_when_agreeing) break;
      continue;
    }
    qpos->row(g) = solved.transpose();
    double change = 0;
    for (const ScalarJoint& sj : model.scalar_joints) change = std::max(change, std::abs(solved[sj.qpos] - old[sj.qpos]));
    if (stop_when_agreeing && change < 1e-4) break;  // the two passes agree from here on
  }
}

int recoverStuckLimbs(const Model& model, Workspace& ws, const KeypointSequence& keypoints,
                      const FitColumns& columns, const FastFitOptions& options, FastScratch& scratch,
                      const FrameTargets& targets, int f, int first, LimbWatch* watch, QposTrajectory* qpos) {
  if (watch->limbs.empty() || targets.empty()) return 0;
  Eigen::VectorXd pose = qpos->row(f).transpose();
  ws.qpos = pose;
  updateSitePositions(model, ws);
  int restarted = 0;
  bool tried = false;
  for (size_t l = 0; l < watch->limbs.size(); ++l) {
    const Limb& limb = watch->limbs[l];
    const double angle = limbLinkAngle(ws, model, targets, limb);
    const double previous = watch->previous[l];
    watch->previous[l] = angle;
    if (previous < 0 || angle <= kStuckLimbAngle || angle <= kStuckLimbGrowth * previous) continue;
    if (restartLimb(model, ws, targets, columns, options, scratch, limb, 1000003ULL * f + l, &pose)) ++restarted;
    tried = true;
    ws.qpos = pose;
    updateSitePositions(model, ws);  // restartLimb leaves ws at its last trial
  }
  // A restart moves limbs already measured: measure them all again at the pose kept.
  if (tried) {
    for (size_t l = 0; l < watch->limbs.size(); ++l) watch->previous[l] = limbLinkAngle(ws, model, targets, watch->limbs[l]);
  }
  if (restarted == 0) return 0;
  qpos->row(f) = pose.transpose();
  resolveBackwards(model, ws, keypoints, columns, options, scratch, *watch, f, first, true, qpos);
  return restarted;
}

}  // namespace kinefit::internal
