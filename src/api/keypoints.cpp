// Reading and preparing keypoints (kinefit/keypoints.hpp).
#include "kinefit/keypoints.hpp"

#include <utility>

#include "io/keypoint_input.hpp"

namespace kinefit {

KeypointInput readKeypoints(const Model& model, const std::string& path, const KeypointOptions& options) {
  return internal::loadKeypoints(model.impl(), path, options);
}

KeypointInput prepareKeypoints(const Model& model, KeypointSequence raw, const KeypointOptions& options) {
  return internal::prepareKeypoints(model.impl(), std::move(raw), options);
}

}  // namespace kinefit
