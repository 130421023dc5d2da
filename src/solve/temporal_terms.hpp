// The temporal terms of a sequence fit, between the rule that sets them from the keypoints
// (motion_statistics.hpp) and the solver that uses them (fast_fit.hpp).
#pragma once

namespace kinefit::internal {

// How a change beyond the threshold h counts: Huber's rho grows linearly there (2 h |d| - h^2);
// Cauchy's, h^2 log(1 + d^2 / h^2), only logarithmically, so that a jump's cost stops growing
// with its size (a heavy-tailed prior: motion is smooth, except where it jumps). Both are d^2
// for |d| << h.
enum class TemporalPenalty { Huber, Cauchy };

// Per variable and pair of neighbouring frames, lambda/2 rho_h(change), and per variable and
// three consecutive frames, acceleration/2 rho_h(second difference) (h = 0: quadratic
// everywhere). The first term carries what a frame cannot see (an extended limb's twist) over
// from its neighbours; the second lets it keep moving at the speed they show instead of
// stopping dead.
struct TemporalTerms {
  double lambda = 0;                  // per squared radian
  double threshold = 0;               // [rad]
  double acceleration = 0;            // per squared radian (per squared frame)
  double acceleration_threshold = 0;  // [rad]
  TemporalPenalty penalty = TemporalPenalty::Huber;
  // The acceleration term in every window, solved exactly, instead of only where a limb is
  // straight: under noise it is the prior that averages the noise out, not only what carries a
  // straight limb's unseen twist.
  bool acceleration_everywhere = false;
};

// "huber" or "cauchy".
inline const char* penaltyName(TemporalPenalty penalty) {
  return penalty == TemporalPenalty::Cauchy ? "cauchy" : "huber";
}

}  // namespace kinefit::internal
