#include "util/atomic_file.hpp"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "kinefit/error.hpp"

namespace kinefit::internal {
namespace {

// Numbers temporary files within this process; atomic because fits run in several threads.
long nextTemporaryNumber() {
  static std::atomic<long> counter{0};
  return counter++;
}

}  // namespace

std::string uniqueTemporaryPath(const std::string& prefix, const std::string& suffix) {
  const std::string name = prefix + std::to_string(getpid()) + "_" + std::to_string(nextTemporaryNumber()) + suffix;
  return (std::filesystem::temp_directory_path() / name).string();
}

void writeFileAtomically(const std::string& path, const std::string& bytes) {
  const std::string temporary = path + ".tmp-" + std::to_string(getpid()) + "-" + std::to_string(nextTemporaryNumber());
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(path + ": cannot open for writing");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) {
      std::remove(temporary.c_str());
      throw Error(path + ": write failed (disk full?)");
    }
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    std::remove(temporary.c_str());
    throw Error(path + ": cannot rename the temporary file into place");
  }
}

}  // namespace kinefit::internal
