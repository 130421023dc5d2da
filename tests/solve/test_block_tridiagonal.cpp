// The block-tridiagonal solver and the small Cholesky factorisation against dense Eigen solves.
#include <Eigen/Dense>
#include <algorithm>
#include <limits>
#include <random>

#include "solve/block_tridiagonal.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

// Solves a random system of frames blocks of size n both ways; every zero_every-th coupling
// entry is zero (a variable held at a bound), as the sequence solver makes them.
double largestDifferenceFromDense(int frames, int n, int zero_every) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> normal;
  BlockTridiagonal system(frames, n);
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(frames * n, frames * n);
  Eigen::VectorXd rhs(frames * n);
  for (int f = 0; f < frames; ++f) {
    Eigen::MatrixXd m(n, n);
    for (int i = 0; i < n * n; ++i) m.data()[i] = normal(rng);
    const Eigen::MatrixXd block = m * m.transpose() + 3 * Eigen::MatrixXd::Identity(n, n);
    system.diagonal[f] = block;
    dense.block(f * n, f * n, n, n) = block;
    for (int i = 0; i < n; ++i) {
      system.rhs[f][i] = rhs[f * n + i] = normal(rng);
      const bool zero = f + 1 == frames || (zero_every > 0 && i % zero_every == 0);
      system.coupling[f][i] = zero ? 0 : -0.5 * std::abs(normal(rng));
      if (f + 1 < frames) {
        dense(f * n + i, (f + 1) * n + i) = dense((f + 1) * n + i, f * n + i) = system.coupling[f][i];
      }
    }
  }
  if (!system.solve(frames)) return std::numeric_limits<double>::infinity();
  const Eigen::VectorXd expected = dense.ldlt().solve(rhs);
  double largest = 0;
  for (int f = 0; f < frames; ++f) {
    largest = std::max(largest, (system.solution[f] - expected.segment(f * n, n)).norm());
  }
  return largest;
}

TEST(BlockTridiagonalTest, AgreesWithADenseSolve) { EXPECT_LT(largestDifferenceFromDense(6, 4, 0), 1e-12); }

TEST(BlockTridiagonalTest, AgreesWithADenseSolveForBlocksOfAFramesSizeWithHeldVariables) {
  EXPECT_LT(largestDifferenceFromDense(5, 40, 3), 1e-10);
}

TEST(BlockTridiagonalTest, CholeskyFactorMatchesEigens) {
  std::mt19937_64 rng(2);
  std::normal_distribution<double> normal;
  const int n = 37;
  Eigen::MatrixXd m(n, n);
  for (int i = 0; i < n * n; ++i) m.data()[i] = normal(rng);
  const Eigen::MatrixXd a = m * m.transpose() + Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd factor = a;
  ASSERT_TRUE(choleskyInPlace(&factor));
  const Eigen::MatrixXd expected = a.llt().matrixL();
  EXPECT_LT((Eigen::MatrixXd(factor.triangularView<Eigen::Lower>()) - expected).norm(), 1e-10);
  Eigen::VectorXd x = Eigen::VectorXd::Ones(n);
  choleskySolveInPlace(factor, &x);
  EXPECT_LT((a * x - Eigen::VectorXd::Ones(n)).norm(), 1e-9);
  Eigen::MatrixXd indefinite = a;
  indefinite(5, 5) = -1;
  EXPECT_FALSE(choleskyInPlace(&indefinite));
}

TEST(BlockTridiagonalTest, TreeFactorisationAgreesWithADenseSolve) {
  // Two branches off a chain: 0 - 1 - 2 - {3 - 4, 5 - 6 - 7}.
  const std::vector<int> parent = {-1, 0, 1, 2, 3, 2, 5, 6};
  const int n = static_cast<int>(parent.size());
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  // A sum of rank-one terms, each along one root-to-node chain, has exactly the tree's pattern.
  Eigen::MatrixXd a = 0.1 * Eigen::MatrixXd::Identity(n, n);
  for (int node = 0; node < n; ++node) {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(n);
    for (int i = node; i >= 0; i = parent[i]) v[i] = normal(rng);
    a += v * v.transpose();
  }
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) b[i] = normal(rng);
  Eigen::MatrixXd factor = a;
  ASSERT_TRUE(treeFactorInPlace(parent, &factor));
  Eigen::VectorXd x = b;
  treeSolveInPlace(parent, factor, &x);
  EXPECT_LT((x - a.ldlt().solve(b)).norm(), 1e-10 * std::max(1.0, x.norm()));
  Eigen::MatrixXd indefinite = a;
  indefinite(7, 7) = -1;
  EXPECT_FALSE(treeFactorInPlace(parent, &indefinite));
}

TEST(BlockTridiagonalTest, ReportsABlockThatIsNotPositiveDefinite) {
  BlockTridiagonal system(2, 2);
  system.diagonal[0] = -Eigen::MatrixXd::Identity(2, 2);
  system.diagonal[1] = Eigen::MatrixXd::Identity(2, 2);
  EXPECT_FALSE(system.solve(2));
}

}  // namespace
}  // namespace kinefit::internal
