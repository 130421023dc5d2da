// The block-tridiagonal solver against a dense solve of the same system.
#include <Eigen/Dense>
#include <random>

#include "block_tridiagonal.hpp"
#include "test_support.hpp"

namespace kinefit {
namespace {

TEST(BlockTridiagonalTest, AgreesWithADenseSolve) {
  const int frames = 6, n = 4;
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
      system.coupling[f][i] = f + 1 < frames ? -0.5 * std::abs(normal(rng)) : 0;
      if (f + 1 < frames) {
        dense(f * n + i, (f + 1) * n + i) = dense((f + 1) * n + i, f * n + i) = system.coupling[f][i];
      }
    }
  }
  ASSERT_TRUE(system.solve(frames));
  const Eigen::VectorXd expected = dense.ldlt().solve(rhs);
  for (int f = 0; f < frames; ++f) {
    EXPECT_LT((system.solution[f] - expected.segment(f * n, n)).norm(), 1e-12) << "frame " << f;
  }
}

TEST(BlockTridiagonalTest, ReportsABlockThatIsNotPositiveDefinite) {
  BlockTridiagonal system(2, 2);
  system.diagonal[0] = -Eigen::MatrixXd::Identity(2, 2);
  system.diagonal[1] = Eigen::MatrixXd::Identity(2, 2);
  EXPECT_FALSE(system.solve(2));
}

}  // namespace
}  // namespace kinefit
