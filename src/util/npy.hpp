// Reading and writing NumPy .npy arrays (format versions 1.0-3.0, little-endian float32/float64,
// C order), enough for keypoint input and qpos output without a numpy dependency.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace kinefit::internal {

struct NpyArray {
  std::vector<size_t> shape;
  std::vector<double> data;  // C order, converted to double whatever the file's dtype
};

// Reads an .npy file; throws kinefit::Error naming the file and the problem for anything else
// (bad magic, Fortran order, big-endian or non-float dtype, truncated data).
NpyArray readNpy(const std::string& path);

// A shape as messages show it: "(3 x 52)", "(35)", "()".
std::string shapeText(const std::vector<size_t>& shape);

// Writes a float64 C-order .npy file (format 1.0) that numpy.load reads; data.size() must equal
// the product of shape. Writes to a temporary name and renames, so no partial file is left.
void writeNpy(const std::string& path, const std::vector<size_t>& shape, const std::vector<double>& data);

}  // namespace kinefit::internal
