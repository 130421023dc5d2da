// OpenSim storage files (.mot, .sto): the joint angles OpenSim's inverse kinematics writes, read
// for `kinefit compare`. kinefit's own `--export mot` writes the same format (motion_export.hpp).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace kinefit::internal {

struct StorageTable {
  std::string source;                // the file, for messages
  std::vector<std::string> columns;  // labels, "time" first
  Eigen::MatrixXd values;            // rows x columns, as written (degrees when in_degrees)
  bool in_degrees = false;           // the header's inDegrees=yes; OpenSim reads radians without it
  bool declares_units = false;       // the header has an inDegrees line

  int rows() const { return static_cast<int>(values.rows()); }
  // The column's index, or -1.
  int column(const std::string& label) const;
};

// Reads a storage file: header lines up to "endheader" (inDegrees=yes|no, and nRows / nColumns,
// which must then match the table), one line of column labels (tabs, or else spaces, between
// them; the first is "time"), then one row of numbers per line. Throws kinefit::Error, one line
// naming the file and line and what was expected, for anything else: no such file, no
// endheader, repeated or missing labels, ragged rows, cells that are not finite numbers, no rows.
StorageTable readStorageFile(const std::string& path);

// The same from text already in memory; source names it in messages.
StorageTable parseStorageText(const std::string& text, const std::string& source);

}  // namespace kinefit::internal
