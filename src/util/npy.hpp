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

// An .npy file's header, read and checked (dtype, C order, the file holds all the data).
struct NpyHeader {
  std::vector<size_t> shape;
  int item_size = 8;       // 4 (float32) or 8 (float64)
  size_t data_offset = 0;  // bytes before the first value
  size_t count = 0;        // values, the product of shape
};

// Reads the header of an .npy file without its data; throws kinefit::Error as readNpy does.
NpyHeader readNpyHeader(const std::string& path);

// Values [first, first + count) of the array in C order, converted to double; for reading a
// large array a block of rows at a time.
std::vector<double> readNpyValues(const std::string& path, const NpyHeader& header, size_t first, size_t count);

// Reads an .npy file; throws kinefit::Error naming the file and the problem for anything else
// (bad magic, Fortran order, big-endian or non-float dtype, truncated data).
NpyArray readNpy(const std::string& path);

// A shape as messages show it: "(3 x 52)", "(35)", "()".
std::string shapeText(const std::vector<size_t>& shape);

// A float64 C-order .npy file's header (numpy.save's, padded to 64 bytes) for shape, and the
// little-endian bytes of count values, for writing an array a block of rows at a time.
std::string npyHeader(const std::vector<size_t>& shape);
std::string npyData(const double* values, size_t count);

// The bytes of a float64 C-order .npy file (format 1.0) with numpy.save's header; data.size()
// must equal the product of shape.
std::string npyBytes(const std::vector<size_t>& shape, const std::vector<double>& data);

// Writes a float64 C-order .npy file (format 1.0) that numpy.load reads; data.size() must equal
// the product of shape. Writes to a temporary name and renames, so no partial file is left.
void writeNpy(const std::string& path, const std::vector<size_t>& shape, const std::vector<double>& data);

}  // namespace kinefit::internal
