#include "block_tridiagonal.hpp"

namespace kinefit {

BlockTridiagonal::BlockTridiagonal(int max_frames, int n)
    : diagonal(max_frames, Eigen::MatrixXd::Zero(n, n)),
      coupling(max_frames, Eigen::VectorXd::Zero(n)),
      rhs(max_frames, Eigen::VectorXd::Zero(n)),
      solution(max_frames, Eigen::VectorXd::Zero(n)),
      factor_(max_frames, Eigen::LLT<Eigen::MatrixXd>(n)),
      inverse_(Eigen::MatrixXd::Zero(n, n)),
      identity_(Eigen::MatrixXd::Identity(n, n)) {}

bool BlockTridiagonal::solve(int frames) {
  // Forward elimination: S_f = A_f - C S_{f-1}^-1 C, y_f = b_f - C S_{f-1}^-1 y_{f-1} with C the
  // diagonal coupling of frames f-1 and f.
  for (int f = 0; f < frames; ++f) {
    if (f > 0) {
      const Eigen::VectorXd& c = coupling[f - 1];
      inverse_ = factor_[f - 1].solve(identity_);
      diagonal[f].noalias() -= c.asDiagonal() * inverse_ * c.asDiagonal();
      rhs[f].noalias() -= c.asDiagonal() * (inverse_ * rhs[f - 1]);
    }
    factor_[f].compute(diagonal[f]);
    if (factor_[f].info() != Eigen::Success) return false;
  }
  // Back substitution: x_f = S_f^-1 (y_f - C_f x_{f+1}).
  for (int f = frames - 1; f >= 0; --f) {
    if (f == frames - 1) {
      solution[f] = factor_[f].solve(rhs[f]);
    } else {
      solution[f] = factor_[f].solve(rhs[f] - coupling[f].cwiseProduct(solution[f + 1]));
    }
  }
  return true;
}

}  // namespace kinefit
