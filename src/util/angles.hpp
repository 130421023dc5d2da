// Degrees for what kinefit reports and reads in them (joint-angle curves, .mot files, checks);
// everything it computes is in radians.
#pragma once

#include <cmath>

namespace kinefit::internal {

constexpr double kDegreesPerRadian = 180 / M_PI;

constexpr double degrees(double rad) { return rad * kDegreesPerRadian; }
constexpr double radians(double deg) { return deg / kDegreesPerRadian; }

}  // namespace kinefit::internal
