// How each degree of freedom moves a point, from mj_kinematics' results alone: a rotation about
// a world axis through an anchor, or a translation along a world direction. A point p then
// moves by axis x (p - anchor) or by axis per unit of the dof's velocity, which is the column
// of p's Jacobian that mj_jac would give after mj_comPos; the difference of two points on the
// same side of a rotation moves by axis x (p - q), with no anchor at all. The fast solver
// assembles its link terms from these instead of per-site Jacobians, which leaves out
// mj_comPos and mj_jacSite (docs/decisions/2026-12-15-motion-axes.md).
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <vector>

namespace kinefit::internal {

// The dof turns (a hinge, a ball's or a free joint's rotational dofs) rather than slides.
bool dofTurns(const mjModel* m, int dof);

// For each of dofs (column k: dofs[k]) its world axis and, for a turning dof, a point on it
// (for a sliding one the anchor is left alone). Needs mj_kinematics at the pose. A ball's and a
// free joint's rotational dofs turn about the axes of their body's frame, a free joint's first
// three slide along the world's, as in MuJoCo's motion subspaces.
void dofMotionAxes(const mjModel* m, const mjData* d, const std::vector<int>& dofs, Eigen::Matrix3Xd* axis,
                   Eigen::Matrix3Xd* anchor);

}  // namespace kinefit::internal
