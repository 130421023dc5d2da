#include "io/keypoint_io.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <memory>

#include "kinefit/error.hpp"
#include "util/npy.hpp"
#include "util/text.hpp"

namespace kinefit::internal {
namespace {

namespace fs = std::filesystem;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string where(const std::string& path, size_t line) { return path + ":" + std::to_string(line); }

void requireRegularFile(const std::string& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) throw Error(path + ": no such file");
  if (fs::is_directory(status)) throw Error(path + ": is a directory, expected a keypoint file");
}

struct Line {
  size_t number;  // 1-based, as an editor shows it
  std::string text;
};

// The lines of a text file that hold content, found in one pass over the file and read back a
// range at a time, so that a long file need not be held in memory. keep(line) turns a raw line
// (without its '\n'; a UTF-8 BOM, which spreadsheet exports write, removed from the first) into
// the text a reader sees, or "" for a line that holds no content.
class LineFile {
 public:
  using Keep = std::string (*)(const std::string& raw);

  LineFile(const std::string& path, Keep keep) : path_(path), keep_(keep) {
    requireRegularFile(path);
    std::ifstream in = open();
    std::string raw;
    size_t offset = 0;
    for (size_t number = 1; std::getline(in, raw); ++number) {
      const size_t length = raw.size() + (in.eof() ? 0 : 1);
      if (number == 1) {
        first_line_ = raw;
        if (raw.compare(0, 3, "\xEF\xBB\xBF") == 0) {
          raw.erase(0, 3);
          bom_ = 3;
        }
      }
      if (!keep_(raw).empty()) {
        if (count_ % kGroup == 0) marks_.push_back({offset, number});
        ++count_;
      }
      offset += length;
    }
    if (in.bad()) throw Error(path + ": read error");
    if (offset == 0) throw Error(path + ": file is empty, expected keypoints");
  }

  size_t count() const { return count_; }
  // The first line as it is in the file (BOM included), for recognising other formats.
  const std::string& firstLine() const { return first_line_; }

  // Content lines [first, last) (0-based among the content lines).
  std::vector<Line> lines(size_t first, size_t last) const {
    std::vector<Line> result;
    if (first >= last) return result;
    result.reserve(last - first);
    std::ifstream in = open();
    const Mark& mark = marks_[first / kGroup];
    in.seekg(static_cast<std::streamoff>(mark.offset));
    size_t index = first / kGroup * kGroup;
    std::string raw;
    for (size_t number = mark.number; index < last && std::getline(in, raw); ++number) {
      if (number == 1 && bom_) raw.erase(0, bom_);
      std::string text = keep_(raw);
      if (text.empty()) continue;
      if (index >= first) result.push_back({number, std::move(text)});
      ++index;
    }
    if (in.bad() || result.size() != last - first) throw Error(path_ + ": read error (the file changed while read?)");
    return result;
  }

 private:
  static constexpr size_t kGroup = 256;  // a mark every this many content lines
  struct Mark {
    size_t offset;  // byte offset of the line
    size_t number;  // its line number
  };
  std::ifstream open() const {
    std::ifstream in(path_, std::ios::binary);
    if (!in) throw Error(path_ + ": cannot open for reading (permissions?)");
    return in;
  }

  std::string path_;
  Keep keep_;
  size_t count_ = 0;
  size_t bom_ = 0;
  std::string first_line_;
  std::vector<Mark> marks_;
};

// Text and CSV: lines trimmed; blank lines and '#' comments hold no content.
std::string trimmedContent(const std::string& raw) {
  std::string text = trim(raw);
  return !text.empty() && text[0] == '#' ? std::string() : text;
}

// TRC: tabs kept, as an empty cell between two tabs is a missing value, so a row is not trimmed
// before it is split; only blank lines hold no content.
std::string trcContent(const std::string& raw) {
  std::string text = raw;
  if (!text.empty() && text.back() == '\r') text.pop_back();
  return trim(text).empty() ? std::string() : text;
}

// A text or CSV keypoint file: not an .npy read as text by mistake.
LineFile textLines(const std::string& path) {
  LineFile file(path, trimmedContent);
  if (file.firstLine().compare(0, 6, "\x93NUMPY") == 0)
    throw Error(path + ": is an .npy file but is being read as text; name it *.npy or pass the npy format");
  return file;
}

// strtod with a whole-token check, so "1.2abc" is an error rather than 1.2. NaN (any case) is a
// missing value; infinities (and overflowing literals such as 1e999) are errors because they
// are never coordinates. strtod follows LC_NUMERIC, so this relies on the program never calling
// setlocale (a ',' decimal locale would reject "0.5").
double parseNumber(const std::string& token, const std::string& location) {
  if (token.empty()) return kNaN;
  char* end = nullptr;
  const double value = std::strtod(token.c_str(), &end);
  if (end == token.c_str() || *end != '\0')
    throw Error(location + ": expected a number, found " + quoted(token));
  if (std::isnan(value)) return kNaN;
  if (std::isinf(value)) throw Error(location + ": expected a finite number, found " + quoted(token));
  return value;
}

std::vector<std::string> splitTextRow(const std::string& text) {
  std::vector<std::string> tokens;
  std::string current;
  for (char c : text) {
    if (c == ',' || std::isspace(static_cast<unsigned char>(c))) {
      if (!current.empty()) tokens.push_back(current);
      current.clear();
    } else {
      current += c;
    }
  }
  if (!current.empty()) tokens.push_back(current);
  return tokens;
}

// CSV cells keep their position (an empty cell is a missing value), minus spaces and quotes.
std::vector<std::string> splitCsvRow(const std::string& text) {
  std::vector<std::string> cells;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    std::string cell =
        trim(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (cell.size() >= 2 && cell.front() == '"' && cell.back() == '"')
      cell = trim(cell.substr(1, cell.size() - 2));
    cells.push_back(cell);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return cells;
}

KeypointSequence emptySequence(const std::string& path, const KeypointReadOptions& options, int frames) {
  KeypointSequence sequence;
  sequence.frames = frames;
  sequence.keypoints = options.keypoints;
  sequence.fps = options.fps;
  sequence.source = path;
  sequence.xyz.assign(static_cast<size_t>(frames) * options.keypoints * 3, kNaN);
  return sequence;
}

// Applies one confidence value: NaN (an empty cell) makes the keypoint missing, like a NaN
// coordinate; a negative or infinite confidence is a broken file, not a weight.
void setConfidence(KeypointSequence& sequence, int frame, int keypoint, double value,
                   const std::string& location) {
  if (std::isinf(value) || value < 0)
    throw Error(location + ": confidence " + std::to_string(value) + " of keypoint " +
                std::to_string(keypoint) + " in frame " + std::to_string(frame) +
                " is invalid; expected a finite value >= 0");
  const size_t index = static_cast<size_t>(frame) * sequence.keypoints + keypoint;
  if (std::isnan(value)) {
    sequence.point(frame, keypoint).setConstant(kNaN);
    value = 0.0;
  }
  sequence.confidence[index] = value;
}

// A keypoint a named file may lack because its fallback's keypoints stand in for it.
bool canDerive(const KeypointReadOptions& options, int keypoint, const std::vector<bool>& found) {
  if (options.fallback.empty() || options.fallback[keypoint].empty()) return false;
  for (int source : options.fallback[keypoint]) {
    if (!found[source]) return false;
  }
  return true;
}

// Fills each keypoint of derive (absent from the file) with the mean of its fallback's keypoints,
// NaN in a frame where one of them is missing, and notes it in sequence.derived.
void deriveFallbacks(KeypointSequence& sequence, const KeypointReadOptions& options, const std::vector<int>& derive) {
  for (int k : derive) {
    const std::vector<int>& sources = options.fallback[k];
    std::string text = options.names[k] + " = mean(";
    for (size_t i = 0; i < sources.size(); ++i) text += (i ? ", " : "") + options.names[sources[i]];
    sequence.derived.push_back(text + ")");
    for (int f = 0; f < sequence.frames; ++f) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (int source : sources) sum += sequence.point(f, source);  // NaN propagates
      sequence.point(f, k) = sum / static_cast<double>(sources.size());
    }
  }
}

bool isOptional(const KeypointReadOptions& options, int keypoint) {
  return !options.optional.empty() && options.optional[keypoint];
}

// Lowercased name or alias -> keypoint index, for matching file headers case-insensitively.
std::map<std::string, int> nameLookup(const KeypointReadOptions& options) {
  std::map<std::string, int> lookup;
  for (size_t k = 0; k < options.names.size(); ++k) {
    lookup[lowercase(options.names[k])] = static_cast<int>(k);
    if (k < options.aliases.size()) {
      for (const std::string& alias : options.aliases[k]) lookup.emplace(lowercase(alias), static_cast<int>(k));
    }
  }
  return lookup;
}

// The keypoint's name with its aliases, as a message shows what a file could have called it.
std::string nameWithAliases(const KeypointReadOptions& options, int keypoint) {
  std::string text = options.names[keypoint];
  if (static_cast<size_t>(keypoint) < options.aliases.size() && !options.aliases[keypoint].empty()) {
    std::string list;
    for (const std::string& alias : options.aliases[keypoint]) list += (list.empty() ? "" : "/") + alias;
    text += " (" + list + ")";
  }
  return text;
}

}  // namespace

// A keypoint file's frames, read a range at a time (KeypointFile); one subclass per format.
class KeypointFile::Source {
 public:
  virtual ~Source() = default;
  int frames = 0;
  // Frames [begin, end) into sequence, made by emptySequence for end - begin frames.
  virtual void read(int begin, int end, KeypointSequence* sequence) const = 0;
};

namespace {

// The reference text layout: F*J rows of x y z.
class TextSource : public KeypointFile::Source {
 public:
  TextSource(const std::string& path, const KeypointReadOptions& options)
      : path_(path), j_(static_cast<size_t>(options.keypoints)), file_(textLines(path)) {
    const size_t rows = file_.count();
    if (rows == 0) throw Error(path + ": no keypoint rows found, only blank lines and comments");
    if (rows % j_ != 0)
      throw Error(path + ": " + std::to_string(rows) + " rows is not a multiple of " + std::to_string(j_) +
                  " keypoints per frame (wrong layout, or a truncated file?)");
    if (rows / j_ > static_cast<size_t>(std::numeric_limits<int>::max())) throw Error(path + ": too many rows");
    frames = static_cast<int>(rows / j_);
  }

  void read(int begin, int end, KeypointSequence* sequence) const override {
    const std::vector<Line> lines = file_.lines(begin * j_, end * j_);
    for (size_t r = 0; r < lines.size(); ++r) {
      const Line& line = lines[r];
      const std::vector<std::string> tokens = splitTextRow(line.text);
      if (tokens.size() != 3)
        throw Error(where(path_, line.number) + ": expected 3 numbers (x y z), found " +
                    std::to_string(tokens.size()) + " in " + quoted(line.text));
      for (int axis = 0; axis < 3; ++axis) sequence->xyz[3 * r + axis] = parseNumber(tokens[axis], where(path_, line.number));
    }
  }

 private:
  std::string path_;
  size_t j_;
  LineFile file_;
};

// F x J x 3 (or x 4 with a confidence) float32/float64.
class NpySource : public KeypointFile::Source {
 public:
  NpySource(const std::string& path, const KeypointReadOptions& options)
      : path_(path), j_(static_cast<size_t>(options.keypoints)), header_(readNpyHeader(path)) {
    const std::vector<size_t>& shape = header_.shape;
    if (shape.size() != 3 || shape[1] != j_ || (shape[2] != 3 && shape[2] != 4)) {
      std::string found = "(";
      for (size_t i = 0; i < shape.size(); ++i) found += (i ? ", " : "") + std::to_string(shape[i]);
      found += shape.size() == 1 ? ",)" : ")";
      throw Error(path + ": array shape " + found + " is not supported; expected (frames, " +
                  std::to_string(j_) + ", 3), or (frames, " + std::to_string(j_) + ", 4) with confidence last");
    }
    if (shape[0] == 0) throw Error(path + ": array has 0 frames; expected at least one");
    if (shape[0] > static_cast<size_t>(std::numeric_limits<int>::max()))
      throw Error(path + ": array has too many frames (" + std::to_string(shape[0]) + ")");
    frames = static_cast<int>(shape[0]);
    stride_ = shape[2];
  }

  void read(int begin, int end, KeypointSequence* sequence) const override {
    const size_t frame_values = j_ * stride_;
    const std::vector<double> data =
        readNpyValues(path_, header_, static_cast<size_t>(begin) * frame_values, static_cast<size_t>(end - begin) * frame_values);
    if (stride_ == 4) sequence->confidence.assign(static_cast<size_t>(end - begin) * j_, 1.0);
    for (int f = 0; f < end - begin; ++f) {
      for (size_t k = 0; k < j_; ++k) {
        const double* source = &data[(f * j_ + k) * stride_];
        sequence->point(f, static_cast<int>(k)) = Eigen::Vector3d(source[0], source[1], source[2]);
        if (stride_ == 4) setConfidence(*sequence, f, static_cast<int>(k), source[3], path_);
      }
    }
  }

 private:
  std::string path_;
  size_t j_;
  NpyHeader header_;
  size_t stride_ = 3;
};

enum class CsvRole { Ignored, X, Y, Z, Confidence };

struct CsvColumn {
  CsvRole role = CsvRole::Ignored;
  int keypoint = -1;
};

bool isIndexColumn(const std::string& lower) {
  return lower.empty() || lower == "frame" || lower == "time" || lower == "timestamp" || lower == "index";
}

// Splits "<name>_<suffix>" into a layout keypoint and role; returns false for any other name.
bool matchNamedColumn(const std::string& lower, const std::map<std::string, int>& names, CsvColumn* column,
                      std::string* prefix) {
  static const std::vector<std::pair<std::string, CsvRole>> suffixes = {{"_confidence", CsvRole::Confidence},
                                                                        {"_conf", CsvRole::Confidence},
                                                                        {"_c", CsvRole::Confidence},
                                                                        {"_x", CsvRole::X},
                                                                        {"_y", CsvRole::Y},
                                                                        {"_z", CsvRole::Z}};
  for (const auto& [suffix, role] : suffixes) {
    if (lower.size() <= suffix.size() ||
        lower.compare(lower.size() - suffix.size(), suffix.size(), suffix) != 0)
      continue;
    *prefix = lower.substr(0, lower.size() - suffix.size());
    const auto it = names.find(*prefix);
    if (it == names.end()) return false;
    column->role = role;
    column->keypoint = it->second;
    return true;
  }
  return false;
}

const char* roleSuffix(CsvRole role) {
  switch (role) {
    case CsvRole::X:
      return "_x";
    case CsvRole::Y:
      return "_y";
    case CsvRole::Z:
      return "_z";
    default:
      return "_c";
  }
}

// Maps header cells to roles by name; returns false when no cell names a layout keypoint, so the
// caller falls back to positional columns.
bool mapNamedHeader(const std::string& path, const Line& header, const std::vector<std::string>& cells,
                    const KeypointReadOptions& options, std::vector<CsvColumn>* columns, std::vector<int>* derive) {
  const std::map<std::string, int> names = nameLookup(options);
  std::vector<std::string> unmatched;
  bool any = false;
  columns->assign(cells.size(), CsvColumn());
  for (size_t c = 0; c < cells.size(); ++c) {
    const std::string lower = lowercase(cells[c]);
    std::string prefix;
    if (matchNamedColumn(lower, names, &(*columns)[c], &prefix)) {
      any = true;
    } else if (!prefix.empty()) {
      unmatched.push_back(cells[c]);
    }
  }
  if (!any) return false;

  // Every coordinate of every layout keypoint must have exactly one column; confidence is optional.
  std::map<std::pair<int, CsvRole>, size_t> seen;
  for (size_t c = 0; c < columns->size(); ++c) {
    const CsvColumn& column = (*columns)[c];
    if (column.role == CsvRole::Ignored) continue;
    const auto [it, inserted] = seen.emplace(std::make_pair(column.keypoint, column.role), c);
    if (!inserted)
      throw Error(where(path, header.number) + ": CSV header names " + options.names[column.keypoint] +
                  roleSuffix(column.role) + " twice (columns " + std::to_string(it->second + 1) + " and " +
                  std::to_string(c + 1) + ")");
  }
  std::string missing;
  std::vector<bool> complete(options.keypoints);
  for (int k = 0; k < options.keypoints; ++k) {
    complete[k] = seen.count({k, CsvRole::X}) && seen.count({k, CsvRole::Y}) && seen.count({k, CsvRole::Z});
  }
  for (int k = 0; k < options.keypoints; ++k) {
    const bool any_column = seen.count({k, CsvRole::X}) || seen.count({k, CsvRole::Y}) || seen.count({k, CsvRole::Z});
    if (!any_column && canDerive(options, k, complete)) {
      derive->push_back(k);
      continue;
    }
    if (isOptional(options, k) && !any_column) continue;
    for (CsvRole role : {CsvRole::X, CsvRole::Y, CsvRole::Z}) {
      if (!seen.count({k, role}))
        missing += (missing.empty() ? "" : ", ") + options.names[k] + roleSuffix(role);
    }
  }
  if (!missing.empty()) {
    std::string message =
        where(path, header.number) + ": CSV header lacks columns for layout keypoints: " + missing;
    if (!unmatched.empty()) {
      message += " (columns not in the layout:";
      for (const std::string& name : unmatched) message += " " + name;
      message += ")";
    }
    throw Error(message);
  }
  return true;
}

// Positional header: optional leading frame/time columns, then x, y, z per keypoint in layout
// order.
void mapPositionalHeader(const std::string& path, const Line& header, const std::vector<std::string>& cells,
                         const KeypointReadOptions& options, std::vector<CsvColumn>* columns) {
  size_t first = 0;
  while (first < cells.size() && isIndexColumn(lowercase(cells[first]))) ++first;
  const size_t expected = static_cast<size_t>(options.keypoints) * 3;
  if (cells.size() - first != expected) {
    std::string hint = options.names.empty() ? "" : ", or named columns such as " + options.names[0] + "_x";
    throw Error(where(path, header.number) + ": CSV header has " + std::to_string(cells.size() - first) +
                " value columns; expected " + std::to_string(expected) + " (x, y, z for each of " +
                std::to_string(options.keypoints) + " keypoints in layout order" + hint + ")");
  }
  columns->assign(cells.size(), CsvColumn());
  for (size_t i = 0; i < expected; ++i) {
    CsvColumn& column = (*columns)[first + i];
    column.keypoint = static_cast<int>(i / 3);
    column.role = i % 3 == 0 ? CsvRole::X : i % 3 == 1 ? CsvRole::Y : CsvRole::Z;
  }
}

// A header row, then one row per frame.
class CsvSource : public KeypointFile::Source {
 public:
  CsvSource(const std::string& path, const KeypointReadOptions& options)
      : path_(path), options_(options), file_(checkedNames(path, options)) {
    if (file_.count() == 0) throw Error(path + ": no CSV header found, only blank lines and comments");
    const Line header_line = file_.lines(0, 1).front();
    const std::vector<std::string> header = splitCsvRow(header_line.text);
    if (!mapNamedHeader(path, header_line, header, options, &columns_, &derive_))
      mapPositionalHeader(path, header_line, header, options, &columns_);
    if (file_.count() == 1) throw Error(path + ": CSV has a header but no data rows");
    if (file_.count() - 1 > static_cast<size_t>(std::numeric_limits<int>::max())) throw Error(path + ": too many rows");
    frames = static_cast<int>(file_.count() - 1);
    has_confidence_ = std::any_of(columns_.begin(), columns_.end(),
                                  [](const CsvColumn& c) { return c.role == CsvRole::Confidence; });
  }

  void read(int begin, int end, KeypointSequence* sequence) const override {
    if (has_confidence_) sequence->confidence.assign(static_cast<size_t>(end - begin) * options_.keypoints, 1.0);
    const std::vector<Line> lines = file_.lines(1 + begin, 1 + end);
    for (int f = 0; f < end - begin; ++f) {
      const Line& line = lines[f];
      const std::string location = where(path_, line.number);
      const std::vector<std::string> cells = splitCsvRow(line.text);
      if (cells.size() != columns_.size())
        throw Error(location + ": expected " + std::to_string(columns_.size()) +
                    " cells as in the header, found " + std::to_string(cells.size()));
      std::vector<std::pair<int, double>> confidences;
      for (size_t c = 0; c < cells.size(); ++c) {
        const CsvColumn& column = columns_[c];
        if (column.role == CsvRole::Ignored) continue;
        const double value = parseNumber(cells[c], location);
        if (column.role == CsvRole::Confidence) {
          confidences.emplace_back(column.keypoint, value);
        } else {
          sequence->point(f, column.keypoint)[static_cast<int>(column.role) - static_cast<int>(CsvRole::X)] = value;
        }
      }
      // After the coordinates, so a NaN confidence can still mark its keypoint missing.
      for (const auto& [keypoint, value] : confidences) setConfidence(*sequence, f, keypoint, value, location);
    }
    deriveFallbacks(*sequence, options_, derive_);
  }

 private:
  static LineFile checkedNames(const std::string& path, const KeypointReadOptions& options) {
    if (!options.names.empty() && options.names.size() != static_cast<size_t>(options.keypoints))
      throw Error(path + ": the layout has " + std::to_string(options.names.size()) + " names for " +
                  std::to_string(options.keypoints) + " keypoints");
    return textLines(path);
  }

  std::string path_;
  KeypointReadOptions options_;
  LineFile file_;
  std::vector<CsvColumn> columns_;
  std::vector<int> derive_;  // keypoints the file lacks, made from their fallbacks
  bool has_confidence_ = false;
};

// Tab-separated cells, trimmed; a row without any tab is split at whitespace instead (some tools
// write spaces), where no cell can be empty.
std::vector<std::string> splitTrcRow(const std::string& text) {
  std::vector<std::string> cells;
  if (text.find('\t') == std::string::npos) {
    size_t start = 0;
    while ((start = text.find_first_not_of(" \r\v\f", start)) != std::string::npos) {
      const size_t end = text.find_first_of(" \r\v\f", start);
      cells.push_back(text.substr(start, end == std::string::npos ? std::string::npos : end - start));
      start = end;
    }
    return cells;
  }
  size_t start = 0;
  while (true) {
    const size_t tab = text.find('\t', start);
    cells.push_back(trim(text.substr(start, tab == std::string::npos ? std::string::npos : tab - start)));
    if (tab == std::string::npos) break;
    start = tab + 1;
  }
  return cells;
}

// A whole-token non-negative integer, or -1.
long long parseCount(const std::string& token) {
  if (token.empty() || token.size() > 12 || token.find_first_not_of("0123456789") != std::string::npos) return -1;
  return std::stoll(token);
}

std::string joined(const std::vector<std::string>& items) {
  std::string text;
  for (const std::string& item : items) text += (text.empty() ? "" : ", ") + item;
  return text;
}

// OpenSim / Pose2Sim markers: header rows, then one row per frame.
class TrcSource : public KeypointFile::Source {
 public:
  TrcSource(const std::string& path, const KeypointReadOptions& options)
      : path_(path), options_(options), file_(checkedNames(path, options)) {
    const std::vector<Line> lines = file_.lines(0, std::min<size_t>(5, file_.count()));
    if (lines.empty() || lowercase(trim(lines[0].text)).compare(0, 12, "pathfiletype") != 0)
      throw Error(where(path, lines.empty() ? 1 : lines[0].number) +
                  ": expected a TRC header starting with PathFileType");
    if (lines.size() < 4)
      throw Error(path + ": the TRC header is incomplete; expected the PathFileType row, a row of keys (DataRate "
                         "... NumMarkers Units ...), a row of values and the Frame# Time marker-name row");

    // Header keys and values, matched by position.
    const Line& key_line = lines[1];
    const Line& value_line = lines[2];
    const std::vector<std::string> keys = splitTrcRow(key_line.text);
    const std::vector<std::string> values = splitTrcRow(value_line.text);
    std::map<std::string, std::string> header;
    for (size_t i = 0; i < keys.size(); ++i) {
      if (!keys[i].empty()) header[lowercase(keys[i])] = i < values.size() ? values[i] : "";
    }
    if (!header.count("nummarkers") && !header.count("datarate"))
      throw Error(where(path, key_line.number) + ": expected the TRC header keys DataRate CameraRate NumFrames "
                  "NumMarkers Units ..., found " + quoted(trim(key_line.text)));
    const std::string value_location = where(path, value_line.number);
    const auto value = [&](const std::string& key) {
      const auto it = header.find(key);
      return it == header.end() ? std::string() : it->second;
    };
    double data_rate = 0;
    if (!value("datarate").empty()) {
      data_rate = parseNumber(value("datarate"), value_location);
      if (!(data_rate > 0))
        throw Error(value_location + ": DataRate " + quoted(value("datarate")) + " is not a positive frame rate");
    }
    long long declared_frames = -1, declared_markers = -1;
    for (const auto& [key, target] : {std::make_pair("numframes", &declared_frames),
                                      std::make_pair("nummarkers", &declared_markers)}) {
      if (value(key).empty()) continue;
      *target = parseCount(value(key));
      if (*target < 0)
        throw Error(value_location + ": " + (target == &declared_frames ? "NumFrames " : "NumMarkers ") +
                    quoted(value(key)) + " is not a whole number");
    }
    units_ = lowercase(value("units"));
    const std::string& units = units_;
    if (!units.empty() && units != "m" && units != "cm" && units != "mm")
      throw Error(value_location + ": TRC units " + quoted(value("units")) + " are not supported; expected m, cm or mm");

    // Marker names: one cell each, followed by two empty cells under which Y and Z sit.
    const Line& marker_line = lines[3];
    const std::vector<std::string> marker_cells = splitTrcRow(marker_line.text);
    if (marker_cells.size() < 2 || lowercase(marker_cells[0]).compare(0, 5, "frame") != 0)
      throw Error(where(path, marker_line.number) + ": expected the TRC marker row 'Frame# Time <marker names>', found " +
                  quoted(trim(marker_line.text)));
    const std::vector<std::string> markers = [&] {
      std::vector<std::string> names;
      for (size_t i = 2; i < marker_cells.size(); ++i) {
        if (!marker_cells[i].empty()) names.push_back(marker_cells[i]);
      }
      return names;
    }();
    if (markers.empty()) throw Error(where(path, marker_line.number) + ": the TRC marker row names no markers");
    if (declared_markers >= 0 && static_cast<size_t>(declared_markers) != markers.size())
      throw Error(where(path, marker_line.number) + ": the marker row names " + std::to_string(markers.size()) +
                  " markers but the header says NumMarkers " + std::to_string(declared_markers) + " (line " +
                  std::to_string(value_line.number) + ")");
    first_data_ = 4;
    size_t& first_data = first_data_;
    if (lines.size() > 4) {
      std::vector<std::string> labels;
      for (const std::string& cell : splitTrcRow(lines[4].text)) {
        if (!cell.empty()) labels.push_back(cell);
      }
      if (!labels.empty() && lowercase(labels[0]) == "x1") {
        if (labels.size() != 3 * markers.size())
          throw Error(where(path, lines[4].number) + ": " + std::to_string(labels.size()) +
                      " coordinate labels (X1 Y1 Z1 ...) for " + std::to_string(markers.size()) +
                      " markers; expected " + std::to_string(3 * markers.size()));
        first_data = 5;
      }
    }

    const std::map<std::string, int> lookup = nameLookup(options);
    marker_keypoint_.assign(markers.size(), -1);
    std::vector<int>& marker_keypoint = marker_keypoint_;
    std::vector<int> keypoint_marker(options.keypoints, -1);
    for (size_t m = 0; m < markers.size(); ++m) {
      const auto it = lookup.find(lowercase(markers[m]));
      if (it == lookup.end()) continue;  // markers the layout does not use
      if (keypoint_marker[it->second] >= 0)
        throw Error(where(path, marker_line.number) + ": markers " + quoted(markers[keypoint_marker[it->second]]) +
                    " and " + quoted(markers[m]) + " both name layout keypoint " + options.names[it->second]);
      keypoint_marker[it->second] = static_cast<int>(m);
      marker_keypoint[m] = it->second;
    }
    std::vector<bool> found(options.keypoints);
    for (int k = 0; k < options.keypoints; ++k) found[k] = keypoint_marker[k] >= 0;
    std::vector<std::string> absent;
    for (int k = 0; k < options.keypoints; ++k) {
      if (found[k]) continue;
      if (canDerive(options, k, found)) {
        derive_.push_back(k);
      } else if (!isOptional(options, k)) {
        absent.push_back(nameWithAliases(options, k));
      }
    }
    if (!absent.empty())
      throw Error(where(path, marker_line.number) + ": TRC has no marker for layout keypoints: " + joined(absent) +
                  "; its markers are: " + joined(markers));

    const size_t count = file_.count() - first_data;
    if (count == 0) throw Error(path + ": the TRC file has a header but no data rows");
    if (declared_frames >= 0 && static_cast<size_t>(declared_frames) != count)
      throw Error(value_location + ": the header says NumFrames " + std::to_string(declared_frames) +
                  " but the file has " + std::to_string(count) + " data rows (truncated, or edited?)");
    if (count > static_cast<size_t>(std::numeric_limits<int>::max())) throw Error(path + ": too many rows");
    frames = static_cast<int>(count);
    data_rate_ = data_rate;
    markers_ = markers.size();
  }

  static LineFile checkedNames(const std::string& path, const KeypointReadOptions& options) {
    if (options.names.size() != static_cast<size_t>(options.keypoints))
      throw Error(path + ": reading a TRC file needs the layout's " + std::to_string(options.keypoints) +
                  " keypoint names to match its markers; " + std::to_string(options.names.size()) + " given");
    return LineFile(path, trcContent);
  }

  void read(int begin, int end, KeypointSequence* sequence) const override {
    const std::vector<Line> lines = file_.lines(first_data_ + begin, first_data_ + end);
    const size_t expected = 2 + 3 * markers_;
    for (int f = 0; f < end - begin; ++f) {
      const Line& line = lines[f];
      const std::string location = where(path_, line.number);
      std::vector<std::string> cells = splitTrcRow(line.text);
      // Writers differ in whether a row ends with a tab.
      while (cells.size() > expected && cells.back().empty()) cells.pop_back();
      if (cells.size() != expected)
        throw Error(location + ": expected " + std::to_string(expected) + " values (Frame#, Time, then X Y Z of " +
                    std::to_string(markers_) + " markers), found " + std::to_string(cells.size()));
      parseNumber(cells[0], location);
      parseNumber(cells[1], location);
      for (size_t m = 0; m < markers_; ++m) {
        if (marker_keypoint_[m] < 0) continue;
        auto point = sequence->point(f, marker_keypoint_[m]);
        for (int axis = 0; axis < 3; ++axis) point[axis] = parseNumber(cells[2 + 3 * m + axis], location);
      }
    }
    deriveFallbacks(*sequence, options_, derive_);
    sequence->units = units_;
    if (data_rate_ > 0) {
      sequence->fps = data_rate_;
      sequence->fps_from_file = true;
    }
  }

 private:
  std::string path_;
  KeypointReadOptions options_;
  LineFile file_;
  std::vector<int> derive_;  // keypoints the file lacks, made from their fallbacks
  size_t first_data_ = 4;
  size_t markers_ = 0;
  std::vector<int> marker_keypoint_;
  std::string units_;
  double data_rate_ = 0;
};

KeypointFormat formatFromExtension(const std::string& path) {
  const std::string extension = lowercase(fs::path(path).extension().string());
  if (extension == ".npy") return KeypointFormat::Npy;
  if (extension == ".csv") return KeypointFormat::Csv;
  if (extension == ".trc") return KeypointFormat::Trc;
  return KeypointFormat::Text;
}

// Each output axis (x, y, z) as a signed input axis; see toWorldFrame.
struct AxisMap {
  int source[3];
  double sign[3];
};

AxisMap worldAxisMap(int up_axis, int up_sign) {
  // Up +a: the cyclic permutation (a+1, a+2, a), so +y gives (z, x, y). Up -a: the quarter turn
  // about the horizontal axis that brings -a to +z (-x: (z, y, -x), -y: (x, z, -y)), and for -z
  // the half turn about x, (x, -y, -z), which keeps x as the camera-style "right".
  static const AxisMap positive[3] = {{{1, 2, 0}, {1, 1, 1}}, {{2, 0, 1}, {1, 1, 1}}, {{0, 1, 2}, {1, 1, 1}}};
  static const AxisMap negative[3] = {
      {{2, 1, 0}, {1, 1, -1}}, {{0, 2, 1}, {1, 1, -1}}, {{0, 1, 2}, {1, -1, -1}}};
  return up_sign > 0 ? positive[up_axis] : negative[up_axis];
}

}  // namespace

std::vector<std::string> keypointNamesInFile(const std::string& path, KeypointFormat format) {
  if (format == KeypointFormat::Auto) format = formatFromExtension(path);
  std::vector<std::string> names;
  if (format == KeypointFormat::Trc) {
    requireRegularFile(path);
    const LineFile file(path, trcContent);
    if (file.count() < 4) throw Error(path + ": the TRC header is incomplete; expected its marker-name row");
    const std::vector<std::string> cells = splitTrcRow(file.lines(3, 4).front().text);
    for (size_t i = 2; i < cells.size(); ++i) {
      if (!cells[i].empty()) names.push_back(cells[i]);
    }
  } else if (format == KeypointFormat::Csv) {
    requireRegularFile(path);
    const LineFile file = textLines(path);
    if (file.count() == 0) throw Error(path + ": no CSV header found, only blank lines and comments");
    for (const std::string& cell : splitCsvRow(file.lines(0, 1).front().text)) {
      const std::string lower = lowercase(cell);
      if (lower.size() > 2 && lower.compare(lower.size() - 2, 2, "_x") == 0) names.push_back(cell.substr(0, cell.size() - 2));
    }
  }
  if (names.empty()) {
    throw Error(path + ": the file names no keypoints (a TRC's markers or a CSV's <name>_x columns); it holds them "
                       "by position, so give the layout (--layout h36m17, coco17, body25 or a layout file)");
  }
  return names;
}

LayoutMatch matchLayout(const Layout& layout, const std::vector<std::string>& names) {
  const KeypointReadOptions options = keypointReadOptions(layout);
  const std::map<std::string, int> lookup = nameLookup(options);
  std::vector<bool> found(options.keypoints);
  for (const std::string& name : names) {
    const auto it = lookup.find(lowercase(name));
    if (it != lookup.end()) found[it->second] = true;
  }
  LayoutMatch match;
  for (int k = 0; k < options.keypoints; ++k) {
    if (found[k]) {
      ++match.present;
    } else if (canDerive(options, k, found)) {
      ++match.derived;
    } else if (!isOptional(options, k)) {
      match.missing.push_back(options.names[k]);
    }
  }
  return match;
}

KeypointReadOptions keypointReadOptions(const Layout& layout) {
  KeypointReadOptions options;
  options.keypoints = layout.input_keypoints;
  options.names = layout.inputNames();
  options.aliases = layout.aliases;
  options.optional = layout.optional;
  options.fallback = layout.fallback;
  return options;
}

KeypointFile::KeypointFile(const std::string& path, const KeypointReadOptions& options)
    : path_(path), options_(options) {
  if (options.keypoints <= 0)
    throw Error(path + ": cannot read keypoints: the layout's keypoint count is " +
                std::to_string(options.keypoints) + "; expected a positive number");
  if (!options.aliases.empty() && options.aliases.size() != static_cast<size_t>(options.keypoints))
    throw Error(path + ": " + std::to_string(options.aliases.size()) + " alias lists for " +
                std::to_string(options.keypoints) + " keypoints; expected one per keypoint or none");
  if (!options.optional.empty() && options.optional.size() != static_cast<size_t>(options.keypoints))
    throw Error(path + ": " + std::to_string(options.optional.size()) + " optional flags for " +
                std::to_string(options.keypoints) + " keypoints; expected one per keypoint or none");
  const KeypointFormat format =
      options.format == KeypointFormat::Auto ? formatFromExtension(path) : options.format;
  requireRegularFile(path);
  switch (format) {
    case KeypointFormat::Npy:
      source_ = std::make_unique<NpySource>(path, options);
      break;
    case KeypointFormat::Csv:
      source_ = std::make_unique<CsvSource>(path, options);
      break;
    case KeypointFormat::Trc:
      source_ = std::make_unique<TrcSource>(path, options);
      break;
    default:
      source_ = std::make_unique<TextSource>(path, options);
  }
}

KeypointFile::~KeypointFile() = default;

int KeypointFile::frames() const { return source_->frames; }

KeypointSequence KeypointFile::read(int begin, int end) const {
  if (begin < 0 || end > frames() || begin >= end)
    throw Error(path_ + ": frames " + std::to_string(begin) + ":" + std::to_string(end) + " are not within its " +
                std::to_string(frames()) + " frames");
  KeypointSequence sequence = emptySequence(path_, options_, end - begin);
  source_->read(begin, end, &sequence);
  sequence.first_frame = begin;
  return sequence;
}

KeypointSequence readKeypoints(const std::string& path, const KeypointReadOptions& options) {
  const KeypointFile file(path, options);
  return file.read(0, file.frames());
}

double metresPerUnit(const std::string& units) {
  const std::string lower = lowercase(units);
  if (lower == "cm") return 0.01;
  if (lower == "mm") return 0.001;
  return 1.0;
}

void toWorldFrame(KeypointSequence& sequence, int up_axis, int up_sign, double metres_per_unit) {
  if (up_axis < 0 || up_axis > 2 || (up_sign != 1 && up_sign != -1))
    throw Error(sequence.source + ": up axis " + std::to_string(up_axis) + " with sign " +
                std::to_string(up_sign) + " is invalid; expected axis 0..2 and sign +-1");
  // 0 is "auto" units: the caller must settle them before converting.
  if (!(metres_per_unit > 0) || !std::isfinite(metres_per_unit))
    throw Error(sequence.source + ": metres per unit is " + std::to_string(metres_per_unit) +
                "; expected a positive number (resolve 'auto' units first)");
  if (sequence.xyz.size() != static_cast<size_t>(sequence.frames) * sequence.keypoints * 3)
    throw Error(sequence.source + ": keypoint data holds " + std::to_string(sequence.xyz.size()) +
                " values; expected frames x keypoints x 3 = " +
                std::to_string(static_cast<size_t>(sequence.frames) * sequence.keypoints * 3));
  const AxisMap map = worldAxisMap(up_axis, up_sign);
  for (size_t i = 0; i < sequence.xyz.size(); i += 3) {
    const double in[3] = {sequence.xyz[i], sequence.xyz[i + 1], sequence.xyz[i + 2]};
    for (int k = 0; k < 3; ++k) sequence.xyz[i + k] = map.sign[k] * in[map.source[k]] * metres_per_unit;
  }
}

int dropLowConfidence(KeypointSequence& sequence, double threshold) {
  if (!(threshold >= 0) || std::isinf(threshold))
    throw Error(sequence.source + ": minimum confidence " + std::to_string(threshold) +
                " is invalid; expected a finite number >= 0");
  if (sequence.confidence.empty()) return 0;
  if (sequence.confidence.size() != static_cast<size_t>(sequence.frames) * sequence.keypoints)
    throw Error(sequence.source + ": holds " + std::to_string(sequence.confidence.size()) +
                " confidences; expected frames x keypoints = " +
                std::to_string(static_cast<size_t>(sequence.frames) * sequence.keypoints));
  int dropped = 0;
  for (int f = 0; f < sequence.frames; ++f) {
    for (int k = 0; k < sequence.keypoints; ++k) {
      if (sequence.confidence[static_cast<size_t>(f) * sequence.keypoints + k] < threshold && sequence.present(f, k)) {
        sequence.point(f, k).setConstant(kNaN);
        ++dropped;
      }
    }
  }
  return dropped;
}

std::pair<int, int> frameBounds(const FrameRange& range, int frames, const std::string& source) {
  if (!range.begin && !range.end) return {0, frames};
  const std::string& text = range.text;
  long long start = range.begin.value_or(0), stop = range.end.value_or(frames);
  if (start < 0) start += frames;
  if (stop < 0) stop += frames;
  if (start < 0 || start >= frames || stop < 0 || stop > frames)
    throw Error("frames " + text + " is outside the " + std::to_string(frames) + " frames of " + source +
                " (0-based, end excluded: 0:" + std::to_string(frames) + " is all of them)");
  if (start >= stop)
    throw Error("frames " + text + " selects no frame of " + source + " (frame " + std::to_string(start) +
                " up to, not including, " + std::to_string(stop) + ")");
  return {static_cast<int>(start), static_cast<int>(stop)};
}

void selectFrames(KeypointSequence& sequence, const FrameRange& range) {
  if (!range.begin && !range.end) return;
  const auto [start, stop] = frameBounds(range, sequence.frames, sequence.source);
  const size_t j = static_cast<size_t>(sequence.keypoints);
  sequence.xyz = std::vector<double>(sequence.xyz.begin() + start * j * 3, sequence.xyz.begin() + stop * j * 3);
  if (!sequence.confidence.empty())
    sequence.confidence =
        std::vector<double>(sequence.confidence.begin() + start * j, sequence.confidence.begin() + stop * j);
  sequence.frames = stop - start;
  sequence.first_frame += start;
}

}  // namespace kinefit::internal
