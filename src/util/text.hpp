// Text helpers shared by the line-based readers (qpos files, joint-set and frame-range specs) and
// their messages, so that every reader trims, splits and parses numbers the same way.
#pragma once

#include <string>
#include <vector>

namespace kinefit::internal {

// text without leading and trailing white space (also the carriage returns of files written on
// Windows).
std::string trim(const std::string& text);

// The trimmed cells of a line split at separator; a trailing separator gives a last empty cell,
// so "a,b," has three cells and a ragged row is seen as one.
std::vector<std::string> splitCells(const std::string& line, char separator);

// True when the whole cell is one number (strtod: also "inf" and "nan"; check isfinite after).
bool parseNumber(const std::string& cell, double* value);

// text with its ASCII letters in lower case, for names compared without case ("inDegrees", "TIME").
std::string lowercase(std::string text);

// The extension of path with its dot, lower case (".csv"), or "" without one.
std::string lowerExtension(const std::string& path);

// Up to limit names joined by ", ", then "and N more", so that a message stays one readable line.
std::string nameList(const std::vector<std::string>& names, size_t limit = 12);

// The cell as it may appear in a one-line message: control characters as '?', at most 40 characters.
std::string printableCell(const std::string& cell);

// printableCell in single quotes, for a token echoed in a message.
std::string quoted(const std::string& token);

}  // namespace kinefit::internal
