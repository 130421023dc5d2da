#include "solve/smoothing.hpp"

#include <Eigen/Geometry>
#include <Eigen/QR>
#include <algorithm>
#include <limits>
#include <vector>

#include "kinefit/error.hpp"
#include "model/so3.hpp"

namespace kinefit::internal {
namespace {

void checkWindow(int window, int order) {
  if (order < 0) throw Error("Savitzky-Golay: the polynomial order must be >= 0, got " + std::to_string(order));
  if (window < 1 || window % 2 == 0) {
    throw Error("Savitzky-Golay: the window must be an odd number of frames, got " + std::to_string(window));
  }
  if (window <= order) {
    throw Error("Savitzky-Golay: the window (" + std::to_string(window) + " frames) must be larger than the order (" +
                std::to_string(order) + ")");
  }
}

void checkLength(int window, Eigen::Index frames) {
  if (window > frames) {
    throw Error("Savitzky-Golay: the window of " + std::to_string(window) + " frames is longer than the sequence of " +
                std::to_string(frames) + " frames; use a window of at most " +
                std::to_string(frames % 2 ? frames : frames - 1));
  }
}

// First frame of the window used for frame f: centred inside, pinned to the ends near them.
int windowStart(int f, int window, int frames) { return std::clamp(f - window / 2, 0, frames - window); }

}  // namespace

Eigen::MatrixXd savitzkyGolayWeights(int window, int order) {
  checkWindow(window, order);
  const int half = window / 2;
  // Abscissae scaled into [-1, 1] and an orthonormal basis from QR keep the projection accurate
  // for long windows, where the normal equations of a raw Vandermonde matrix are ill-conditioned.
  Eigen::MatrixXd vandermonde(window, order + 1);
  for (int i = 0; i < window; ++i) {
    const double x = half > 0 ? double(i - half) / half : 0.0;
    double power = 1;
    for (int k = 0; k <= order; ++k, power *= x) vandermonde(i, k) = power;
  }
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(vandermonde);
  const Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(window, order + 1);
  return q * q.transpose();
}

Eigen::VectorXd savitzkyGolaySeries(const Eigen::VectorXd& series, int window, int order) {
  const Eigen::MatrixXd weights = savitzkyGolayWeights(window, order);
  checkLength(window, series.size());
  const int frames = static_cast<int>(series.size());
  Eigen::VectorXd out(frames);
  for (int f = 0; f < frames; ++f) {
    const int start = windowStart(f, window, frames);
    out[f] = weights.row(f - start).dot(series.segment(start, window));
  }
  return out;
}

QposTrajectory savitzkyGolay(const Model& model, const QposTrajectory& qpos, int window, int order) {
  const mjModel* m = model.mj.get();
  if (qpos.cols() != m->nq) {
    throw Error("Savitzky-Golay: the trajectory has " + std::to_string(qpos.cols()) + " columns, model '" + model.name +
                "' has nq = " + std::to_string(m->nq));
  }
  const Eigen::MatrixXd weights = savitzkyGolayWeights(window, order);
  checkLength(window, qpos.rows());
  QposTrajectory out = qpos;
  if (window == 1) return out;  // bit for bit: renormalising the quaternions would round them
  const int frames = static_cast<int>(qpos.rows());

  auto smoothColumn = [&](int column, double lower, double upper) {
    const Eigen::VectorXd smoothed = savitzkyGolaySeries(qpos.col(column), window, order);
    for (int f = 0; f < frames; ++f) out(f, column) = std::clamp(smoothed[f], lower, upper);
  };
  const double inf = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) smoothColumn(model.root_qpos + k, -inf, inf);
  for (const ScalarJoint& sj : model.scalar_joints) smoothColumn(sj.qpos, sj.lower, sj.upper);

  std::vector<Eigen::Quaterniond> rotation(frames);
  for (int f = 0; f < frames; ++f) rotation[f] = quaternionFromWxyz(qpos.row(f).data() + model.root_qpos + 3).normalized();
  Eigen::Quaterniond previous;
  for (int f = 0; f < frames; ++f) {
    const int start = windowStart(f, window, frames);
    const Eigen::Quaterniond centre_inverse = rotation[f].conjugate();
    Eigen::Vector3d tangent = Eigen::Vector3d::Zero();
    for (int j = 0; j < window; ++j) {
      tangent += weights(f - start, j) * logQuaternion(centre_inverse * rotation[start + j]);
    }
    Eigen::Quaterniond smoothed = (rotation[f] * expQuaternion(tangent)).normalized();
    const Eigen::Quaterniond& reference = f == 0 ? rotation[0] : previous;
    if (smoothed.coeffs().dot(reference.coeffs()) < 0) smoothed.coeffs() = -smoothed.coeffs();
    previous = smoothed;
    quaternionToWxyz(smoothed, out.row(f).data() + model.root_qpos + 3);
  }
  return out;
}

}  // namespace kinefit::internal
