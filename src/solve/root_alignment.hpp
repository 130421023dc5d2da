// A starting orientation for the root when nothing better is known (the first frame started from
// the rest pose): the rotation that best aligns the model's sites with the keypoints.
#pragma once

#include <Eigen/Core>

#include "kinefit/keypoints.hpp"
#include "model/model.hpp"
#include "model/workspace.hpp"

namespace kinefit::internal {

// Replaces the root quaternion of qpos by the rotation that best maps the model's directions
// from the root site to each mapped site (joints as in qpos) onto the keypoints' directions from
// the root keypoint in this frame: weighted Kabsch, weight 1 / (1 + joints between the root and
// the site), so the trunk, which the root carries alone, decides and the limbs barely count.
// Leaves qpos unchanged when fewer than two directions are present or they are collinear.
void alignRootOrientation(const Model& model, Workspace& ws, const KeypointSequence& keypoints, int frame,
                          Eigen::VectorXd* qpos);

}  // namespace kinefit::internal
