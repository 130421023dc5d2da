// The fit's variables and how they map to qpos: a rotation vector for the root orientation,
// applied in the root body frame to a starting orientation, then one value per scalar joint.
// Translation is not a variable: link directions do not depend on it.
#pragma once

#include <Eigen/Core>

#include "model/model.hpp"

namespace kinefit::internal {

// qpos = start with the root quaternion replaced by start_quat * Exp(x[0..2]) and scalar joint j
// set to x[3 + j].
void variablesToQpos(const Model& model, const Eigen::VectorXd& qpos_start, const double* x,
                     Eigen::VectorXd* qpos);

// Variables of qpos relative to itself: a zero rotation vector and the scalar joint values,
// clamped into their ranges so that the solver starts feasible.
void qposToVariables(const Model& model, const Eigen::VectorXd& qpos, double* x);

// Variables of qpos measured from reference: the root rotation vector Log(q_ref^-1 q) (so that
// several frames share one reference orientation, as a patch of frames does) and the scalar
// joint values clamped into their ranges.
void qposToVariablesAround(const Model& model, const Eigen::VectorXd& qpos, const Eigen::VectorXd& reference,
                           double* x);

// Chain rule from the gradient in MuJoCo's tangent coordinates (nv) at variables x to the
// gradient with respect to the variables.
void tangentToVariableGradient(const Model& model, const double* x, const Eigen::VectorXd& grad_dof,
                               double* grad_x);

// Lower and upper bounds of the variables: +-pi on the root rotation vector (any orientation is
// reachable from the start within that ball), the joint ranges elsewhere.
void variableBounds(const Model& model, double* lower, double* upper);

}  // namespace kinefit::internal
