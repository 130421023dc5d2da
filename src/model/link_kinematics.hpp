// Forward kinematics for the fast solver: only what its link terms read. mj_kinematics also
// places every geom, every site and every body's inertial frame, and at every evaluation of a
// fit those are thrown away. This computes, from qpos, each body's frame (xpos, xquat, xmat),
// each joint's anchor and axis (xanchor, xaxis) and the positions of the given sites, with
// MuJoCo's conventions (hinge and slide joints measured from qpos0, rotations about the
// joint's anchor), and leaves the rest of mjData alone.
#pragma once

#include <mujoco/mujoco.h>

#include <vector>

namespace kinefit::internal {

// The model has nothing linkKinematics cannot follow (mocap bodies); otherwise callers use
// mj_kinematics.
bool supportsLinkKinematics(const mjModel* m);

// d->qpos -> body frames, joint anchors and axes, and site_xpos of sites. Needs
// supportsLinkKinematics(m).
void linkKinematics(const mjModel* m, mjData* d, const std::vector<int>& sites);

}  // namespace kinefit::internal
