#include "solve/multi_start.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "solve/limb_restart.hpp"
#include "solve/root_alignment.hpp"

namespace kinefit::internal {

namespace {

// How much lower a later start's loss must be to replace an earlier one: on exact keypoints a
// wrong basin costs far more than 1e-4; on noisy ones every fit keeps a loss of the noise's
// size, and twin solutions (a shoulder near gimbal lock trading flexion for rotation) differ by
// a few percent of it either way, so those stay with the start nearest rest (body25b on the
// humanoid, 1 cm of noise, seed 3: 1.9% lower from the sixth start, the shoulder at two of its
// limits; docs/decisions/2026-12-24-first-frame-near-ties.md).
constexpr double kClearlyBetter = 1e-4;
constexpr double kNearTie = 0.03;

}  // namespace

std::vector<Eigen::VectorXd> frameStarts(const Model& model) {
  const mjModel* m = model.mj.get();
  std::vector<Eigen::VectorXd> starts;
  starts.emplace_back(Eigen::Map<const Eigen::VectorXd>(m->qpos0, m->nq));
  for (int k = 0; k < m->nkey; ++k) starts.emplace_back(Eigen::Map<const Eigen::VectorXd>(m->key_qpos + k * m->nq, m->nq));
  std::vector<char> in_limb(model.scalar_joints.size(), 0);
  for (const Limb& limb : findLimbs(model)) {
    for (int j : limb.joints) in_limb[j] = 1;
  }
  std::mt19937_64 rng(20221);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < 6; ++k) {
    Eigen::VectorXd q = starts.front();
    for (size_t j = 0; j < model.scalar_joints.size(); ++j) {
      const ScalarJoint& sj = model.scalar_joints[j];
      if (!in_limb[j] || !std::isfinite(sj.lower) || !std::isfinite(sj.upper)) continue;
      const double mid = 0.5 * (sj.lower + sj.upper), half = 0.5 * (sj.upper - sj.lower);
      q[sj.qpos] = mid + 0.6 * half * (2 * unit(rng) - 1);
    }
    starts.push_back(q);
  }
  return starts;
}

Eigen::VectorXd bestOfStarts(const Model& model, Workspace& ws, const KeypointSequence& keypoints, int frame,
                             const std::vector<Eigen::VectorXd>& starts, const FrameSolve& solve,
                             const Eigen::VectorXd* incumbent, double incumbent_loss) {
  Eigen::VectorXd best, start;
  double best_loss = std::numeric_limits<double>::infinity();
  if (incumbent) {
    best = *incumbent;
    best_loss = incumbent_loss;
  }
  for (const Eigen::VectorXd& given : starts) {
    start = given;
    for (const ScalarJoint& sj : model.scalar_joints) start[sj.qpos] = std::clamp(start[sj.qpos], sj.lower, sj.upper);
    alignRootOrientation(model, ws, keypoints, frame, &start);
    const double loss = solve(&start);
    const double margin = std::isfinite(best_loss) ? std::max(kClearlyBetter, kNearTie * best_loss) : 0.0;
    if (loss < best_loss - margin) {
      best_loss = loss;
      best = start;
    }
  }
  return best;
}

bool someLimbOff(const Model& model, const Workspace& ws, const FrameTargets& targets) {
  for (const Limb& limb : findLimbs(model)) {
    if (limbLinkAngle(ws, model, targets, limb) > kStuckLimbAngle) return true;
  }
  return false;
}

}  // namespace kinefit::internal
