// Finding shipped files (mjcf/, models/) from wherever kinefit runs: the given path if it exists,
// else the source tree the binary was built from, else the installed data directory.
#pragma once

#include <string>

namespace kinefit::internal {

// Returns path itself when it names an existing file or folder; otherwise the same relative path
// under the source tree or the installed share/kinefit folder if it exists there; otherwise path
// unchanged (so the caller's "not found" message names what the user typed).
std::string resolveDataPath(const std::string& path);

// The folder holding the shipped layouts (models/).
std::string modelsDirectory();

}  // namespace kinefit::internal
