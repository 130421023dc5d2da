// Small rotation maths used by the fit: exponential map, its right Jacobian, quaternions in
// MuJoCo's (w, x, y, z) order.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace kinefit::internal {

// Skew-symmetric matrix [v]x, so that skew(v) * u = v x u.
Eigen::Matrix3d skew(const Eigen::Vector3d& v);

// Unit quaternion of the rotation vector phi (axis * angle).
Eigen::Quaterniond expQuaternion(const Eigen::Vector3d& phi);

// Right Jacobian of SO(3): Exp(phi + d) = Exp(phi) Exp(Jr(phi) d) to first order. It maps a change
// of the rotation vector to the body-frame angular change, which is what MuJoCo's free-joint
// rotational Jacobian columns are expressed in.
Eigen::Matrix3d rightJacobian(const Eigen::Vector3d& phi);

// Rotation vector of a unit quaternion (inverse of expQuaternion, angle in [0, pi]).
Eigen::Vector3d logQuaternion(const Eigen::Quaterniond& q);

// Geodesic angle between two rotations, acos((trace(A^T B) - 1) / 2), robust near 0 and pi.
double rotationAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

// Conversions between MuJoCo's w,x,y,z arrays and Eigen quaternions.
Eigen::Quaterniond quaternionFromWxyz(const double* wxyz);
void quaternionToWxyz(const Eigen::Quaterniond& q, double* wxyz);

}  // namespace kinefit::internal
