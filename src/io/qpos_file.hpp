// qpos trajectories of a model in files: the one reader behind `kinefit score`, `kinefit
// validate` and `--init` (kinefit's own qpos.csv and qpos.npy, and another tool's files with the
// same numbers), and qpos.csv's writer.
#pragma once

#include <string>

#include "model/model.hpp"
#include "kinefit/trajectory.hpp"
#include "kinefit/validate.hpp"

namespace kinefit::internal {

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

// qpos.csv's text, which readQposFile reads back bit for bit: header "frame,time,<qpos names>",
// one row per frame, time = frame / fps, values with 17 significant digits.
std::string qposCsv(const Model& model, const QposTrajectory& qpos, double fps);

// qpos.csv in pieces, for writing it as a long fit goes: the header line, and the rows of a block
// of frames whose first is first_frame (qposCsv is the header and the rows from frame 0).
std::string qposCsvHeader(const Model& model);
std::string qposCsvRows(const QposTrajectory& qpos, long long first_frame, double fps);

}  // namespace kinefit::internal
