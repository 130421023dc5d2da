#include "model/motion_axes.hpp"

namespace kinefit::internal {

bool dofTurns(const mjModel* m, int dof) {
  const int joint = m->dof_jntid[dof];
  switch (m->jnt_type[joint]) {
    case mjJNT_HINGE:
    case mjJNT_BALL:
      return true;
    case mjJNT_FREE:
      return dof - m->jnt_dofadr[joint] >= 3;
    default:
      return false;
  }
}

void dofMotionAxes(const mjModel* m, const mjData* d, const std::vector<int>& dofs, Eigen::Matrix3Xd* axis,
                   Eigen::Matrix3Xd* anchor) {
  for (size_t k = 0; k < dofs.size(); ++k) {
    const int dof = dofs[k];
    const int joint = m->dof_jntid[dof];
    const int type = m->jnt_type[joint];
    const Eigen::Index column = static_cast<Eigen::Index>(k);
    if (type == mjJNT_HINGE || type == mjJNT_SLIDE) {
      axis->col(column) = Eigen::Map<const Eigen::Vector3d>(d->xaxis + 3 * joint);
      anchor->col(column) = Eigen::Map<const Eigen::Vector3d>(d->xanchor + 3 * joint);
      continue;
    }
    int index = dof - m->jnt_dofadr[joint];
    if (type == mjJNT_FREE && index < 3) {
      axis->col(column) = Eigen::Vector3d::Unit(index);
      continue;
    }
    if (type == mjJNT_FREE) index -= 3;
    const mjtNum* xmat = d->xmat + 9 * m->jnt_bodyid[joint];  // row-major: column index
    axis->col(column) = Eigen::Vector3d(xmat[index], xmat[3 + index], xmat[6 + index]);
    anchor->col(column) = Eigen::Map<const Eigen::Vector3d>(d->xanchor + 3 * joint);
  }
}

}  // namespace kinefit::internal
