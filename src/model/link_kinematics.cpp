#include "model/link_kinematics.hpp"

namespace kinefit::internal {

bool supportsLinkKinematics(const mjModel* m) {
  for (int b = 1; b < m->nbody; ++b) {
    if (m->body_mocapid[b] >= 0) return false;
  }
  return true;
}

void linkKinematics(const mjModel* m, mjData* d, const std::vector<int>& sites) {
  const mjtNum* qpos = d->qpos;
  mju_zero3(d->xpos);
  mju_unit4(d->xquat);
  mju_quat2Mat(d->xmat, d->xquat);
  for (int b = 1; b < m->nbody; ++b) {
    const int parent = m->body_parentid[b];
    mjtNum* xpos = d->xpos + 3 * b;
    mjtNum* xquat = d->xquat + 4 * b;
    // The body's frame before its joints: the parent's, moved by the body's offset.
    mjtNum offset[3];
    mju_rotVecMat(offset, m->body_pos + 3 * b, d->xmat + 9 * parent);
    mju_add3(xpos, d->xpos + 3 * parent, offset);
    mju_mulQuat(xquat, d->xquat + 4 * parent, m->body_quat + 4 * b);
    for (int j = m->body_jntadr[b]; j < m->body_jntadr[b] + m->body_jntnum[b]; ++j) {
      const int address = m->jnt_qposadr[j];
      mjtNum* anchor = d->xanchor + 3 * j;
      mjtNum* axis = d->xaxis + 3 * j;
      switch (m->jnt_type[j]) {
        case mjJNT_FREE:
          // The body's frame is the joint's coordinates in the world (its offset is ignored).
          mju_copy3(xpos, qpos + address);
          mju_copy4(xquat, qpos + address + 3);
          mju_normalize4(xquat);
          mju_copy3(anchor, xpos);
          mju_copy3(axis, m->jnt_axis + 3 * j);
          break;
        case mjJNT_BALL:
        case mjJNT_HINGE: {
          // Most joints sit at their body's origin: the anchor is the origin, nothing to turn.
          const mjtNum* at = m->jnt_pos + 3 * j;
          const bool at_origin = at[0] == 0 && at[1] == 0 && at[2] == 0;
          mjtNum along[3], local[4], rotated[4], back[3];
          if (at_origin) {
            mju_copy3(anchor, xpos);
          } else {
            mju_rotVecQuat(along, at, xquat);
            mju_add3(anchor, xpos, along);
          }
          mju_rotVecQuat(axis, m->jnt_axis + 3 * j, xquat);
          if (m->jnt_type[j] == mjJNT_HINGE) {
            mju_axisAngle2Quat(local, m->jnt_axis + 3 * j, qpos[address] - m->qpos0[address]);
          } else {
            mju_copy4(local, qpos + address);
            mju_normalize4(local);
          }
          mju_mulQuat(rotated, xquat, local);
          mju_copy4(xquat, rotated);
          // Turned about the anchor, not the body's origin: the anchor stays where it was.
          if (!at_origin) {
            mju_rotVecQuat(back, at, xquat);
            mju_sub3(xpos, anchor, back);
          }
          break;
        }
        case mjJNT_SLIDE: {
          mjtNum along[3];
          mju_rotVecQuat(along, m->jnt_pos + 3 * j, xquat);
          mju_add3(anchor, xpos, along);
          mju_rotVecQuat(axis, m->jnt_axis + 3 * j, xquat);
          mju_addToScl3(xpos, axis, qpos[address] - m->qpos0[address]);
          break;
        }
      }
    }
    mju_normalize4(xquat);
    mju_quat2Mat(d->xmat + 9 * b, xquat);
  }
  for (int site : sites) {
    const int body = m->site_bodyid[site];
    mjtNum offset[3];
    mju_rotVecMat(offset, m->site_pos + 3 * site, d->xmat + 9 * body);
    mju_add3(d->site_xpos + 3 * site, d->xpos + 3 * body, offset);
  }
}

}  // namespace kinefit::internal
