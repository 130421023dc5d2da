#include "util/npy.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>

#include "util/atomic_file.hpp"
#include "kinefit/error.hpp"

namespace kinefit::internal {
namespace {

namespace fs = std::filesystem;

const char kMagic[] = "\x93NUMPY";
constexpr size_t kMagicLength = 6;
constexpr size_t kAlign = 64;
// Recent numpy versions leave room after the dict so the first axis can grow in place to this many
// digits; we reproduce it so our headers are byte-identical to numpy.save's.
constexpr size_t kGrowthAxisMaxDigits = 21;

// Opens path for reading its bytes; throws naming the file when it cannot.
std::ifstream openNpy(const std::string& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) throw Error(path + ": no such file");
  if (fs::is_directory(status)) throw Error(path + ": is a directory, expected an .npy file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open for reading (permissions?)");
  return in;
}

// Up to count bytes from offset.
std::string readBytes(std::ifstream& in, const std::string& path, size_t offset, size_t count) {
  std::string bytes(count, '\0');
  in.seekg(static_cast<std::streamoff>(offset));
  in.read(&bytes[0], static_cast<std::streamsize>(count));
  if (in.bad()) throw Error(path + ": read error");
  bytes.resize(static_cast<size_t>(in.gcount()));
  in.clear();
  return bytes;
}

uint64_t littleEndian(const unsigned char* bytes, int count) {
  uint64_t value = 0;
  for (int i = count - 1; i >= 0; --i) value = (value << 8) | bytes[i];
  return value;
}

bool hostIsLittleEndian() {
  const uint16_t probe = 1;
  unsigned char first;
  std::memcpy(&first, &probe, 1);
  return first == 1;
}

// Error messages must stay on one line, and a header can contain anything.
std::string printable(const std::string& text, size_t limit = 120) {
  std::string out;
  for (char c : text.substr(0, limit)) {
    const unsigned char u = static_cast<unsigned char>(c);
    out += (u < 0x20 || u >= 0x7f) ? '?' : c;
  }
  if (text.size() > limit) out += "...";
  return out;
}

// The header is a Python dict literal; we parse the subset numpy writes (strings, True/False,
// integers, tuples and lists) rather than evaluating it, so anything else is a clear error.
struct HeaderValue {
  enum Kind { String, Bool, Int, Sequence } kind = String;
  std::string text;  // String: contents; every kind: the raw source text, for messages
  bool boolean = false;
  uint64_t integer = 0;
  std::vector<HeaderValue> items;
};

class HeaderParser {
 public:
  HeaderParser(const std::string& path, const std::string& header) : path_(path), s_(header) {}

  std::map<std::string, HeaderValue> parseDict() {
    std::map<std::string, HeaderValue> dict;
    expect('{');
    while (true) {
      skipSpace();
      if (peek() == '}') break;
      HeaderValue key = parseValue();
      if (key.kind != HeaderValue::String) fail("a quoted key");
      expect(':');
      dict[key.text] = parseValue();
      skipSpace();
      if (peek() == ',') {
        ++pos_;
        continue;
      }
      if (peek() != '}') fail("',' or '}'");
    }
    ++pos_;
    skipSpace();
    if (pos_ != s_.size()) fail("the end of the header after '}'");
    return dict;
  }

 private:
  char peek() const { return pos_ < s_.size() ? s_[pos_] : '\0'; }

  void skipSpace() {
    while (pos_ < s_.size() &&
           (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\n' || s_[pos_] == '\r' || s_[pos_] == '\0'))
      ++pos_;
  }

  void expect(char c) {
    skipSpace();
    if (peek() != c) fail(std::string("'") + c + "'");
    ++pos_;
  }

  [[noreturn]] void fail(const std::string& expected) const {
    const std::string found = pos_ < s_.size() ? "'" + printable(s_.substr(pos_, 1)) + "'" : "the end";
    throw Error(path_ + ": malformed .npy header: expected " + expected + " at character " +
                std::to_string(pos_) + ", found " + found + " in \"" + printable(s_) + "\"");
  }

  HeaderValue parseValue() {
    skipSpace();
    const size_t start = pos_;
    HeaderValue value;
    const char c = peek();
    if (c == '\'' || c == '"') {
      value.kind = HeaderValue::String;
      ++pos_;
      while (pos_ < s_.size() && s_[pos_] != c) value.text += s_[pos_++];
      if (pos_ >= s_.size()) fail(std::string("a closing ") + c);
      ++pos_;
      return value;
    }
    if (c == '(' || c == '[') {
      value.kind = HeaderValue::Sequence;
      const char close = c == '(' ? ')' : ']';
      ++pos_;
      while (true) {
        skipSpace();
        if (peek() == close) break;
        value.items.push_back(parseValue());
        skipSpace();
        if (peek() == ',') {
          ++pos_;
          continue;
        }
        if (peek() != close) fail(std::string("',' or '") + close + "'");
      }
      ++pos_;
    } else if (c >= '0' && c <= '9') {
      value.kind = HeaderValue::Int;
      while (peek() >= '0' && peek() <= '9') {
        const uint64_t digit = static_cast<uint64_t>(peek() - '0');
        if (value.integer > (std::numeric_limits<uint64_t>::max() - digit) / 10) fail("a smaller integer");
        value.integer = value.integer * 10 + digit;
        ++pos_;
      }
      if (peek() == 'L') ++pos_;  // Python 2 longs, which old numpy versions wrote
    } else if (s_.compare(pos_, 4, "True") == 0 || s_.compare(pos_, 5, "False") == 0) {
      value.kind = HeaderValue::Bool;
      value.boolean = s_[pos_] == 'T';
      pos_ += value.boolean ? 4 : 5;
    } else {
      fail("a string, number, True/False or tuple");
    }
    value.text = s_.substr(start, pos_ - start);
    return value;
  }

  const std::string& path_;
  const std::string& s_;
  size_t pos_ = 0;
};

// Returns the item size (4 or 8) for a supported descr, or throws naming the dtype.
int floatItemSize(const std::string& path, const HeaderValue& descr) {
  const std::string shown = printable(descr.text);
  if (descr.kind == HeaderValue::String && descr.text.size() == 3 && descr.text[1] == 'f' &&
      (descr.text[2] == '4' || descr.text[2] == '8')) {
    const char order = descr.text[0];
    if (order == '<' || (order == '=' && hostIsLittleEndian())) return descr.text[2] - '0';
  }
  throw Error(path + ": dtype '" + shown +
              "' is not supported; expected little-endian float32 or float64 ('<f4', '<f8')");
}

std::vector<size_t> parseShape(const std::string& path, const HeaderValue& value) {
  if (value.kind != HeaderValue::Sequence)
    throw Error(path + ": .npy header 'shape' is " + printable(value.text) +
                "; expected a tuple of integers");
  std::vector<size_t> shape;
  for (const HeaderValue& item : value.items) {
    if (item.kind != HeaderValue::Int || item.integer > std::numeric_limits<size_t>::max())
      throw Error(path + ": .npy header 'shape' is " + printable(value.text) +
                  "; expected a tuple of non-negative integers");
    shape.push_back(static_cast<size_t>(item.integer));
  }
  return shape;
}

const HeaderValue& requireKey(const std::string& path, const std::map<std::string, HeaderValue>& dict,
                              const std::string& key) {
  const auto it = dict.find(key);
  if (it == dict.end()) throw Error(path + ": .npy header has no '" + key + "' entry");
  return it->second;
}

// Python's repr of a tuple of ints: "()", "(7,)", "(5, 3)".
std::string formatShape(const std::vector<size_t>& shape) {
  std::string text = "(";
  for (size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) text += ", ";
    text += std::to_string(shape[i]);
  }
  if (shape.size() == 1) text += ",";
  return text + ")";
}

void appendLittleEndian(std::string& out, uint64_t value, int count) {
  for (int i = 0; i < count; ++i) out += static_cast<char>((value >> (8 * i)) & 0xff);
}

}  // namespace

NpyHeader readNpyHeader(const std::string& path) {
  std::ifstream in = openNpy(path);
  in.seekg(0, std::ios::end);
  const size_t size = static_cast<size_t>(in.tellg());
  if (size == 0) throw Error(path + ": file is empty, expected an .npy array");
  const std::string start = readBytes(in, path, 0, std::min<size_t>(size, kMagicLength + 6));
  if (start.size() < kMagicLength + 2 || start.compare(0, kMagicLength, kMagic, kMagicLength) != 0)
    throw Error(path + ": not an .npy file (missing the \\x93NUMPY magic at the start)");
  const auto* raw = reinterpret_cast<const unsigned char*>(start.data());
  const int major = raw[6];
  const int minor = raw[7];
  if (major < 1 || major > 3 || minor != 0)
    throw Error(path + ": .npy format version " + std::to_string(major) + "." + std::to_string(minor) +
                " is not supported; expected 1.0, 2.0 or 3.0");
  const size_t length_bytes = major == 1 ? 2 : 4;
  const size_t prefix = kMagicLength + 2 + length_bytes;
  if (size < prefix) throw Error(path + ": truncated .npy file (ends inside the header length)");
  const uint64_t header_length = littleEndian(raw + kMagicLength + 2, static_cast<int>(length_bytes));
  if (header_length > size - prefix)
    throw Error(path + ": truncated .npy file: header of " + std::to_string(header_length) +
                " bytes declared, only " + std::to_string(size - prefix) + " bytes follow");
  const std::string header = readBytes(in, path, prefix, static_cast<size_t>(header_length));

  const std::map<std::string, HeaderValue> dict = HeaderParser(path, header).parseDict();
  NpyHeader result;
  result.item_size = floatItemSize(path, requireKey(path, dict, "descr"));
  const HeaderValue& fortran = requireKey(path, dict, "fortran_order");
  if (fortran.kind != HeaderValue::Bool)
    throw Error(path + ": .npy header 'fortran_order' is " + printable(fortran.text) +
                "; expected True or False");
  if (fortran.boolean)
    throw Error(path +
                ": fortran_order True (column-major) is not supported; expected a C-order array "
                "(save with numpy.ascontiguousarray)");

  result.shape = parseShape(path, requireKey(path, dict, "shape"));
  result.data_offset = prefix + static_cast<size_t>(header_length);
  const size_t available = size - result.data_offset;
  const size_t item_size = static_cast<size_t>(result.item_size);
  const size_t capacity = available / item_size;
  const size_t limit = std::numeric_limits<size_t>::max() / item_size;
  // A zero extent makes the array empty whatever the other extents, so an overflowing product of
  // the others must not be reported before all extents have been seen.
  bool fits = true;
  size_t count = 1;
  for (size_t extent : result.shape) {
    if (extent == 0) {
      count = 0;
      fits = true;
      break;
    }
    if (fits && count > limit / extent) fits = false;
    if (fits) count *= extent;
  }
  if (!fits || count > capacity)
    throw Error(path + ": truncated .npy data: shape " + formatShape(result.shape) + " of " +
                std::to_string(item_size * 8) + "-bit floats needs " +
                (fits ? std::to_string(count * item_size) : std::string("more")) + " bytes, found " +
                std::to_string(available));
  // Bytes after the data are ignored, as numpy.load does (several arrays may share one file).
  result.count = count;
  return result;
}

std::vector<double> readNpyValues(const std::string& path, const NpyHeader& header, size_t first, size_t count) {
  if (first > header.count || count > header.count - first)
    throw Error(path + ": values " + std::to_string(first) + "+" + std::to_string(count) + " are outside the " +
                std::to_string(header.count) + " values of the array");
  std::ifstream in = openNpy(path);
  const size_t item_size = static_cast<size_t>(header.item_size);
  const std::string bytes = readBytes(in, path, header.data_offset + first * item_size, count * item_size);
  if (bytes.size() != count * item_size) throw Error(path + ": truncated .npy data (the file shrank while read)");
  std::vector<double> values(count);
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  for (size_t i = 0; i < count; ++i) {
    const uint64_t bits = littleEndian(data + i * item_size, header.item_size);
    if (item_size == 4) {
      const uint32_t narrow = static_cast<uint32_t>(bits);
      float value;
      std::memcpy(&value, &narrow, sizeof value);
      values[i] = value;
    } else {
      double value;
      std::memcpy(&value, &bits, sizeof value);
      values[i] = value;
    }
  }
  return values;
}

NpyArray readNpy(const std::string& path) {
  const NpyHeader header = readNpyHeader(path);
  NpyArray array;
  array.shape = header.shape;
  array.data = readNpyValues(path, header, 0, header.count);
  return array;
}

std::string shapeText(const std::vector<size_t>& shape) {
  std::string text = "(";
  for (size_t i = 0; i < shape.size(); ++i) text += (i ? " x " : "") + std::to_string(shape[i]);
  return text + ")";
}

std::string npyHeader(const std::vector<size_t>& shape) {
  std::string dict = "{'descr': '<f8', 'fortran_order': False, 'shape': " + formatShape(shape) + ", }";
  if (!shape.empty()) {
    const size_t digits = std::to_string(shape[0]).size();
    if (digits < kGrowthAxisMaxDigits) dict.append(kGrowthAxisMaxDigits - digits, ' ');
  }
  // numpy pads with spaces so the data is 64-byte aligned, always adding at least one space (a
  // whole 64 when already aligned), then ends the header with '\n'.
  const size_t unpadded = kMagicLength + 2 + 2 + dict.size() + 1;
  dict.append(kAlign - unpadded % kAlign, ' ');
  dict += '\n';
  if (dict.size() > 0xffff)
    throw Error("cannot write .npy: shape " + formatShape(shape) + " is too long");

  std::string bytes(kMagic, kMagicLength);
  bytes += '\x01';
  bytes += '\x00';
  appendLittleEndian(bytes, dict.size(), 2);
  return bytes + dict;
}

std::string npyData(const double* values, size_t count) {
  std::string bytes;
  bytes.reserve(count * 8);
  for (size_t i = 0; i < count; ++i) {
    uint64_t bits;
    std::memcpy(&bits, &values[i], sizeof bits);
    appendLittleEndian(bytes, bits, 8);
  }
  return bytes;
}

std::string npyBytes(const std::vector<size_t>& shape, const std::vector<double>& data) {
  size_t count = 1;
  for (size_t extent : shape) count *= extent;
  if (count != data.size())
    throw Error("cannot write .npy: shape " + formatShape(shape) + " holds " +
                std::to_string(count) + " values but " + std::to_string(data.size()) + " were given");
  return npyHeader(shape) + npyData(data.data(), data.size());
}

void writeNpy(const std::string& path, const std::vector<size_t>& shape, const std::vector<double>& data) {
  std::string bytes;
  try {
    bytes = npyBytes(shape, data);
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
  writeFileAtomically(path, bytes);
}

}  // namespace kinefit::internal
