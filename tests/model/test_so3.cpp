// Rotation maths of src/so3.hpp: exponential/logarithm round trips, the right Jacobian against
// finite differences, geodesic angles with known answers, and the skew matrix.
#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <vector>

#include "model/so3.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;

Vector3d randomUnit(std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Vector3d v(normal(rng), normal(rng), normal(rng));
  return v.normalized();
}

// Rotation vectors with angles spread over (0, pi), plus angles within 1e-12..1e-6 of 0 and of pi.
std::vector<Vector3d> testRotationVectors() {
  std::mt19937 rng(20240611);
  std::uniform_real_distribution<double> uniform(0.0, kPi);
  std::vector<Vector3d> result;
  for (int i = 0; i < 200; ++i) result.push_back(uniform(rng) * randomUnit(rng));
  for (double angle : {1e-14, 1e-12, 1e-10, 1e-8, 1e-6, 1e-4}) {
    for (int i = 0; i < 5; ++i) result.push_back(angle * randomUnit(rng));
  }
  for (double gap : {1e-4, 1e-6, 1e-8, 1e-10}) {
    for (int i = 0; i < 5; ++i) result.push_back((kPi - gap) * randomUnit(rng));
  }
  return result;
}

TEST(So3Test, LogOfExpReturnsTheRotationVectorForAnglesBelowPi) {
  for (const Vector3d& phi : testRotationVectors()) {
    const Quaterniond q = expQuaternion(phi);
    EXPECT_NEAR(q.norm(), 1.0, 1e-15) << "phi " << phi.transpose();
    const Vector3d back = logQuaternion(q);
    // Relative precision everywhere: tiny angles must not be rounded away, angles near pi must
    // not flip or lose their axis.
    EXPECT_LE((back - phi).norm(), 1e-12 * phi.norm())
        << "phi " << phi.transpose() << " (angle " << phi.norm() << ") came back as " << back.transpose();
  }
}

TEST(So3Test, ExpOfLogReturnsTheSameRotationIncludingHalfTurns) {
  std::mt19937 rng(7);
  std::vector<Quaterniond> rotations;
  for (int i = 0; i < 100; ++i) rotations.push_back(Quaterniond::UnitRandom());
  // Exactly pi, and just above pi (log must then return the shorter equivalent, angle <= pi).
  for (int i = 0; i < 5; ++i) {
    const Vector3d axis = randomUnit(rng);
    rotations.emplace_back(Eigen::AngleAxisd(kPi, axis));
    rotations.emplace_back(Eigen::AngleAxisd(kPi + 1e-7, axis));
    rotations.emplace_back(Eigen::AngleAxisd(2 * kPi - 1e-3, axis));  // a small rotation the long way
  }
  for (const Quaterniond& q : rotations) {
    const Vector3d phi = logQuaternion(q);
    EXPECT_LE(phi.norm(), kPi + 1e-12) << "log angle outside [0, pi] for " << q.coeffs().transpose();
    const Matrix3d again = expQuaternion(phi).toRotationMatrix();
    EXPECT_LE((again - q.toRotationMatrix()).norm(), 1e-12) << "q " << q.coeffs().transpose();
  }
}

TEST(So3Test, LogOfANegatedQuaternionIsTheSameRotationVector) {
  const Vector3d phi(0.4, -1.1, 0.7);
  Quaterniond q = expQuaternion(phi);
  q.coeffs() = -q.coeffs();  // same rotation, w < 0
  EXPECT_LE((logQuaternion(q) - phi).norm(), 1e-14);
}

TEST(So3Test, ExpQuaternionMatchesAngleAxis) {
  const Vector3d axis = Vector3d(1, 2, -2).normalized();
  const double angle = 1.3;
  const Matrix3d expected = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  EXPECT_LE((expQuaternion(angle * axis).toRotationMatrix() - expected).norm(), 1e-15);
  EXPECT_TRUE(expQuaternion(Vector3d::Zero()).isApprox(Quaterniond::Identity()));
}

// Column i of Jr(phi) is Log(Exp(phi)^-1 Exp(phi + h e_i)) / h to first order in h.
Matrix3d finiteDifferenceRightJacobian(const Vector3d& phi, double h) {
  Matrix3d jacobian;
  const Quaterniond base_inverse = expQuaternion(phi).conjugate();
  for (int i = 0; i < 3; ++i) {
    // Central difference: (Log(Exp(phi)^-1 Exp(phi + h e_i)) - Log(Exp(phi)^-1 Exp(phi - h e_i))) / 2h.
    const Vector3d plus = logQuaternion(base_inverse * expQuaternion(phi + h * Vector3d::Unit(i)));
    const Vector3d minus = logQuaternion(base_inverse * expQuaternion(phi - h * Vector3d::Unit(i)));
    jacobian.col(i) = (plus - minus) / (2 * h);
  }
  return jacobian;
}

TEST(So3Test, RightJacobianMatchesFiniteDifferencesOfTheExponential) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> uniform(0.0, 3.0);
  std::vector<Vector3d> points = {Vector3d::Zero(), Vector3d(1e-9, -2e-9, 0.5e-9),
                                  Vector3d(1e-7, 3e-7, -2e-7), Vector3d(0.9e-6, 0, 0),
                                  Vector3d(1.1e-6, 0, 0), Vector3d(0, 2.9, 0)};
  for (int i = 0; i < 50; ++i) points.push_back(uniform(rng) * randomUnit(rng));
  for (const Vector3d& phi : points) {
    const Matrix3d numeric = finiteDifferenceRightJacobian(phi, 1e-6);
    const Matrix3d analytic = rightJacobian(phi);
    EXPECT_LE((numeric - analytic).cwiseAbs().maxCoeff(), 1e-7)
        << "phi " << phi.transpose() << "\nanalytic\n" << analytic << "\nnumeric\n" << numeric;
  }
}

TEST(So3Test, RightJacobianPredictsTheRotationOfASmallStep) {
  // Exp(phi + d) ~ Exp(phi) Exp(Jr d): the residual rotation is second order in |d|.
  const Vector3d phi(0.7, -0.2, 1.4);
  const Vector3d direction = Vector3d(0.3, 0.5, -0.8).normalized();
  for (double size : {1e-3, 1e-4}) {
    const Vector3d d = size * direction;
    const Quaterniond exact = expQuaternion(phi + d);
    const Quaterniond predicted = expQuaternion(phi) * expQuaternion(rightJacobian(phi) * d);
    EXPECT_LE(logQuaternion(predicted.conjugate() * exact).norm(), 10 * size * size) << "step " << size;
  }
}

TEST(So3Test, RotationAngleIsTheAngleOfTheRelativeRotation) {
  std::mt19937 rng(3);
  for (int i = 0; i < 20; ++i) {
    const Matrix3d a = Quaterniond::UnitRandom().toRotationMatrix();
    const Vector3d axis = randomUnit(rng);
    const Matrix3d b = a * Eigen::AngleAxisd(0.3, axis).toRotationMatrix();
    EXPECT_NEAR(rotationAngle(a, b), 0.3, 1e-13) << "axis " << axis.transpose();
    EXPECT_NEAR(rotationAngle(b, a), 0.3, 1e-13);
    const Matrix3d c = Eigen::AngleAxisd(0.3, axis).toRotationMatrix() * a;  // world-frame rotation
    EXPECT_NEAR(rotationAngle(a, c), 0.3, 1e-13);
  }
}

TEST(So3Test, RotationAngleOfIdenticalRotationsIsZero) {
  EXPECT_EQ(rotationAngle(Matrix3d::Identity(), Matrix3d::Identity()), 0.0);
  const Matrix3d a = Eigen::AngleAxisd(2.0, Vector3d(0, 0.6, 0.8)).toRotationMatrix();
  EXPECT_NEAR(rotationAngle(a, a), 0.0, 1e-15);
}

TEST(So3Test, RotationAngleKeepsPrecisionForTinyAngles) {
  // acos of the trace would give 0 (or ~1.5e-8 noise) here; the result must be 1e-8 to 1e-6 relative.
  for (const Vector3d& axis : {Vector3d(1, 0, 0), Vector3d(0, 0, 1), Vector3d(1, -1, 1).normalized()}) {
    const Matrix3d b = Eigen::AngleAxisd(1e-8, axis).toRotationMatrix();
    EXPECT_NEAR(rotationAngle(Matrix3d::Identity(), b), 1e-8, 1e-14) << "axis " << axis.transpose();
  }
}

TEST(So3Test, RotationAngleNearAHalfTurn) {
  const Vector3d axis = Vector3d(2, -1, 0.5).normalized();
  for (double angle : {kPi, kPi - 1e-6, kPi - 1e-3}) {
    const Matrix3d b = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    EXPECT_NEAR(rotationAngle(Matrix3d::Identity(), b), angle, 1e-7) << "angle " << angle;
  }
}

TEST(So3Test, SkewTimesAVectorIsTheCrossProduct) {
  std::mt19937 rng(11);
  std::normal_distribution<double> normal(0.0, 2.0);
  for (int i = 0; i < 20; ++i) {
    const Vector3d v(normal(rng), normal(rng), normal(rng));
    const Vector3d u(normal(rng), normal(rng), normal(rng));
    EXPECT_LE((skew(v) * u - v.cross(u)).norm(), 1e-14) << "v " << v.transpose() << " u " << u.transpose();
    EXPECT_LE((skew(v) + skew(v).transpose()).norm(), 0.0) << "skew(v) is not antisymmetric";
  }
}

TEST(So3Test, WxyzConversionsKeepMujocosOrder) {
  const double wxyz[4] = {0.5, -0.5, 0.5, 0.5};
  const Quaterniond q = quaternionFromWxyz(wxyz);
  EXPECT_EQ(q.w(), 0.5);
  EXPECT_EQ(q.x(), -0.5);
  EXPECT_EQ(q.y(), 0.5);
  EXPECT_EQ(q.z(), 0.5);
  double out[4];
  quaternionToWxyz(q, out);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(out[i], wxyz[i]) << i;
}

}  // namespace
}  // namespace kinefit::internal
