#include "render/video_pipe.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "kinefit/error.hpp"
#include "util/atomic_file.hpp"

namespace kinefit::internal {
namespace fs = std::filesystem;
namespace {

// The last non-empty line of ffmpeg's log, for a one-line message.
std::string lastLine(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  }
  return last.empty() ? "no message" : last;
}

// Writes all of bytes to fd with SIGPIPE blocked on this thread, so that an ffmpeg that died
// gives EPIPE here instead of killing the process; a SIGPIPE left pending is consumed.
bool writeAll(int fd, const unsigned char* bytes, size_t size) {
  sigset_t pipe_signal, previous;
  sigemptyset(&pipe_signal);
  sigaddset(&pipe_signal, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_signal, &previous);
  bool ok = true;
  while (size > 0) {
    const ssize_t n = ::write(fd, bytes, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ok = false;
      break;
    }
    bytes += n;
    size -= static_cast<size_t>(n);
  }
  if (!ok) {
    const timespec no_wait = {0, 0};
    while (sigtimedwait(&pipe_signal, nullptr, &no_wait) > 0) {
    }
  }
  pthread_sigmask(SIG_SETMASK, &previous, nullptr);
  return ok;
}

}  // namespace

std::string findOnPath(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const fs::path candidate = fs::path(dir) / program;
    if (access(candidate.c_str(), X_OK) == 0 && fs::is_regular_file(candidate)) return candidate.string();
  }
  return "";
}

std::vector<std::string> ffmpegArguments(int width, int height, double fps, const std::string& path) {
  char rate[32];
  std::snprintf(rate, sizeof rate, "%.6g", fps);
  // -threads 1: the renderer has the other core; bitexact: no encoder version in the file.
  return {"-loglevel", "error", "-nostdin", "-y", "-f", "rawvideo", "-pix_fmt", "rgb24", "-s",
          std::to_string(width) + "x" + std::to_string(height), "-r", rate, "-i", "-", "-c:v", "libx264",
          "-preset", "veryfast", "-crf", "20", "-threads", "1", "-pix_fmt", "yuv420p", "-movflags", "+faststart",
          "-fflags", "+bitexact", "-flags", "+bitexact", "-f", "mp4", path};
}

std::string checkCanEncode(int width, int height) {
  if (width % 2 || height % 2) {
    throw Error("render: an .mp4 needs an even width and height (H.264 in yuv420p), got --size " +
                std::to_string(width) + "x" + std::to_string(height));
  }
  const std::string ffmpeg = findOnPath("ffmpeg");
  if (ffmpeg.empty()) {
    throw Error("render: ffmpeg is not on PATH; it encodes the .mp4 (Debian: apt-get install ffmpeg), or give "
                "--out a .png or a folder");
  }
  return ffmpeg;
}

VideoPipe::VideoPipe(const std::string& path, int width, int height, double fps)
    : path_(path), width_(width), height_(height) {
  const std::string ffmpeg = checkCanEncode(width, height);
  std::vector<std::string> storage = ffmpegArguments(width, height, fps, path);
  storage.insert(storage.begin(), ffmpeg);
  std::vector<char*> argv;
  for (std::string& s : storage) argv.push_back(s.data());
  argv.push_back(nullptr);
  log_path_ = uniqueTemporaryPath("kinefit_ffmpeg_", ".log");
  const int log_fd = open(log_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  int fds[2];
  if (log_fd < 0 || pipe2(fds, O_CLOEXEC) != 0) {
    if (log_fd >= 0) close(log_fd);
    throw Error(std::string("render: cannot start ffmpeg: ") + std::strerror(errno));
  }
  pid_ = fork();
  if (pid_ == 0) {
    dup2(fds[0], STDIN_FILENO);
    dup2(log_fd, STDERR_FILENO);
    const int null_fd = open("/dev/null", O_WRONLY);
    if (null_fd >= 0) dup2(null_fd, STDOUT_FILENO);
    execv(argv[0], argv.data());
    _exit(127);
  }
  close(fds[0]);
  close(log_fd);
  if (pid_ < 0) {
    close(fds[1]);
    fs::remove(log_path_);
    throw Error(std::string("render: cannot start ffmpeg: ") + std::strerror(errno));
  }
  stdin_fd_ = fds[1];
}

VideoPipe::~VideoPipe() {
  if (stdin_fd_ >= 0) close(stdin_fd_);
  if (pid_ > 0) {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
  std::error_code ignored;
  if (!log_path_.empty()) fs::remove(log_path_, ignored);
}

void VideoPipe::fail(const std::string& what) {
  if (stdin_fd_ >= 0) close(stdin_fd_);
  stdin_fd_ = -1;
  int status = 0;
  if (pid_ > 0) waitpid(pid_, &status, 0);
  pid_ = -1;
  throw Error("render: ffmpeg " + what + " writing " + path_ + ": " + lastLine(log_path_));
}

void VideoPipe::write(const Image& frame) {
  if (frame.width != width_ || frame.height != height_) {
    throw Error("render: a " + std::to_string(frame.width) + "x" + std::to_string(frame.height) +
                " frame for a video of " + std::to_string(width_) + "x" + std::to_string(height_));
  }
  if (!writeAll(stdin_fd_, frame.rgb.data(), frame.rgb.size())) fail("stopped reading");
}

void VideoPipe::finish() {
  close(stdin_fd_);
  stdin_fd_ = -1;
  int status = 0;
  while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string code = WIFEXITED(status) ? "exited with status " + std::to_string(WEXITSTATUS(status))
                                               : "was killed by signal " + std::to_string(WTERMSIG(status));
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127) throw Error("render: ffmpeg could not be executed");
    throw Error("render: ffmpeg " + code + " writing " + path_ + ": " + lastLine(log_path_));
  }
}

}  // namespace kinefit::internal
