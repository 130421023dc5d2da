// Reading a qpos trajectory of a model from a file, the one reader behind `kinefit score`,
// `kinefit validate` and `--init`: kinefit's own qpos.csv and qpos.npy (fit_output.hpp) and
// another tool's files with the same numbers.
#pragma once

#include <string>

#include "model/model.hpp"
#include "kinefit/trajectory.hpp"

namespace kinefit {

struct QposFile {
  QposTrajectory qpos;    // frames x nq, every value finite
  double time_step = 0;   // [s] (last time - first time) / (frames - 1) from a time column; 0 without one
};

// Reads path by its extension:
//  - .csv: an optional header, then one row per frame. A header that names any of the model's
//    qpos (Model::qposNames, as qposCsv writes them) must name every one of them, in any order,
//    and nothing else but "frame", "time" and "index" columns; a header that names none of them,
//    or no header, means the non-frame/time/index columns are the nq values in qpos order.
//    Every cell of every row must be a finite number.
//  - .npy: float32/float64 of shape (frames x nq), or (nq) for one frame.
// Throws kinefit::Error, one line naming the file and its line (csv) or frame (npy) and what was
// expected, for anything else: no such file, empty, ragged rows, non-numeric or non-finite cells,
// another model's columns or nq, another dtype or shape.
QposFile readQposFile(const std::string& path, const Model& model);

}  // namespace kinefit
