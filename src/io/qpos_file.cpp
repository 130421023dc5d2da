#include "io/qpos_file.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <vector>

#include "kinefit/error.hpp"
#include "util/npy.hpp"
#include "util/text.hpp"

namespace kinefit::internal {
namespace fs = std::filesystem;

namespace {

struct Line {
  int number = 0;  // 1-based, as an editor shows it
  std::string text;
};

// The non-blank lines of a text file. A UTF-8 byte-order mark is dropped: spreadsheets write one,
// and it would otherwise become part of the first header name.
std::vector<Line> readLines(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open for reading (permissions?)");
  std::vector<Line> lines;
  std::string text;
  for (int number = 1; std::getline(in, text); ++number) {
    if (number == 1 && text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);
    if (!trim(text).empty()) lines.push_back({number, text});
  }
  if (in.bad()) throw Error(path + ": read error");
  return lines;
}

std::string lineOf(const std::string& path, int number) { return path + ":" + std::to_string(number) + ": "; }

// "model NAME has nq N", the phrase every nq mismatch uses.
std::string modelNq(const Model& model) { return "model " + model.name + " has nq " + std::to_string(model.mj->nq); }

// Columns that number the frames rather than hold qpos: qposCsv writes frame and time, and other
// tools write an index (pandas' reset_index().to_csv).
bool isFrameColumn(const std::string& name) {
  const std::string lower = lowercase(name);
  return lower == "frame" || lower == "time" || lower == "index";
}

// How the cells of every row map onto a frame's qpos, read from the first line.
struct CsvColumns {
  bool has_header = false;
  std::vector<std::string> header;  // the names, when has_header
  std::vector<std::string> labels;  // per cell, for messages: "column 'root_x'" or "column 3"
  std::vector<int> target;          // per cell: the qpos index it fills, or -1 (frame, time, index)
  int time_cell = -1;               // the cell of the time column, or -1
};

bool allNumbers(const std::vector<std::string>& cells) {
  double value = 0;
  for (const std::string& cell : cells) {
    if (!parseNumber(cell, &value)) return false;
  }
  return true;
}

void requireUniqueNames(const std::string& where, const std::vector<std::string>& header) {
  std::map<std::string, size_t> first;
  for (size_t c = 0; c < header.size(); ++c) {
    const std::string key = isFrameColumn(header[c]) ? lowercase(header[c]) : header[c];
    const auto [it, inserted] = first.emplace(key, c);
    if (!inserted && !header[c].empty()) {
      throw Error(where + "column '" + header[c] + "' appears twice (columns " + std::to_string(it->second + 1) +
                  " and " + std::to_string(c + 1) + ")");
    }
  }
}

// A header that names the model's qpos: each column goes to its name's index; every qpos must be
// there, and any other name means a trajectory of another model (or a typo), never a guess.
void assignByName(const std::string& where, const Model& model, CsvColumns* columns) {
  const std::vector<std::string> qpos_names = model.qposNames();
  std::map<std::string, int> index;
  for (size_t i = 0; i < qpos_names.size(); ++i) index[qpos_names[i]] = static_cast<int>(i);
  std::vector<char> seen(qpos_names.size(), 0);
  std::vector<std::string> extra;
  for (size_t c = 0; c < columns->header.size(); ++c) {
    const std::string& name = columns->header[c];
    const auto it = index.find(name);
    if (it != index.end()) {
      seen[it->second] = 1;
      columns->target[c] = it->second;
    } else if (!isFrameColumn(name)) {
      extra.push_back(name.empty() ? "(empty name, column " + std::to_string(c + 1) + ")" : name);
    }
  }
  if (!extra.empty()) {
    throw Error(where + std::to_string(extra.size()) + " column(s) are not qpos of model " + model.name + " (nq " +
                std::to_string(qpos_names.size()) + "): " + nameList(extra) + "; is this a trajectory of another model?");
  }
  std::vector<std::string> missing;
  for (size_t i = 0; i < qpos_names.size(); ++i) {
    if (!seen[i]) missing.push_back(qpos_names[i]);
  }
  if (!missing.empty()) {
    throw Error(where + "missing " + std::to_string(missing.size()) + " qpos column(s) of model " + model.name + ": " +
                nameList(missing));
  }
}

// No header, or one that names none of the model's qpos (another tool's names): the cells that
// are not frame/time/index columns are the nq values in MuJoCo's qpos order.
void assignByPosition(const std::string& where, const Model& model, CsvColumns* columns) {
  const int nq = model.mj->nq;
  int values = 0;
  for (size_t c = 0; c < columns->target.size(); ++c) {
    if (columns->has_header && isFrameColumn(columns->header[c])) continue;
    columns->target[c] = values++;
  }
  if (values == nq) return;
  const int skipped = static_cast<int>(columns->target.size()) - values;
  throw Error(where + "has " + std::to_string(values) + " qpos columns" +
              (skipped ? " after " + std::to_string(skipped) + " frame/time column(s)" : std::string()) + ", " +
              modelNq(model) + " (" + model.mjcf_path + "); " +
              (columns->has_header ? "the header names none of its qpos, so columns are read in qpos order"
                                   : "without a header every column is a qpos value") +
              "; expected a header \"frame,time,<" + std::to_string(nq) + " qpos names>\" as kinefit writes");
}

CsvColumns csvColumns(const std::string& path, const Line& first, const Model& model) {
  CsvColumns columns;
  const std::vector<std::string> cells = splitCells(first.text, ',');
  const std::string where = lineOf(path, first.number);
  columns.has_header = !allNumbers(cells);
  columns.target.assign(cells.size(), -1);
  for (size_t c = 0; c < cells.size(); ++c) {
    columns.labels.push_back(columns.has_header ? "column '" + printableCell(cells[c]) + "'"
                                                : "column " + std::to_string(c + 1));
  }
  if (!columns.has_header) {
    assignByPosition(where, model, &columns);
    return columns;
  }
  columns.header = cells;
  requireUniqueNames(where, cells);
  const std::vector<std::string> qpos_names = model.qposNames();
  bool names_qpos = false;
  for (size_t c = 0; c < cells.size(); ++c) {
    names_qpos = names_qpos || std::find(qpos_names.begin(), qpos_names.end(), cells[c]) != qpos_names.end();
    if (lowercase(cells[c]) == "time") columns.time_cell = static_cast<int>(c);
  }
  if (names_qpos) {
    assignByName(where, model, &columns);
  } else {
    assignByPosition(where, model, &columns);
  }
  // A qpos that happens to be called "time" is a qpos, not the clock.
  if (columns.time_cell >= 0 && columns.target[columns.time_cell] >= 0) columns.time_cell = -1;
  return columns;
}

QposFile readQposCsv(const std::string& path, const Model& model) {
  const std::vector<Line> lines = readLines(path);
  const int nq = model.mj->nq;
  if (lines.empty()) {
    throw Error(path + ": empty file, expected a header \"frame,time,<" + std::to_string(nq) +
                " qpos names>\" and one row per frame");
  }
  const CsvColumns columns = csvColumns(path, lines[0], model);
  const size_t first = columns.has_header ? 1 : 0;
  if (lines.size() == first) throw Error(path + ": no data rows after the header");

  QposFile file;
  file.qpos.resize(static_cast<Eigen::Index>(lines.size() - first), nq);
  std::vector<double> times;
  for (size_t r = first; r < lines.size(); ++r) {
    const std::vector<std::string> cells = splitCells(lines[r].text, ',');
    const std::string where = lineOf(path, lines[r].number);
    if (cells.size() != columns.target.size()) {
      throw Error(where + std::to_string(cells.size()) + " cells, the " + (columns.has_header ? "header" : "first row") +
                  " has " + std::to_string(columns.target.size()));
    }
    for (size_t c = 0; c < cells.size(); ++c) {
      double value = 0;
      if (!parseNumber(cells[c], &value)) {
        throw Error(where + columns.labels[c] + ": '" + printableCell(cells[c]) + "' is not a number");
      }
      if (!std::isfinite(value)) throw Error(where + columns.labels[c] + " is not finite (" + printableCell(cells[c]) + ")");
      if (columns.target[c] >= 0) file.qpos(static_cast<Eigen::Index>(r - first), columns.target[c]) = value;
      if (static_cast<int>(c) == columns.time_cell) times.push_back(value);
    }
  }
  if (times.size() >= 2) file.time_step = (times.back() - times.front()) / static_cast<double>(times.size() - 1);
  return file;
}

QposFile readQposNpy(const std::string& path, const Model& model) {
  const NpyArray array = readNpy(path);
  const size_t nq = static_cast<size_t>(model.mj->nq);
  const std::string expected = "; expected (frames x " + std::to_string(nq) + ") or (" + std::to_string(nq) + ")";
  if (array.shape.size() != 1 && array.shape.size() != 2) {
    throw Error(path + ": shape " + shapeText(array.shape) + ", " + modelNq(model) + expected);
  }
  const bool one_frame = array.shape.size() == 1;
  const size_t columns = array.shape.back();
  if (columns != nq) {
    throw Error(path + ": shape " + shapeText(array.shape) + " has " + std::to_string(columns) +
                (one_frame ? " values, " : " columns, ") + modelNq(model) + " (" + model.mjcf_path + ")" + expected);
  }
  const size_t frames = one_frame ? 1 : array.shape[0];
  if (frames == 0) throw Error(path + ": shape " + shapeText(array.shape) + " has no frames");
  QposFile file;
  file.qpos.resize(static_cast<Eigen::Index>(frames), static_cast<Eigen::Index>(nq));
  const std::vector<std::string> names = model.qposNames();
  for (size_t i = 0; i < array.data.size(); ++i) {
    if (!std::isfinite(array.data[i])) {
      throw Error(path + ": frame " + std::to_string(i / nq) + ", " + names[i % nq] + " is not finite");
    }
    file.qpos.data()[i] = array.data[i];
  }
  return file;
}

}  // namespace

QposFile readQposFile(const std::string& path, const Model& model) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) throw Error(path + ": no such file (expected a qpos .csv or .npy)");
  if (fs::is_directory(status)) throw Error(path + ": is a folder, expected a qpos .csv or .npy file");
  const std::string extension = lowerExtension(path);
  if (extension == ".npy") return readQposNpy(path, model);
  if (extension == ".csv") return readQposCsv(path, model);
  throw Error(path + ": unknown qpos file type '" + extension +
              "'; expected .csv (as kinefit writes qpos.csv) or .npy (frames x nq)");
}

std::string qposCsvHeader(const Model& model) {
  std::string text = "frame,time";
  for (const std::string& name : model.qposNames()) text += "," + name;
  return text + "\n";
}

std::string qposCsvRows(const QposTrajectory& qpos, long long first_frame, double fps) {
  std::string text;
  char number[40];
  for (Eigen::Index r = 0; r < qpos.rows(); ++r) {
    const long long f = first_frame + r;
    std::snprintf(number, sizeof number, "%lld,%.6f", f, f / fps);
    text += number;
    for (Eigen::Index k = 0; k < qpos.cols(); ++k) {
      std::snprintf(number, sizeof number, ",%.17g", qpos(r, k));
      text += number;
    }
    text += "\n";
  }
  return text;
}

std::string qposCsv(const Model& model, const QposTrajectory& qpos, double fps) {
  return qposCsvHeader(model) + qposCsvRows(qpos, 0, fps);
}

}  // namespace kinefit::internal
