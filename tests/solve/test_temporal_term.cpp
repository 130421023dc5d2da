// The temporal term: known answers and its gradient against finite differences.
#include <random>

#include "solve/temporal_term.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

TEST(TemporalTermTest, ConstantParametersCostNothing) {
  const std::vector<double> x = {0.3, -1.0, 0.3, -1.0, 0.3, -1.0};
  EXPECT_DOUBLE_EQ(temporalTerm(x.data(), 3, 2, nullptr, nullptr, 0.0, 1.0, nullptr), 0.0);
}

TEST(TemporalTermTest, ForwardCentralBackwardDifferencesAveragedOverThePatch) {
  // One parameter over 4 frames: 0, 1, 3, 6. Differences: forward 1, central (3-0)/2 = 1.5,
  // central (6-1)/2 = 2.5, backward 3: sum 8, mean over 4 frames 2.
  const std::vector<double> x = {0, 1, 3, 6};
  EXPECT_DOUBLE_EQ(temporalTerm(x.data(), 4, 1, nullptr, nullptr, 0.0, 1.0, nullptr), 2.0);
}

TEST(TemporalTermTest, FramesAroundThePatchMakeItsEndsCentral) {
  // 0, 1, 3, 6 between -2 and 10: central differences (1+2)/2, 1.5, 2.5, (10-3)/2: sum 9.
  const std::vector<double> x = {0, 1, 3, 6};
  const double previous = -2, next = 10;
  EXPECT_DOUBLE_EQ(temporalTerm(x.data(), 4, 1, &previous, &next, 0.0, 1.0, nullptr), 9.0 / 4);
  // With only the frame before: (1+2)/2, 1.5, 2.5 and backward 3: sum 8.5.
  EXPECT_DOUBLE_EQ(temporalTerm(x.data(), 4, 1, &previous, nullptr, 0.0, 1.0, nullptr), 8.5 / 4);
}

TEST(TemporalTermTest, SingleFrameSeesOnlyItsNeighbours) {
  const std::vector<double> x = {0.5, 0.25};
  const std::vector<double> previous = {0.0, 0.0}, next = {1.0, 1.0};
  EXPECT_DOUBLE_EQ(temporalTerm(x.data(), 1, 2, nullptr, nullptr, 0.0, 1.0, nullptr), 0.0);
  EXPECT_DOUBLE_EQ(temporalTerm(x.data(), 1, 2, previous.data(), nullptr, 0.0, 1.0, nullptr), 0.75);
  // Central: (1 - 0) / 2 for both parameters, whatever the frame's own values.
  EXPECT_DOUBLE_EQ(temporalTerm(x.data(), 1, 2, previous.data(), next.data(), 0.0, 1.0, nullptr), 1.0);
}

TEST(TemporalTermTest, SmoothAbsIsCloseToAbsAwayFromZeroAndQuadraticNearIt) {
  EXPECT_NEAR(smoothAbs(0.5, 1e-3), 0.5 - 1e-3, 1e-6);
  EXPECT_NEAR(smoothAbs(1e-5, 1e-3), 0.5 * 1e-10 / 1e-3, 1e-4 * 0.5 * 1e-10 / 1e-3);
  EXPECT_EQ(smoothAbs(-0.2, 0.0), 0.2);
}

TEST(TemporalTermTest, GradientMatchesFiniteDifferences) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> normal(0, 0.1);
  const int frames = 5, count = 4;
  std::vector<double> x(frames * count), previous(count), next(count);
  for (double& v : x) v = normal(rng);
  for (double& v : previous) v = normal(rng);
  for (double& v : next) v = normal(rng);
  const double weight = 0.7, smoothing = 1e-2;
  std::vector<double> grad(x.size(), 0.0);
  temporalTerm(x.data(), frames, count, previous.data(), next.data(), smoothing, weight, grad.data());
  const double h = 1e-7;
  for (size_t i = 0; i < x.size(); ++i) {
    std::vector<double> xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    const double numeric = weight *
                           (temporalTerm(xp.data(), frames, count, previous.data(), next.data(), smoothing, 0, nullptr) -
                            temporalTerm(xm.data(), frames, count, previous.data(), next.data(), smoothing, 0, nullptr)) /
                           (2 * h);
    EXPECT_NEAR(grad[i], numeric, 1e-7) << "parameter " << i;
  }
}

}  // namespace
}  // namespace kinefit::internal
