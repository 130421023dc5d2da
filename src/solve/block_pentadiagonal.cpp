#include "solve/block_pentadiagonal.hpp"

#include <Eigen/Cholesky>
#include <cmath>

namespace kinefit::internal {

BlockPentadiagonal::BlockPentadiagonal(int max_frames, int n)
    : diagonal(max_frames, Eigen::MatrixXd::Zero(n, n)),
      near(max_frames, Eigen::VectorXd::Zero(n)),
      far(max_frames, Eigen::VectorXd::Zero(n)),
      rhs(max_frames, Eigen::VectorXd::Zero(n)),
      solution(max_frames, Eigen::VectorXd::Zero(n)),
      majorant_(max_frames, n),
      residual_(max_frames, Eigen::VectorXd::Zero(n)),
      preconditioned_(max_frames, Eigen::VectorXd::Zero(n)),
      direction_(max_frames, Eigen::VectorXd::Zero(n)),
      product_(max_frames, Eigen::VectorXd::Zero(n)) {}

void BlockPentadiagonal::multiply(int frames, const std::vector<Eigen::VectorXd>& x,
                                  std::vector<Eigen::VectorXd>* y) const {
  for (int f = 0; f < frames; ++f) {
    Eigen::VectorXd& out = (*y)[f];
    out.noalias() = diagonal[f] * x[f];
    if (f >= 1) out += near[f - 1].cwiseProduct(x[f - 1]);
    if (f + 1 < frames) out += near[f].cwiseProduct(x[f + 1]);
    if (f >= 2) out += far[f - 2].cwiseProduct(x[f - 2]);
    if (f + 2 < frames) out += far[f].cwiseProduct(x[f + 2]);
  }
}

int BlockPentadiagonal::solve(int frames, int max_iterations, double tolerance) {
  bool has_far = false;
  for (int f = 0; f + 2 < frames && !has_far; ++f) has_far = far[f].any();
  for (int f = 0; f < frames; ++f) {
    majorant_.diagonal[f] = diagonal[f];
    majorant_.coupling[f] = near[f];
    if (!has_far) continue;
    if (f >= 2) majorant_.diagonal[f].diagonal() += far[f - 2];
    if (f + 2 < frames) majorant_.diagonal[f].diagonal() += far[f];
  }
  if (!majorant_.factor(frames)) return -1;
  majorant_.substitute(frames, rhs, &solution);
  if (!has_far) return 0;
  // Conjugate gradients from the majorant's solution.
  multiply(frames, solution, &product_);
  for (int f = 0; f < frames; ++f) residual_[f] = rhs[f] - product_[f];
  majorant_.substitute(frames, residual_, &preconditioned_);
  double rz = 0;
  for (int f = 0; f < frames; ++f) {
    direction_[f] = preconditioned_[f];
    rz += residual_[f].dot(preconditioned_[f]);
  }
  const double stop = tolerance * tolerance * rz;
  int iterations = 0;
  while (iterations < max_iterations && rz > stop && rz > 0) {
    ++iterations;
    multiply(frames, direction_, &product_);
    double curvature = 0;
    for (int f = 0; f < frames; ++f) curvature += direction_[f].dot(product_[f]);
    if (!(curvature > 0)) break;
    const double alpha = rz / curvature;
    for (int f = 0; f < frames; ++f) {
      solution[f] += alpha * direction_[f];
      residual_[f] -= alpha * product_[f];
    }
    majorant_.substitute(frames, residual_, &preconditioned_);
    double next = 0;
    for (int f = 0; f < frames; ++f) next += residual_[f].dot(preconditioned_[f]);
    const double beta = next / rz;
    rz = next;
    for (int f = 0; f < frames; ++f) direction_[f] = preconditioned_[f] + beta * direction_[f];
  }
  return iterations;
}

int BlockPentadiagonal::solveExactly(int frames) {
  if (pivot_.size() < static_cast<size_t>(frames)) {
    const Eigen::Index n = diagonal[0].rows();
    pivot_.assign(diagonal.size(), Eigen::MatrixXd::Zero(n, n));
    below1_ = below2_ = pivot_;
  }
  // A = L L^T with L's blocks L(f, f) = pivot_[f], L(f+1, f) = below1_[f], L(f+2, f) = below2_[f].
  for (int f = 0; f < frames; ++f) {
    Eigen::MatrixXd& pivot = pivot_[f];
    pivot = diagonal[f];
    if (f >= 1) pivot.selfadjointView<Eigen::Lower>().rankUpdate(below1_[f - 1], -1.0);
    if (f >= 2) pivot.selfadjointView<Eigen::Lower>().rankUpdate(below2_[f - 2], -1.0);
    if (!choleskyInPlace(&pivot)) return -1;
    const auto upper = pivot.triangularView<Eigen::Lower>().transpose();
    if (f + 1 < frames) {
      // L(f+1, f) L(f, f)^T = A(f+1, f) - L(f+1, f-1) L(f, f-1)^T.
      Eigen::MatrixXd& below = below1_[f];
      if (f >= 1) {
        below.noalias() = -below2_[f - 1] * below1_[f - 1].transpose();
      } else {
        below.setZero();
      }
      below.diagonal() += near[f];
      upper.solveInPlace<Eigen::OnTheRight>(below);
    }
    if (f + 2 < frames) {
      Eigen::MatrixXd& below = below2_[f];
      below.setZero();
      below.diagonal() = far[f];
      upper.solveInPlace<Eigen::OnTheRight>(below);
    }
  }
  for (int f = 0; f < frames; ++f) {
    Eigen::VectorXd& y = solution[f];
    y = rhs[f];
    if (f >= 1) y.noalias() -= below1_[f - 1] * solution[f - 1];
    if (f >= 2) y.noalias() -= below2_[f - 2] * solution[f - 2];
    pivot_[f].triangularView<Eigen::Lower>().solveInPlace(y);
  }
  for (int f = frames - 1; f >= 0; --f) {
    Eigen::VectorXd& x = solution[f];
    if (f + 1 < frames) x.noalias() -= below1_[f].transpose() * solution[f + 1];
    if (f + 2 < frames) x.noalias() -= below2_[f].transpose() * solution[f + 2];
    pivot_[f].triangularView<Eigen::Lower>().transpose().solveInPlace(x);
  }
  return 0;
}

}  // namespace kinefit::internal
