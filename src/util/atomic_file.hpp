// Layer util/: helpers that know nothing of models or fits: atomic file writes, .npy files,
// text parsing, shipped paths, threads, progress lines, child processes, the median. May include
// no other layer of src/, only include/kinefit/.
//
// Writing output files so that a failure never leaves a half-written file behind.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace kinefit::internal {

// Writes bytes to path.tmp-<pid>-<n> (n unique per call, so threads never share one) and renames
// it onto path; throws kinefit::Error naming path and the system's reason (a full disk, say) and
// removes the temporary file.
void writeFileAtomically(const std::string& path, const std::string& bytes);

// path.tmp-<pid>-<n>: a temporary name beside path that no other call of this process gets.
std::string temporaryPathBeside(const std::string& path);

// Writes bytes to a new file at path (replacing one that is there); throws kinefit::Error that
// names shown_as (the file the user asked for, when path is its temporary name) and the
// system's reason, leaving whatever part was written for the caller to remove.
void writeWholeFile(const std::string& path, const std::string& bytes, const std::string& shown_as);

// The bytes of the file at path; throws kinefit::Error naming it when it cannot be opened or read.
std::string readWholeFile(const std::string& path);

// A file written in pieces (an output too long to hold in memory), through POSIX calls so that a
// failure names the system's reason; errors name shown_as (the file the user asked for).
class FileWriter {
 public:
  FileWriter(const std::string& path, const std::string& shown_as);
  ~FileWriter();  // closes the file if close() was not called (an error path)
  FileWriter(const FileWriter&) = delete;
  FileWriter& operator=(const FileWriter&) = delete;
  void write(const void* data, size_t size);
  void write(const std::string& bytes) { write(bytes.data(), bytes.size()); }
  // Closes the file; throws for a write error the system reports only now (NFS, quotas).
  void close();

 private:
  int fd_ = -1;
  std::string shown_as_;
};

// A working file of this process, removed when this is destroyed (after an error or a stop too).
class ScratchFile {
 public:
  explicit ScratchFile(std::string path) : path_(std::move(path)) {}
  ~ScratchFile();
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// A set of files in one folder written under temporary names and renamed into place together by
// commit(), in the order they were added: until then every file that was there stays as it was,
// and a set that is destroyed uncommitted (an error, a stop) removes its temporary files. Put
// the file that marks a complete set (fit.json) last.
class OutputFiles {
 public:
  // Creates dir and its parents; throws kinefit::Error when it cannot (a file in the way, no
  // permission).
  explicit OutputFiles(std::string dir);
  ~OutputFiles();
  OutputFiles(const OutputFiles&) = delete;
  OutputFiles& operator=(const OutputFiles&) = delete;

  const std::string& dir() const { return dir_; }
  // The temporary path that name (a file name in dir) is to be written to, for writers that
  // stream; the file is renamed onto dir/name by commit().
  std::string add(const std::string& name);
  // Writes bytes as name.
  void write(const std::string& name, const std::string& bytes);
  // Renames every file into place; throws kinefit::Error when a rename fails.
  void commit();

 private:
  std::string dir_;
  std::vector<std::pair<std::string, std::string>> files_;  // (temporary, final) paths
  bool committed_ = false;
};

// A file name in the system's temporary folder that no other call of this process, in any
// thread, and no other process gets: <temp>/<prefix><pid>_<n><suffix>.
std::string uniqueTemporaryPath(const std::string& prefix, const std::string& suffix);

}  // namespace kinefit::internal
