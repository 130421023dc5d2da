// The starting pose of a fit's first frame (the paper's supplementary E: the fit depends on the
// initial guess, so a user may choose it): a qpos row from a file or a keyframe of the model.
#pragma once

#include <Eigen/Core>
#include <string>

#include "model/model.hpp"

namespace kinefit::internal {

// Reads a starting pose (nq) from spec, tried in this order:
//  - "file.xml#name": the key called name in a MuJoCo keyframe file
//    (<mujoco><keyframe><key name=.. qpos=".."/></keyframe></mujoco>, a whole MJCF works too);
//  - an existing file: a .npy or .csv qpos trajectory as readQposFile reads it (its first
//    frame), or .xml (its first key);
//  - the name of a keyframe of the model itself (<keyframe> in its MJCF).
// The root quaternion is normalised. Throws kinefit::Error for a joint outside its range (naming
// the joint and the range in degrees and radians), a qpos of another length, and for a spec that
// is neither a file nor a keyframe (listing the model's keyframes).
Eigen::VectorXd readInitialPose(const Model& model, const std::string& spec);

// Checks a qpos row (nq) against the model and returns it with the root quaternion normalised;
// source names the row in messages. Throws kinefit::Error as readInitialPose does.
Eigen::VectorXd checkedPose(const Model& model, const Eigen::VectorXd& qpos, const std::string& source);

}  // namespace kinefit::internal
