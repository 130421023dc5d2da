#include "util/text.hpp"

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <sstream>

namespace kinefit::internal {

std::string trim(const std::string& text) {
  const char* space = " \t\r\n\v\f";
  const size_t begin = text.find_first_not_of(space);
  if (begin == std::string::npos) return "";
  const size_t end = text.find_last_not_of(space);
  return text.substr(begin, end - begin + 1);
}

std::vector<std::string> splitCells(const std::string& line, char separator) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, separator)) cells.push_back(trim(cell));
  if (!line.empty() && line.back() == separator) cells.push_back("");
  return cells;
}

bool parseNumber(const std::string& cell, double* value) {
  if (cell.empty()) return false;
  char* end = nullptr;
  *value = std::strtod(cell.c_str(), &end);
  return end == cell.c_str() + cell.size();
}

std::string lowercase(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

std::string lowerExtension(const std::string& path) {
  return lowercase(std::filesystem::path(path).extension().string());
}

std::string nameList(const std::vector<std::string>& names, size_t limit) {
  std::string text;
  for (size_t i = 0; i < names.size() && i < limit; ++i) text += (i ? ", " : "") + names[i];
  if (names.size() > limit) text += " and " + std::to_string(names.size() - limit) + " more";
  return text;
}

std::string printableCell(const std::string& cell) {
  constexpr size_t kLimit = 40;
  std::string out;
  for (char c : cell.substr(0, kLimit)) {
    const unsigned char u = static_cast<unsigned char>(c);
    out += u < 0x20 || u == 0x7f ? '?' : c;
  }
  if (cell.size() > kLimit) out += "...";
  return out;
}

std::string quoted(const std::string& token) { return "'" + printableCell(token) + "'"; }

}  // namespace kinefit::internal
