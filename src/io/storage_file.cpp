#include "io/storage_file.hpp"

#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "kinefit/error.hpp"
#include "util/atomic_file.hpp"
#include "util/text.hpp"

namespace kinefit::internal {

namespace {

// Cells split at tabs when the line has any (OpenSim's own separator, which lets a label hold a
// space), else at runs of spaces.
std::vector<std::string> storageCells(const std::string& line) {
  if (line.find('\t') != std::string::npos) {
    std::vector<std::string> cells = splitCells(line, '\t');
    while (!cells.empty() && cells.back().empty()) cells.pop_back();  // a trailing tab
    return cells;
  }
  std::vector<std::string> cells;
  std::istringstream in(line);
  for (std::string cell; in >> cell;) cells.push_back(cell);
  return cells;
}

// A header line "key=value": the key lower-cased, the value trimmed; false for other lines (the
// first line of a storage file is its name).
bool headerEntry(const std::string& line, std::string* key, std::string* value) {
  const size_t equals = line.find('=');
  if (equals == std::string::npos) return false;
  *key = lowercase(trim(line.substr(0, equals)));
  *value = trim(line.substr(equals + 1));
  return true;
}

// A declared count (nRows, nColumns): a whole number >= 0.
long declaredCount(const std::string& where, const std::string& key, const std::string& value) {
  double number = 0;
  if (!parseNumber(value, &number) || !(number >= 0) || number != std::floor(number) || number > 1e9) {
    throw Error(where + key + "=" + printableCell(value) + " is not a count");
  }
  return static_cast<long>(number);
}

}  // namespace

int StorageTable::column(const std::string& label) const {
  for (size_t c = 0; c < columns.size(); ++c) {
    if (columns[c] == label) return static_cast<int>(c);
  }
  return -1;
}

StorageTable parseStorageText(const std::string& text, const std::string& source) {
  StorageTable table;
  table.source = source;
  auto at = [&](int line) { return source + ":" + std::to_string(line) + ": "; };

  std::istringstream in(text);
  std::string line;
  int number = 0;
  long declared_rows = -1, declared_columns = -1;
  bool ended = false;
  while (!ended && std::getline(in, line)) {
    ++number;
    if (number == 1 && line.compare(0, 3, "\xEF\xBB\xBF") == 0) line.erase(0, 3);
    const std::string entry = trim(line);
    if (lowercase(entry) == "endheader") {
      ended = true;
      break;
    }
    std::string key, value;
    if (!headerEntry(entry, &key, &value)) continue;
    if (key == "indegrees") {
      const std::string answer = lowercase(value);
      if (answer != "yes" && answer != "no") {
        throw Error(at(number) + "inDegrees=" + printableCell(value) + "; expected yes or no");
      }
      table.in_degrees = answer == "yes";
      table.declares_units = true;
    } else if (key == "nrows") {
      declared_rows = declaredCount(at(number), "nRows", value);
    } else if (key == "ncolumns") {
      declared_columns = declaredCount(at(number), "nColumns", value);
    }
  }
  if (!ended) {
    throw Error(source + ": no 'endheader' line; expected an OpenSim storage file (.mot or .sto): header lines, "
                         "endheader, column labels, then rows of numbers");
  }

  // The labels: the first line after the header that holds anything.
  while (std::getline(in, line)) {
    ++number;
    if (!trim(line).empty()) break;
  }
  const int label_line = number;
  table.columns = storageCells(line);
  if (table.columns.empty()) {
    throw Error(source + ": no column labels after endheader (line " + std::to_string(number) + ")");
  }
  if (lowercase(table.columns[0]) != "time") {
    throw Error(at(label_line) + "the first column is '" + printableCell(table.columns[0]) +
                "'; expected 'time' (OpenSim storage column labels)");
  }
  std::map<std::string, size_t> seen;
  for (size_t c = 0; c < table.columns.size(); ++c) {
    const std::string& label = table.columns[c];
    if (label.empty()) throw Error(at(label_line) + "column " + std::to_string(c + 1) + " has no label");
    const auto [it, inserted] = seen.emplace(label, c);
    if (!inserted) {
      throw Error(at(label_line) + "column '" + printableCell(label) + "' appears twice (columns " +
                  std::to_string(it->second + 1) + " and " + std::to_string(c + 1) + ")");
    }
  }
  if (declared_columns >= 0 && declared_columns != static_cast<long>(table.columns.size())) {
    throw Error(at(label_line) + std::to_string(table.columns.size()) + " column labels but the header says nColumns " +
                std::to_string(declared_columns));
  }

  const size_t ncolumns = table.columns.size();
  std::vector<double> values;
  long rows = 0;
  while (std::getline(in, line)) {
    ++number;
    if (trim(line).empty()) continue;
    const std::vector<std::string> cells = storageCells(line);
    if (cells.size() != ncolumns) {
      throw Error(at(number) + std::to_string(cells.size()) + " values; expected " + std::to_string(ncolumns) +
                  " (one per column label)");
    }
    for (size_t c = 0; c < ncolumns; ++c) {
      double value = 0;
      if (!parseNumber(cells[c], &value) || !std::isfinite(value)) {
        throw Error(at(number) + "column '" + printableCell(table.columns[c]) + "' holds '" + printableCell(cells[c]) +
                    "'; expected a finite number");
      }
      values.push_back(value);
    }
    ++rows;
  }
  if (in.bad()) throw Error(source + ": read error");
  if (rows == 0) {
    throw Error(source + ": no rows of numbers after the column labels (line " + std::to_string(label_line) + ")");
  }
  if (declared_rows >= 0 && declared_rows != rows) {
    throw Error(source + ": " + std::to_string(rows) + " rows but the header says nRows " + std::to_string(declared_rows) +
                " (a file cut short?)");
  }
  table.values = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      values.data(), rows, static_cast<Eigen::Index>(ncolumns));
  return table;
}

StorageTable readStorageFile(const std::string& path) { return parseStorageText(readWholeFile(path), path); }

}  // namespace kinefit::internal
