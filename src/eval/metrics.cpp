#include "eval/metrics.hpp"

#include <Eigen/Core>

#include "kinefit/error.hpp"
#include "model/so3.hpp"

namespace kinefit::internal {

std::vector<int> rotatingBodies(const Model& model) {
  const mjModel* m = model.mj.get();
  std::vector<int> bodies;
  for (int b = 1; b < m->nbody; ++b) {
    if (m->body_jntnum[b] > 0) bodies.push_back(b);
  }
  return bodies;
}

std::vector<double> meanBodyAngleErrors(const Model& model, const QposTrajectory& predicted,
                                        const QposTrajectory& truth, const std::vector<int>& bodies) {
  const mjModel* m = model.mj.get();
  if (predicted.rows() != truth.rows() || predicted.cols() != m->nq || truth.cols() != m->nq) {
    throw Error("metrics: predicted (" + std::to_string(predicted.rows()) + " x " + std::to_string(predicted.cols()) +
                ") and truth (" + std::to_string(truth.rows()) + " x " + std::to_string(truth.cols()) +
                ") must both be frames x nq = " + std::to_string(m->nq));
  }
  mjData* dp = mj_makeData(m);
  mjData* dt = mj_makeData(m);
  std::vector<double> sums(bodies.size(), 0.0);
  for (Eigen::Index f = 0; f < truth.rows(); ++f) {
    mju_copy(dp->qpos, predicted.row(f).data(), m->nq);
    mju_copy(dt->qpos, truth.row(f).data(), m->nq);
    mj_kinematics(m, dp);
    mj_kinematics(m, dt);
    for (size_t i = 0; i < bodies.size(); ++i) {
      // xmat is row-major 3x3.
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> rp(dp->xmat + 9 * bodies[i]);
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> rt(dt->xmat + 9 * bodies[i]);
      sums[i] += rotationAngle(rp, rt);
    }
  }
  mj_deleteData(dp);
  mj_deleteData(dt);
  for (double& s : sums) s /= std::max<Eigen::Index>(truth.rows(), 1);
  return sums;
}

double mpjas(const Model& model, const QposTrajectory& predicted, const QposTrajectory& truth,
             const std::vector<int>& bodies) {
  const std::vector<double> errors = meanBodyAngleErrors(model, predicted, truth, bodies);
  double sum = 0;
  for (double e : errors) sum += e;
  return errors.empty() ? 0 : sum / errors.size();
}

}  // namespace kinefit::internal
