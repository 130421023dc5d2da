// Curve agreement's known answers: identical, shifted, negated, scaled and flat curves, and a
// small case worked by hand.
#include "eval/curve_agreement.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "kinefit/error.hpp"

namespace kinefit::internal {
namespace {

Eigen::VectorXd wave(int n) {
  Eigen::VectorXd x(n);
  for (int i = 0; i < n; ++i) x[i] = std::sin(0.3 * i) + 0.1 * i;
  return x;
}

TEST(CurveAgreement, IdenticalCurvesAgreeExactly) {
  const CurveAgreement a = curveAgreement(wave(50), wave(50));
  EXPECT_EQ(a.frames, 50);
  EXPECT_NEAR(a.correlation, 1, 1e-12);
  EXPECT_EQ(a.offset, 0);
  EXPECT_EQ(a.offset_free_sd, 0);
  EXPECT_EQ(a.rms, 0);
  EXPECT_DOUBLE_EQ(a.fit_range, a.reference_range);
}

TEST(CurveAgreement, AConstantShiftIsOffsetNotSpread) {
  const Eigen::VectorXd reference = wave(40);
  const CurveAgreement a = curveAgreement(reference.array() + 0.2, reference);
  EXPECT_NEAR(a.correlation, 1, 1e-12);
  EXPECT_NEAR(a.offset, 0.2, 1e-12);
  EXPECT_NEAR(a.offset_free_sd, 0, 1e-12);
  EXPECT_NEAR(a.rms, 0.2, 1e-12);
}

TEST(CurveAgreement, NegatedAndScaledCurves) {
  const Eigen::VectorXd reference = wave(40);
  EXPECT_NEAR(curveAgreement(-reference, reference).correlation, -1, 1e-12);
  const CurveAgreement half = curveAgreement(0.5 * reference, reference);
  EXPECT_NEAR(half.correlation, 1, 1e-12);  // r does not see a gain; the SD does
  const Eigen::ArrayXd centred = reference.array() - reference.mean();
  EXPECT_NEAR(half.offset_free_sd, 0.5 * std::sqrt(centred.square().mean()), 1e-12);
}

TEST(CurveAgreement, WorkedByHand) {
  // difference (0, -1, 1, 0): mean 0, SD sqrt(1/2); r = cov / (sx sy) = 1 / 1.25 = 0.8.
  Eigen::VectorXd fit(4), reference(4);
  fit << 1, 2, 3, 4;
  reference << 1, 3, 2, 4;
  const CurveAgreement a = curveAgreement(fit, reference);
  EXPECT_NEAR(a.correlation, 0.8, 1e-12);
  EXPECT_NEAR(a.offset, 0, 1e-12);
  EXPECT_NEAR(a.offset_free_sd, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(a.rms, std::sqrt(0.5), 1e-12);
  EXPECT_DOUBLE_EQ(a.fit_range, 3);
}

TEST(CurveAgreement, AFlatCurveHasNoCorrelation) {
  const Eigen::VectorXd flat = Eigen::VectorXd::Constant(10, 0.3);
  const CurveAgreement a = curveAgreement(wave(10), flat);
  EXPECT_TRUE(std::isnan(a.correlation));
  EXPECT_GT(a.offset_free_sd, 0);
  EXPECT_EQ(a.reference_range, 0);
}

TEST(CurveAgreement, TheCriteriaJudgeAFlatReferenceBySdAndFailAFlatFit) {
  const Eigen::VectorXd moving = wave(20), flat = Eigen::VectorXd::Constant(20, 0.3);
  EXPECT_TRUE(curvesAgree(curveAgreement(moving, moving), 0.9, 0.1));
  EXPECT_FALSE(curvesAgree(curveAgreement(-moving, moving), 0.9, 10));   // r = -1
  EXPECT_FALSE(curvesAgree(curveAgreement(moving, 2 * moving), 0.9, 0.01));  // r = 1, SD too large
  EXPECT_TRUE(curveAgreement(moving, flat).reference_flat);
  EXPECT_TRUE(curvesAgree(curveAgreement(moving, flat), 0.9, 10));        // the SD alone decides
  EXPECT_FALSE(curvesAgree(curveAgreement(moving, flat), 0.9, 0.01));
  EXPECT_FALSE(curvesAgree(curveAgreement(flat, moving), 0.9, 10));       // a still fit of a moving reference
}

TEST(CurveAgreement, CurvesOfDifferentLengthsAreAnError) {
  EXPECT_THROW(curveAgreement(wave(3), wave(4)), Error);
  EXPECT_THROW(curveAgreement(Eigen::VectorXd(), Eigen::VectorXd()), Error);
}

}  // namespace
}  // namespace kinefit::internal
