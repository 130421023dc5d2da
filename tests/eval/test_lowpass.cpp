// The zero-phase Butterworth low-pass: known gains below and above the cutoff, no phase lag,
// constants and the ends kept, gaps in a keypoint track left alone, and bad cutoffs refused.
#include "eval/lowpass.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "kinefit/error.hpp"

namespace kinefit::internal {
namespace {

std::vector<double> sine(int n, double hz, double fps) {
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) x[i] = std::sin(2 * M_PI * hz * i / fps);
  return x;
}

// Peak amplitude over the middle half (away from the ends).
double middleAmplitude(const std::vector<double>& x) {
  double peak = 0;
  for (size_t i = x.size() / 4; i < 3 * x.size() / 4; ++i) peak = std::max(peak, std::abs(x[i]));
  return peak;
}

TEST(Lowpass, PassesSlowMotionAndStopsFastNoiseAsAFourthOrderButterworth) {
  const double fps = 100, cutoff = 6;
  std::vector<double> slow = sine(600, 1, fps), fast = sine(600, 18, fps), at_cutoff = sine(600, 6, fps);
  lowpassZeroPhase(&slow, cutoff, fps);
  lowpassZeroPhase(&fast, cutoff, fps);
  lowpassZeroPhase(&at_cutoff, cutoff, fps);
  // Forwards and backwards through |H|^2 of butter(2): 1 / (1 + (f / fc)^4), with the bilinear
  // transform's prewarping shifting it slightly at 18 Hz.
  EXPECT_NEAR(middleAmplitude(slow), 1 / (1 + std::pow(1.0 / 6, 4)), 2e-3);
  EXPECT_NEAR(middleAmplitude(at_cutoff), 0.5, 0.01);
  EXPECT_LT(middleAmplitude(fast), 1.5 / (1 + std::pow(3.0, 4)));
}

TEST(Lowpass, HasNoPhaseLagAndKeepsConstantsAndRamps) {
  const double fps = 30;
  std::vector<double> wave = sine(300, 0.5, fps);
  const std::vector<double> original = wave;
  lowpassZeroPhase(&wave, 6, fps);
  // The peak stays where it was (a causal filter would move it later).
  const auto peak = [](const std::vector<double>& x) {
    return std::max_element(x.begin() + 10, x.begin() + 70) - x.begin();
  };
  EXPECT_EQ(peak(wave), peak(original));
  std::vector<double> constant(50, 0.7), ramp(50);
  for (int i = 0; i < 50; ++i) ramp[i] = 0.01 * i;
  lowpassZeroPhase(&constant, 6, fps);
  lowpassZeroPhase(&ramp, 6, fps);
  for (int i = 0; i < 50; ++i) {
    EXPECT_NEAR(constant[i], 0.7, 1e-12);
    EXPECT_NEAR(ramp[i], 0.01 * i, 1e-6);  // the odd extension keeps a ramp's ends (the start state assumes a constant)
  }
}

TEST(Lowpass, FiltersEachPresentRunOfAKeypointOnItsOwn) {
  KeypointSequence keypoints;
  keypoints.frames = 40;
  keypoints.keypoints = 1;
  keypoints.fps = 30;
  keypoints.xyz.assign(40 * 3, 0.0);
  for (int f = 0; f < 40; ++f) keypoints.xyz[f * 3] = f % 2 ? 0.01 : -0.01;  // jitter on x
  for (int axis = 0; axis < 3; ++axis) keypoints.xyz[20 * 3 + axis] = std::nan("");
  lowpassKeypoints(&keypoints, 6);
  EXPECT_TRUE(std::isnan(keypoints.xyz[20 * 3]));
  for (int f : {5, 10, 30}) EXPECT_LT(std::abs(keypoints.xyz[f * 3]), 1e-3) << f;  // 15 Hz jitter removed
  EXPECT_EQ(keypoints.xyz[5 * 3 + 1], 0.0);
}

TEST(Lowpass, ACutoffOutsideTheBandIsAnError) {
  std::vector<double> x(10, 1.0);
  EXPECT_THROW(lowpassZeroPhase(&x, 0, 30), Error);
  EXPECT_THROW(lowpassZeroPhase(&x, 15, 30), Error);
  EXPECT_THROW(lowpassZeroPhase(&x, 6, 0), Error);
  std::vector<double> one(1, 2.0);
  lowpassZeroPhase(&one, 6, 30);
  EXPECT_EQ(one[0], 2.0);
}

}  // namespace
}  // namespace kinefit::internal
