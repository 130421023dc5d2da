// The window solver with acceleration terms: conjugate gradients preconditioned by the
// block-tridiagonal majorant, against a dense solve.
#include <Eigen/Dense>
#include <algorithm>
#include <random>

#include "solve/block_pentadiagonal.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

struct Built {
  Eigen::MatrixXd dense;
  Eigen::VectorXd rhs;
};

// A system as a window makes it: a data block per frame whose weight is `seen` (0: a frame that
// sees nothing along these variables, an extended limb's twist), first differences of weight
// lambda and second differences of weight mu per variable.
Built build(BlockPentadiagonal* system, int frames, int n, double lambda, double mu, const std::vector<double>& seen) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  Built b{Eigen::MatrixXd::Zero(frames * n, frames * n), Eigen::VectorXd(frames * n)};
  for (int f = 0; f < frames; ++f) {
    Eigen::MatrixXd m(n, n);
    for (int i = 0; i < n * n; ++i) m.data()[i] = normal(rng);
    b.dense.block(f * n, f * n, n, n) = seen[f] * m * m.transpose() + 1e-9 * Eigen::MatrixXd::Identity(n, n);
    for (int i = 0; i < n; ++i) b.rhs[f * n + i] = normal(rng);
  }
  auto add = [&](int a, int c, double w) {  // w x_a x_c, both orders
    for (int i = 0; i < n; ++i) {
      b.dense(a * n + i, c * n + i) += w;
      if (a != c) b.dense(c * n + i, a * n + i) += w;
    }
  };
  for (int f = 0; f + 1 < frames; ++f) {
    add(f, f, lambda), add(f + 1, f + 1, lambda), add(f, f + 1, -lambda);
  }
  for (int f = 0; f + 2 < frames; ++f) {
    add(f, f, mu), add(f + 1, f + 1, 4 * mu), add(f + 2, f + 2, mu);
    add(f, f + 1, -2 * mu), add(f + 1, f + 2, -2 * mu), add(f, f + 2, mu);
  }
  for (int f = 0; f < frames; ++f) {
    system->diagonal[f] = b.dense.block(f * n, f * n, n, n);
    system->rhs[f] = b.rhs.segment(f * n, n);
    system->near[f] = f + 1 < frames ? Eigen::VectorXd(b.dense.block(f * n, (f + 1) * n, n, n).diagonal())
                                     : Eigen::VectorXd::Zero(n);
    system->far[f] = f + 2 < frames ? Eigen::VectorXd(b.dense.block(f * n, (f + 2) * n, n, n).diagonal())
                                    : Eigen::VectorXd::Zero(n);
  }
  return b;
}

double largestError(const BlockPentadiagonal& system, const Built& b, int frames, int n) {
  const Eigen::VectorXd expected = b.dense.ldlt().solve(b.rhs);
  double largest = 0;
  for (int f = 0; f < frames; ++f) {
    largest = std::max(largest, (system.solution[f] - expected.segment(f * n, n)).lpNorm<Eigen::Infinity>());
  }
  return largest / expected.lpNorm<Eigen::Infinity>();
}

TEST(BlockPentadiagonalTest, WithoutSecondDifferencesOneExactSolve) {
  const int frames = 7, n = 5;
  BlockPentadiagonal system(frames, n);
  const Built b = build(&system, frames, n, 0.3, 0.0, std::vector<double>(frames, 1.0));
  EXPECT_EQ(system.solve(frames, 20, 1e-10), 0);
  EXPECT_LT(largestError(system, b, frames, n), 1e-12);
}

TEST(BlockPentadiagonalTest, AgreesWithADenseSolveInAFewIterations) {
  const int frames = 30, n = 8;
  BlockPentadiagonal system(frames, n);
  const Built b = build(&system, frames, n, 3e-5, 1e-3, std::vector<double>(frames, 1.0));
  const int iterations = system.solve(frames, 50, 1e-12);
  EXPECT_GT(iterations, 0);
  EXPECT_LE(iterations, 15);
  EXPECT_LT(largestError(system, b, frames, n), 1e-9);
}

TEST(BlockPentadiagonalTest, CarriesUnseenFramesFromTheSecondDifferences) {
  // The opening frames see nothing: only the temporal terms decide them, and the majorant is
  // far from the system there; conjugate gradients still reach the dense answer.
  const int frames = 24, n = 6;
  std::vector<double> seen(frames, 1.0);
  for (int f = 0; f < 4; ++f) seen[f] = 0;
  BlockPentadiagonal system(frames, n);
  const Built b = build(&system, frames, n, 3e-5, 1e-3, seen);
  const int iterations = system.solve(frames, 60, 1e-12);
  EXPECT_GT(iterations, 0);
  EXPECT_LT(largestError(system, b, frames, n), 1e-7);
}

TEST(BlockPentadiagonalTest, SolvesExactlyWhereConjugateGradientsCrawl) {
  // The jitter cap's windows: second differences a thousand times the first differences over
  // data that sees little. Ten iterations of conjugate gradients stay far from the answer;
  // elimination reaches it, and leaves the system as it was for another solve.
  const int frames = 40, n = 6;
  BlockPentadiagonal system(frames, n);
  const Built b = build(&system, frames, n, 1e-4, 0.1, std::vector<double>(frames, 1e-3));
  system.solve(frames, 10, 1e-12);
  EXPECT_GT(largestError(system, b, frames, n), 1e-3);
  EXPECT_EQ(system.solveExactly(frames), 0);
  EXPECT_LT(largestError(system, b, frames, n), 1e-9);
  // Fewer frames than allocated, and again: the same answer as a dense solve of those frames.
  BlockPentadiagonal shorter(frames, n);
  const Built part = build(&shorter, 9, n, 0.3, 0.02, std::vector<double>(9, 1.0));
  EXPECT_EQ(shorter.solveExactly(9), 0);
  EXPECT_EQ(shorter.solveExactly(9), 0);
  EXPECT_LT(largestError(shorter, part, 9, n), 1e-12);
  shorter.diagonal[4](2, 2) = -5;
  EXPECT_EQ(shorter.solveExactly(9), -1);
}

TEST(BlockPentadiagonalTest, ReportsAPreconditionerThatIsNotPositiveDefinite) {
  const int frames = 4, n = 3;
  BlockPentadiagonal system(frames, n);
  build(&system, frames, n, 0.1, 0.01, std::vector<double>(frames, 1.0));
  system.diagonal[2](1, 1) = -5;
  EXPECT_EQ(system.solve(frames, 20, 1e-10), -1);
}

}  // namespace
}  // namespace kinefit::internal
