// The temporal terms of a sequence fit, between the rule that sets them from the keypoints
// (motion_statistics.hpp) and the solver that uses them (fast_fit.hpp).
#pragma once

namespace kinefit::internal {

// Per variable and pair of neighbouring frames, lambda/2 rho_h(change), and per variable and
// three consecutive frames, acceleration/2 rho_h(second difference), rho_h Huber's function
// (quadratic up to h, linear beyond; h = 0: quadratic everywhere). The first term carries what
// a frame cannot see (an extended limb's twist) over from its neighbours; the second lets it
// keep moving at the speed they show instead of stopping dead.
struct TemporalTerms {
  double lambda = 0;              // per squared radian
  double huber = 0;               // [rad]
  double acceleration = 0;        // per squared radian (per squared frame)
  double acceleration_huber = 0;  // [rad]
};

}  // namespace kinefit::internal
