#include "util/paths.hpp"

#include <filesystem>

namespace kinefit::internal {
namespace fs = std::filesystem;

std::string resolveDataPath(const std::string& path) {
  std::error_code ec;
  if (fs::exists(path, ec) || fs::path(path).is_absolute()) return path;
  for (const char* base : {KINEFIT_SOURCE_DIR, KINEFIT_DATA_DIR}) {
    const fs::path candidate = fs::path(base) / path;
    if (fs::exists(candidate, ec)) return candidate.string();
  }
  return path;
}

std::string modelsDirectory() { return resolveDataPath("models"); }

}  // namespace kinefit::internal
