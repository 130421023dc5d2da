// From a keypoint file or array to the sequence a fit uses: read with the layout's names and
// aliases, drop low-confidence points, select frames, add the layout's virtual keypoints, rotate
// the up axis to +z and convert to metres. Behind kinefit::readKeypoints and prepareKeypoints.
#pragma once

#include <string>

#include "kinefit/keypoints.hpp"
#include "io/keypoint_io.hpp"
#include "model/model.hpp"

namespace kinefit::internal {

// Metres per input unit guessed from the data: human links are 0.05-0.6 m, so a median link of
// tens or hundreds of units means centimetres or millimetres.
double guessMetresPerUnit(const Model& model, const KeypointSequence& keypoints);

// Reads and prepares path for model (whose layout decides names and virtual keypoints).
KeypointInput loadKeypoints(const Model& model, const std::string& path, const KeypointOptions& options);

// Prepares keypoints as read (frames x the layout's input keypoints, the file's axes and units).
KeypointInput prepareKeypoints(const Model& model, KeypointSequence raw, const KeypointOptions& options);

}  // namespace kinefit::internal
