// From a keypoint file on disk to the sequence a fit uses: read with the layout's names and
// aliases, drop low-confidence points, select frames, add the layout's virtual keypoints, rotate
// the up axis to +z and convert to metres. Shared by fit, validate and score.
#pragma once

#include <string>

#include "kinefit/keypoints.hpp"
#include "io/keypoint_io.hpp"
#include "model/model.hpp"

namespace kinefit {

struct KeypointInputOptions {
  std::string format = "auto";  // auto | txt | npy | csv | trc
  std::string up = "z";         // the input's up axis
  std::string units = "auto";   // m | cm | mm | auto (the file's own units, else guessed)
  double fps = 0;               // 0: the file's rate if it has one, else 30
  double min_confidence = 0;    // keypoints with a lower confidence are missing
  std::string frames;           // "A:B" (0-based, B excluded), empty = all
};

struct KeypointInput {
  KeypointSequence keypoints;  // frames x layout keypoints (virtual ones included), z up, metres
  double metres_per_unit = 1;  // the conversion applied
  std::string units;           // "m", "cm", "mm" or the factor, for reports
  int dropped_low_confidence = 0;
};

// Parses "auto", "txt", "npy", "csv" or "trc"; throws kinefit::Error listing them.
KeypointFormat parseKeypointFormat(const std::string& text);

// Metres per input unit guessed from the data: human links are 0.05-0.6 m, so a median link of
// tens or hundreds of units means centimetres or millimetres.
double guessMetresPerUnit(const Model& model, const KeypointSequence& keypoints);

// Reads and prepares path for model (whose layout decides names and virtual keypoints).
KeypointInput loadKeypoints(const Model& model, const std::string& path, const KeypointInputOptions& options);

}  // namespace kinefit
