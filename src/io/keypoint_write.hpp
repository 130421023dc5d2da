// Writing keypoint sequences in kinefit's input formats (for `kinefit synth` and round trips).
#pragma once

#include <string>
#include <vector>

#include "kinefit/keypoints.hpp"

namespace kinefit {

// Writes by extension: .csv (header "<name>_x,<name>_y,<name>_z" per keypoint, one row per
// frame), .npy (F x J x 3 float64), anything else the reference text layout (F*J rows of
// "x y z"). Missing keypoints are written as nan. Atomic: temporary file, then rename.
void writeKeypoints(const std::string& path, const KeypointSequence& keypoints,
                    const std::vector<std::string>& names);

}  // namespace kinefit
