// Mutable per-thread scratch for fitting one model: MuJoCo's mjData and preallocated buffers, so
// that objective evaluations never allocate.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "model/model.hpp"

namespace kinefit::internal {

using RowJacobian = Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>;

struct Workspace {
  explicit Workspace(const Model& model);

  std::unique_ptr<mjData, void (*)(mjData*)> data;
  Eigen::VectorXd qpos;        // (nq) the configuration being evaluated
  Eigen::VectorXd qpos_start;  // (nq) the configuration the variables are measured from
  Eigen::VectorXd grad_dof;    // (nv) gradient with respect to MuJoCo's tangent coordinates
  std::vector<RowJacobian> site_jac;  // per site id used by links: (3 x nv), else empty
};

// Runs the minimal pipeline needed for site positions and Jacobians at ws.qpos
// (mj_kinematics, then mj_comPos, which mj_jac* depend on).
void updateKinematics(const Model& model, Workspace& ws);

// The first half of updateKinematics: mj_kinematics alone, enough for site positions (a cost)
// but not for site Jacobians.
void updateSitePositions(const Model& model, Workspace& ws);

// Only what the link terms read, for the fast solver's evaluations: the link sites, every
// body's frame and every joint's anchor and axis (link_kinematics.hpp; mj_kinematics where the
// model needs it). Other sites, geoms and inertial frames keep whatever they held, so neither
// updateComPositions nor updateLinkJacobians may follow it: run updateSitePositions first.
void updateLinkSitePositions(const Model& model, Workspace& ws);

// The second half: mj_comPos, after updateSitePositions at the same ws.qpos, so that
// updateLinkJacobians can follow without recomputing the kinematics.
void updateComPositions(const Model& model, Workspace& ws);

// Fills ws.site_jac for every link site; requires updateKinematics first.
void updateLinkJacobians(const Model& model, Workspace& ws);

}  // namespace kinefit::internal
