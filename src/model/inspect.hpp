// A human-readable report of an MJCF model (bodies, joints with ranges, sites, sizes) and of how
// a keypoint layout maps onto it: `kinefit inspect`.
#pragma once

#include <mujoco/mujoco.h>

#include <string>

#include "model/layout.hpp"

namespace kinefit::internal {

// The model report; with layout non-null it ends with the layout check: per keypoint the site it
// maps to (or "not mapped"), per link its sites, and any names the model lacks.
std::string describeModel(const mjModel* m, const std::string& path, const Layout* layout);

}  // namespace kinefit::internal
