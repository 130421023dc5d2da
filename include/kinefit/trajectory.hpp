// A trajectory of configurations: frames x nq, row-major so that a frame's qpos is contiguous
// (MuJoCo reads it directly).
#pragma once

#include <Eigen/Core>

namespace kinefit {

using QposTrajectory = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

}  // namespace kinefit
