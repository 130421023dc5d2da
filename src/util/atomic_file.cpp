#include "util/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "kinefit/error.hpp"

namespace kinefit::internal {
namespace fs = std::filesystem;
namespace {

// Numbers temporary files within this process; atomic because fits run in several threads.
long nextTemporaryNumber() {
  static std::atomic<long> counter{0};
  return counter++;
}

std::string systemReason(int error) { return error == ENOSPC ? "no space left on the device (disk full)" : std::strerror(error); }

}  // namespace

std::string uniqueTemporaryPath(const std::string& prefix, const std::string& suffix) {
  const std::string name = prefix + std::to_string(getpid()) + "_" + std::to_string(nextTemporaryNumber()) + suffix;
  return (fs::temp_directory_path() / name).string();
}

std::string temporaryPathBeside(const std::string& path) {
  return path + ".tmp-" + std::to_string(getpid()) + "-" + std::to_string(nextTemporaryNumber());
}

FileWriter::FileWriter(const std::string& path, const std::string& shown_as) : shown_as_(shown_as) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd_ < 0) throw Error(shown_as + ": cannot open for writing: " + systemReason(errno));
}

FileWriter::~FileWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void FileWriter::write(const void* data, size_t size) {
  const char* bytes = static_cast<const char*>(data);
  size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd_, bytes + done, size - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw Error(shown_as_ + ": write failed: " + systemReason(errno));
    done += static_cast<size_t>(n);
  }
}

void FileWriter::close() {
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) throw Error(shown_as_ + ": write failed: " + systemReason(errno));
}

ScratchFile::~ScratchFile() { std::remove(path_.c_str()); }

void writeWholeFile(const std::string& path, const std::string& bytes, const std::string& shown_as) {
  FileWriter file(path, shown_as);
  file.write(bytes);
  file.close();
}

std::string readWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open for reading (no such file, or permissions?)");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (in.bad()) throw Error(path + ": read error");
  return bytes.str();
}

void writeFileAtomically(const std::string& path, const std::string& bytes) {
  const std::string temporary = temporaryPathBeside(path);
  try {
    writeWholeFile(temporary, bytes, path);
  } catch (const Error&) {
    std::remove(temporary.c_str());
    throw;
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const int error = errno;
    std::remove(temporary.c_str());
    throw Error(path + ": cannot rename the temporary file into place: " + systemReason(error));
  }
}

OutputFiles::OutputFiles(std::string dir) : dir_(std::move(dir)) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (!fs::is_directory(dir_)) {
    throw Error(dir_ + ": cannot create the output folder" + (ec ? ": " + ec.message() : std::string()));
  }
}

OutputFiles::~OutputFiles() {
  if (committed_) return;
  for (const auto& file : files_) std::remove(file.first.c_str());
}

std::string OutputFiles::add(const std::string& name) {
  const std::string path = (fs::path(dir_) / name).string();
  files_.emplace_back(temporaryPathBeside(path), path);
  return files_.back().first;
}

void OutputFiles::write(const std::string& name, const std::string& bytes) {
  const std::string temporary = add(name);
  writeWholeFile(temporary, bytes, files_.back().second);  // the destructor removes a partial file
}

void OutputFiles::commit() {
  for (const auto& [temporary, path] : files_) {
    if (std::rename(temporary.c_str(), path.c_str()) != 0) {
      throw Error(path + ": cannot rename the temporary file into place: " + systemReason(errno));
    }
  }
  committed_ = true;
}

}  // namespace kinefit::internal
