#include "solve/fit_variables.hpp"

#include <algorithm>
#include <cmath>

#include "model/so3.hpp"

namespace kinefit::internal {

void variablesToQpos(const Model& model, const Eigen::VectorXd& qpos_start, const double* x,
                     Eigen::VectorXd* qpos) {
  *qpos = qpos_start;
  const Eigen::Quaterniond start = quaternionFromWxyz(qpos_start.data() + model.root_qpos + 3);
  const Eigen::Quaterniond rotated = (start * expQuaternion(Eigen::Vector3d(x[0], x[1], x[2]))).normalized();
  quaternionToWxyz(rotated, qpos->data() + model.root_qpos + 3);
  for (size_t j = 0; j < model.scalar_joints.size(); ++j) {
    (*qpos)[model.scalar_joints[j].qpos] = x[3 + j];
  }
}

void qposToVariables(const Model& model, const Eigen::VectorXd& qpos, double* x) {
  x[0] = x[1] = x[2] = 0;
  for (size_t j = 0; j < model.scalar_joints.size(); ++j) {
    const ScalarJoint& sj = model.scalar_joints[j];
    x[3 + j] = std::clamp(qpos[sj.qpos], sj.lower, sj.upper);
  }
}

void qposToVariablesAround(const Model& model, const Eigen::VectorXd& qpos, const Eigen::VectorXd& reference,
                           double* x) {
  qposToVariables(model, qpos, x);
  const Eigen::Quaterniond ref = quaternionFromWxyz(reference.data() + model.root_qpos + 3);
  const Eigen::Quaterniond q = quaternionFromWxyz(qpos.data() + model.root_qpos + 3);
  const Eigen::Vector3d phi = logQuaternion(ref.conjugate() * q);
  x[0] = phi.x();
  x[1] = phi.y();
  x[2] = phi.z();
}

void tangentToVariableGradient(const Model& model, const double* x, const Eigen::VectorXd& grad_dof,
                               double* grad_x) {
  const Eigen::Matrix3d jr = rightJacobian(Eigen::Vector3d(x[0], x[1], x[2]));
  const Eigen::Vector3d g_rot = jr.transpose() * grad_dof.segment<3>(model.root_dof + 3);
  grad_x[0] = g_rot.x();
  grad_x[1] = g_rot.y();
  grad_x[2] = g_rot.z();
  for (size_t j = 0; j < model.scalar_joints.size(); ++j) {
    grad_x[3 + j] = grad_dof[model.scalar_joints[j].dof];
  }
}

void variableBounds(const Model& model, double* lower, double* upper) {
  for (int k = 0; k < 3; ++k) {
    lower[k] = -M_PI;
    upper[k] = M_PI;
  }
  for (size_t j = 0; j < model.scalar_joints.size(); ++j) {
    lower[3 + j] = model.scalar_joints[j].lower;
    upper[3 + j] = model.scalar_joints[j].upper;
  }
}

}  // namespace kinefit::internal
