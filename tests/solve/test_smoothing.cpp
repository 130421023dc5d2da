// Savitzky-Golay smoothing: the classic kernel, polynomials pass unchanged (ends included), white
// noise shrinks by the textbook factor, root rotations stay unit and continuous.
#include <random>

#include "kinefit/error.hpp"
#include "model/layout.hpp"
#include "solve/smoothing.hpp"
#include "model/so3.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

constexpr double kPolynomialTolerance = 1e-9;

// Interior variance factor of Savitzky-Golay smoothing of white noise, from the closed forms of
// the centre weight (for a projection, sum of squared weights = centre weight): 1 / (2m+1) for
// orders 0-1, 3 (3m^2 + 3m - 1) / ((2m-1)(2m+1)(2m+3)) for orders 2-3 (window 2m+1).
double textbookVarianceFactor(int window, int order) {
  const double m = window / 2;
  if (order <= 1) return 1.0 / window;
  return 3 * (3 * m * m + 3 * m - 1) / ((2 * m - 1) * (2 * m + 1) * (2 * m + 3));
}

TEST(SavitzkyGolayWeights, CentreRowIsTheClassicFivePointQuadraticKernel) {
  const Eigen::MatrixXd w = savitzkyGolayWeights(5, 2);
  const Eigen::RowVectorXd classic = (Eigen::RowVectorXd(5) << -3, 12, 17, 12, -3).finished() / 35.0;
  EXPECT_LT((w.row(2) - classic).norm(), 1e-14);
}

TEST(SavitzkyGolayWeights, AreASymmetricProjectionWhoseRowsSumToOne) {
  for (int window : {3, 7, 21, 51}) {
    for (int order : {0, 1, 2, 4}) {
      if (order >= window) continue;
      const Eigen::MatrixXd w = savitzkyGolayWeights(window, order);
      EXPECT_LT((w - w.transpose()).norm(), 1e-12);
      EXPECT_LT((w * w - w).norm(), 1e-12);
      EXPECT_LT((w.rowwise().sum() - Eigen::VectorXd::Ones(window)).norm(), 1e-12);
    }
  }
}

TEST(SavitzkyGolaySeries, PolynomialsUpToTheOrderPassUnchangedIncludingTheEnds) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> coefficient(0.0, 1.0);
  for (int order = 0; order <= 4; ++order) {
    for (int window : {order + 1 + order % 2, 9, 15}) {  // the smallest odd window first
      const int frames = 40;
      Eigen::VectorXd c(order + 1);
      for (int k = 0; k <= order; ++k) c[k] = coefficient(rng);
      Eigen::VectorXd series(frames);
      for (int f = 0; f < frames; ++f) {
        const double t = (f - 20) / 10.0;
        double value = 0;
        for (int k = order; k >= 0; --k) value = value * t + c[k];
        series[f] = value;
      }
      const Eigen::VectorXd smoothed = savitzkyGolaySeries(series, window, order);
      EXPECT_LT((smoothed - series).cwiseAbs().maxCoeff(), kPolynomialTolerance)
          << "window " << window << " order " << order;
    }
  }
}

TEST(SavitzkyGolaySeries, WhiteNoiseVarianceShrinksByTheTextbookFactor) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 1.0);
  const int frames = 60000;
  Eigen::VectorXd series(frames);
  for (int f = 0; f < frames; ++f) series[f] = noise(rng);
  const double input = series.squaredNorm() / frames;
  for (auto [window, order] : {std::pair{7, 1}, std::pair{11, 2}, std::pair{21, 3}}) {
    const Eigen::VectorXd smoothed = savitzkyGolaySeries(series, window, order);
    // Interior only: the ends use off-centre weights with larger variance.
    const Eigen::VectorXd interior = smoothed.segment(window, frames - 2 * window);
    const double ratio = interior.squaredNorm() / interior.size() / input;
    EXPECT_NEAR(ratio / textbookVarianceFactor(window, order), 1.0, 0.05) << "window " << window << " order " << order;
  }
}

TEST(SavitzkyGolaySeries, BadWindowsAreClearErrorsAndWindowOneIsTheIdentity) {
  const Eigen::VectorXd series = Eigen::VectorXd::LinSpaced(10, 0, 1).array().square();
  EXPECT_EQ(savitzkyGolaySeries(series, 1, 0), series);
  EXPECT_THROW(savitzkyGolaySeries(series, 4, 2), Error);   // even
  EXPECT_THROW(savitzkyGolaySeries(series, 3, 3), Error);   // not larger than the order
  EXPECT_THROW(savitzkyGolaySeries(series, 1, 1), Error);
  EXPECT_THROW(savitzkyGolaySeries(series, 5, -1), Error);
  EXPECT_THROW(savitzkyGolaySeries(series, 0, 0), Error);
  try {
    savitzkyGolaySeries(series, 11, 2);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("longer than the sequence of 10 frames"), std::string::npos) << e.what();
  }
  EXPECT_EQ(savitzkyGolaySeries(series, 9, 2).size(), 10);
}

class SmoothTrajectoryTest : public test::MujocoFixture {
 protected:
  void SetUp() override {
    test::MujocoFixture::SetUp();
    model = test::loadH36m17Model("mjcf/humanoid.xml");
  }

  // Every hinge a cubic inside its range, the root translating on a cubic and turning at a
  // constant rate about a tilted axis.
  QposTrajectory smoothTrajectory(int frames) const {
    const mjModel* m = model->mj.get();
    QposTrajectory qpos(frames, m->nq);
    for (int f = 0; f < frames; ++f) {
      const double t = double(f) / (frames - 1);  // 0..1
      for (const ScalarJoint& sj : model->scalar_joints) {
        const double centre = 0.5 * (sj.lower + sj.upper), half = 0.5 * (sj.upper - sj.lower);
        qpos(f, sj.qpos) = centre + 0.4 * half * (2 * t - 1) * (1 - t * t) + 0.2 * half * t;
      }
      for (int k = 0; k < 3; ++k) qpos(f, model->root_qpos + k) = 0.1 * k + 0.5 * t - 0.3 * t * t * t;
      const Eigen::Quaterniond q = expQuaternion(Eigen::Vector3d(0.3, -0.2, 1.0) * 3.0 * t) *
                                   expQuaternion(Eigen::Vector3d(0.1, 0.2, 0.3));
      quaternionToWxyz(q, qpos.row(f).data() + model->root_qpos + 3);
    }
    return qpos;
  }

  std::shared_ptr<const Model> model;
};

TEST_F(SmoothTrajectoryTest, CubicJointsAndAConstantRateRootTurnPassUnchanged) {
  const QposTrajectory qpos = smoothTrajectory(50);
  const QposTrajectory smoothed = savitzkyGolay(*model, qpos, 9, 3);
  EXPECT_LT((smoothed - qpos).cwiseAbs().maxCoeff(), kPolynomialTolerance);
}

TEST_F(SmoothTrajectoryTest, NoisyRootOrientationGetsCloserToTheTruthAndStaysUnitAndContinuous) {
  const int frames = 120;
  const QposTrajectory truth = smoothTrajectory(frames);
  QposTrajectory noisy = truth;
  std::mt19937_64 rng(2);
  std::normal_distribution<double> noise(0.0, 0.03);
  for (int f = 0; f < frames; ++f) {
    double* q = noisy.row(f).data() + model->root_qpos + 3;
    Eigen::Quaterniond r = quaternionFromWxyz(q) * expQuaternion(Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    if (f % 3 == 0) r.coeffs() = -r.coeffs();  // the same rotation with the other sign
    quaternionToWxyz(r, q);
  }
  const QposTrajectory smoothed = savitzkyGolay(*model, noisy, 11, 2);
  double error_noisy = 0, error_smoothed = 0;
  for (int f = 0; f < frames; ++f) {
    const Eigen::Quaterniond t = quaternionFromWxyz(truth.row(f).data() + 3);
    const Eigen::Quaterniond n = quaternionFromWxyz(noisy.row(f).data() + 3);
    const Eigen::Quaterniond s = quaternionFromWxyz(smoothed.row(f).data() + 3);
    EXPECT_NEAR(s.norm(), 1.0, 1e-12);
    if (f > 0) EXPECT_GT(s.coeffs().dot(quaternionFromWxyz(smoothed.row(f - 1).data() + 3).coeffs()), 0.9);
    error_noisy += rotationAngle(t.toRotationMatrix(), n.toRotationMatrix());
    error_smoothed += rotationAngle(t.toRotationMatrix(), s.toRotationMatrix());
  }
  EXPECT_GT(quaternionFromWxyz(smoothed.row(0).data() + 3).coeffs().dot(quaternionFromWxyz(noisy.row(0).data() + 3).coeffs()), 0);
  EXPECT_LT(error_smoothed, 0.6 * error_noisy);
}

TEST_F(SmoothTrajectoryTest, SmoothedHingesStayInsideTheirRanges) {
  const int frames = 60;
  QposTrajectory qpos = smoothTrajectory(frames);
  std::mt19937_64 rng(4);
  std::uniform_int_distribution<int> side(0, 1);
  for (int f = 0; f < frames; ++f) {
    for (const ScalarJoint& sj : model->scalar_joints) qpos(f, sj.qpos) = side(rng) ? sj.lower : sj.upper;
  }
  const QposTrajectory smoothed = savitzkyGolay(*model, qpos, 7, 4);
  for (int f = 0; f < frames; ++f) {
    for (const ScalarJoint& sj : model->scalar_joints) {
      EXPECT_GE(smoothed(f, sj.qpos), sj.lower);
      EXPECT_LE(smoothed(f, sj.qpos), sj.upper);
    }
  }
}

TEST_F(SmoothTrajectoryTest, WrongWidthOrTooShortASequenceIsAClearError) {
  EXPECT_THROW(savitzkyGolay(*model, QposTrajectory::Zero(20, 7), 5, 2), Error);
  EXPECT_THROW(savitzkyGolay(*model, smoothTrajectory(6), 7, 2), Error);
  EXPECT_THROW(savitzkyGolay(*model, smoothTrajectory(20), 6, 2), Error);
  const QposTrajectory qpos = smoothTrajectory(6);
  EXPECT_EQ(savitzkyGolay(*model, qpos, 1, 0), qpos);
}

}  // namespace
}  // namespace kinefit::internal
