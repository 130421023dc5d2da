// Which scalar joints a layout's link vectors can see. Found once when a model is loaded
// (Model::observable_joints); the fast solver fits only these, the synthetic motion moves only these.
#pragma once

#include <vector>

#include "model/model.hpp"

namespace kinefit::internal {

// Which scalar joints the layout's link vectors can see: moving the joint changes at least one
// link direction at the rest pose or at a bent reference pose. Joints beyond the last keypoint of
// a chain (forearm twist without a hand keypoint, toes) are invisible and stay at rest.
std::vector<int> observableJoints(const Model& model);

}  // namespace kinefit::internal
