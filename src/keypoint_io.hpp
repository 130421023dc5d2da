// Reading keypoint files (reference text layout, NPY, CSV) and bringing them into kinefit's world
// frame (metres, z up).
#pragma once

#include <string>
#include <vector>

#include "keypoints.hpp"

namespace kinefit {

enum class KeypointFormat { Auto, Text, Npy, Csv };

struct KeypointReadOptions {
  KeypointFormat format = KeypointFormat::Auto;  // Auto: by extension (.txt .npy .csv), else text
  int keypoints = 0;                             // J, the layout's keypoint count (required)
  std::vector<std::string> names;                // the layout's keypoint names, for CSV headers
  double fps = 30.0;
};

// Reads a keypoint file into frames x J x 3, unconverted (the file's own axes and units).
// Formats:
//  - text: F*J rows of "x y z" (whitespace or comma separated, '#' comments and blank lines
//    ignored), the reference tool's layout; a row count not divisible by J is an error.
//  - npy: float32/float64, shape F x J x 3 (or F x J x 4 with a confidence last column).
//  - csv: a header row, then one row per frame. Header either "<name>_x,<name>_y,<name>_z" per
//    keypoint (any order, matched case-insensitively to options.names, optional "<name>_c",
//    "_conf" or "_confidence" confidence columns; "frame"/"time" and other columns ignored), or,
//    when no column names a layout keypoint, optional leading "frame"/"time"/"index" columns and
//    then exactly 3*J value columns, x y z per keypoint in layout order (no confidence).
// Empty cells and "nan" are missing keypoints; a NaN confidence also makes its keypoint missing,
// a negative one is an error. Throws kinefit::Error naming file and line.
KeypointSequence readKeypoints(const std::string& path, const KeypointReadOptions& options);

// Parses an up-axis name: "x", "+x", "-x", "y", "-y", "z", "-z" (case-insensitive).
// Returns the axis index 0..2 and sign +-1; throws kinefit::Error for anything else.
void parseUpAxis(const std::string& text, int* axis, int* sign);

// Metres per input unit for "m", "cm", "mm" (or "auto", which returns 0 so the caller can
// decide from the data); throws kinefit::Error for anything else.
double parseUnits(const std::string& text);

// Rotates the sequence so that the given input axis becomes +z (a proper rotation, det +1: for +a
// the cyclic permutation, e.g. +y maps (x, y, z) to (z, x, y); -x, -y, -z map it to (z, y, -x),
// (x, z, -y), (x, -y, -z)) and multiplies by metres_per_unit (> 0). NaNs stay NaN.
void toWorldFrame(KeypointSequence& sequence, int up_axis, int up_sign, double metres_per_unit);

}  // namespace kinefit
