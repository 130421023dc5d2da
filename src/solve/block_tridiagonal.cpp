#include "solve/block_tridiagonal.hpp"

#include <cmath>

namespace kinefit::internal {

bool choleskyInPlace(Eigen::MatrixXd* a) {
  Eigen::MatrixXd& m = *a;
  const Eigen::Index n = m.rows();
  // Right-looking, column by column: every update is a contiguous column operation.
  for (Eigen::Index j = 0; j < n; ++j) {
    const double pivot = m(j, j);
    if (!(pivot > 0) || !std::isfinite(pivot)) return false;
    const double l = std::sqrt(pivot);
    m(j, j) = l;
    const Eigen::Index below = n - j - 1;
    m.col(j).tail(below) /= l;
    for (Eigen::Index k = j + 1; k < n; ++k) m.col(k).tail(n - k) -= m.col(j).tail(n - k) * m(k, j);
  }
  return true;
}

void choleskySolveInPlace(const Eigen::MatrixXd& l, Eigen::VectorXd* x) {
  l.triangularView<Eigen::Lower>().solveInPlace(*x);
  l.triangularView<Eigen::Lower>().transpose().solveInPlace(*x);
}

bool treeFactorInPlace(const std::vector<int>& parent, Eigen::MatrixXd* a) {
  Eigen::MatrixXd& m = *a;
  for (int k = static_cast<int>(m.rows()) - 1; k >= 0; --k) {
    const double pivot = m(k, k);
    if (!(pivot > 0) || !std::isfinite(pivot)) return false;
    // Eliminate k from its ancestors: m(i, j) -= m(k, i) m(k, j) / pivot for ancestors j of i,
    // then m(k, i) becomes L(k, i). Ancestors further up still hold their unscaled value.
    for (int i = parent[k]; i >= 0; i = parent[i]) {
      const double l = m(k, i) / pivot;
      for (int j = i; j >= 0; j = parent[j]) m(i, j) -= l * m(k, j);
      m(k, i) = l;
    }
  }
  return true;
}

void treeSolveInPlace(const std::vector<int>& parent, const Eigen::MatrixXd& factor, Eigen::VectorXd* x) {
  Eigen::VectorXd& v = *x;
  const int n = static_cast<int>(v.size());
  for (int k = n - 1; k >= 0; --k) {  // L^-T: a descendant is final before its ancestors
    for (int i = parent[k]; i >= 0; i = parent[i]) v[i] -= factor(k, i) * v[k];
  }
  for (int k = 0; k < n; ++k) v[k] /= factor(k, k);
  for (int k = 0; k < n; ++k) {  // L^-1: ancestors are final before their descendants
    for (int i = parent[k]; i >= 0; i = parent[i]) v[k] -= factor(k, i) * v[i];
  }
}

BlockTridiagonal::BlockTridiagonal(int max_frames, int n)
    : diagonal(max_frames, Eigen::MatrixXd::Zero(n, n)),
      coupling(max_frames, Eigen::VectorXd::Zero(n)),
      rhs(max_frames, Eigen::VectorXd::Zero(n)),
      solution(max_frames, Eigen::VectorXd::Zero(n)),
      scaled_(Eigen::MatrixXd::Zero(n, n)),
      temp_(Eigen::VectorXd::Zero(n)) {}

namespace {

// X = L^-1 diag(c), which is lower triangular: forward substitution column by column. Only the
// lower triangle of x is written (and read by subtractGramLower).
void solveLowerDiagonal(const Eigen::MatrixXd& l, const Eigen::VectorXd& c, Eigen::MatrixXd* x) {
  const Eigen::Index n = l.rows();
  for (Eigen::Index j = 0; j < n; ++j) {
    auto column = x->col(j);
    column.tail(n - j).setZero();
    if (c[j] == 0) continue;
    column[j] = c[j];
    for (Eigen::Index k = j; k < n; ++k) {
      column[k] /= l(k, k);
      column.tail(n - k - 1) -= l.col(k).tail(n - k - 1) * column[k];
    }
  }
}

// Lower triangle of s -= X^T X for a lower triangular X.
void subtractGramLower(const Eigen::MatrixXd& x, Eigen::MatrixXd* s) {
  const Eigen::Index n = x.rows();
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = j; i < n; ++i) (*s)(i, j) -= x.col(i).tail(n - i).dot(x.col(j).tail(n - i));
  }
}

}  // namespace

bool BlockTridiagonal::factor(int frames) {
  // Forward elimination: S_f = A_f - C S_{f-1}^-1 C with C the diagonal coupling of frames f-1
  // and f. With S_{f-1} = L L^T, C S^-1 C = X^T X for the lower triangular X = L^-1 C: one
  // forward substitution instead of an inverse. Each S_f is factorised in place.
  for (int f = 0; f < frames; ++f) {
    if (f > 0) {
      solveLowerDiagonal(diagonal[f - 1], coupling[f - 1], &scaled_);
      subtractGramLower(scaled_, &diagonal[f]);
    }
    if (!choleskyInPlace(&diagonal[f])) return false;
  }
  return true;
}

void BlockTridiagonal::substitute(int frames, const std::vector<Eigen::VectorXd>& b,
                                  std::vector<Eigen::VectorXd>* x) {
  std::vector<Eigen::VectorXd>& y = *x;
  // Forward: y_f = b_f - C S_{f-1}^-1 y_{f-1}; back: x_f = S_f^-1 (y_f - C_f x_{f+1}).
  for (int f = 0; f < frames; ++f) {
    y[f] = b[f];
    if (f == 0) continue;
    temp_ = y[f - 1];
    choleskySolveInPlace(diagonal[f - 1], &temp_);
    y[f] -= coupling[f - 1].cwiseProduct(temp_);
  }
  for (int f = frames - 1; f >= 0; --f) {
    if (f < frames - 1) y[f] -= coupling[f].cwiseProduct(y[f + 1]);
    choleskySolveInPlace(diagonal[f], &y[f]);
  }
}

bool BlockTridiagonal::solve(int frames) {
  if (!factor(frames)) return false;
  substitute(frames, rhs, &solution);
  return true;
}

}  // namespace kinefit::internal
