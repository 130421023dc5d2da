#include "util/child_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "kinefit/error.hpp"

namespace kinefit::internal {

namespace {

struct StartedChild {
  pid_t pid = -1;
  int stdout_fd = -1;
  std::chrono::steady_clock::time_point started;
};

StartedChild startChild(const std::string& program, const std::vector<std::string>& args) {
  // Everything the child needs is built before fork: after it, only async-signal-safe calls.
  std::vector<std::string> storage;
  storage.push_back(program);
  storage.insert(storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& s : storage) argv.push_back(s.data());
  argv.push_back(nullptr);

  // Close-on-exec from the start: a child must not inherit the read ends of its siblings'
  // pipes (dup2 below clears the flag on the child's own stdout).
  int pipe_fds[2];
  if (pipe2(pipe_fds, O_CLOEXEC) != 0) throw Error(std::string("cannot create a pipe: ") + std::strerror(errno));
  StartedChild child;
  child.started = std::chrono::steady_clock::now();
  child.pid = fork();
  if (child.pid < 0) {
    close(pipe_fds[0]);
    close(pipe_fds[1]);
    throw Error(std::string("cannot start a child process: ") + std::strerror(errno));
  }
  if (child.pid == 0) {
    dup2(pipe_fds[1], STDOUT_FILENO);
    close(pipe_fds[0]);
    close(pipe_fds[1]);
    const int null_fd = open("/dev/null", O_RDONLY);
    if (null_fd >= 0) dup2(null_fd, STDIN_FILENO);
    if (null_fd > STDIN_FILENO) close(null_fd);
    execv(argv[0], argv.data());
    _exit(127);
  }
  close(pipe_fds[1]);
  child.stdout_fd = pipe_fds[0];
  return child;
}

// Reads every child's stdout until all have closed it, whichever writes first. If poll itself
// fails, the pipes still open are closed: a child writing to one then gets SIGPIPE and ends
// instead of blocking the wait for it.
void drainOutputs(std::vector<StartedChild>& children, std::vector<ChildRun>& runs) {
  std::vector<pollfd> fds;
  for (const StartedChild& child : children) fds.push_back({child.stdout_fd, POLLIN, 0});
  size_t open_count = fds.size();
  char chunk[4096];
  while (open_count > 0) {
    if (poll(fds.data(), fds.size(), -1) < 0) {
      if (errno == EINTR) continue;
      for (pollfd& fd : fds) {
        if (fd.fd >= 0) close(fd.fd);
      }
      break;
    }
    for (size_t i = 0; i < fds.size(); ++i) {
      if (fds[i].fd < 0 || fds[i].revents == 0) continue;
      const ssize_t n = read(fds[i].fd, chunk, sizeof chunk);
      if (n > 0) {
        runs[i].out.append(chunk, static_cast<size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        close(fds[i].fd);
        fds[i].fd = -1;  // poll ignores negative descriptors
        --open_count;
      }
    }
  }
}

void waitFor(const StartedChild& child, ChildRun* run) {
  int status = 0;
  struct rusage usage {};
  while (wait4(child.pid, &status, 0, &usage) < 0 && errno == EINTR) {
  }
  run->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - child.started).count();
  run->peak_rss_kb = usage.ru_maxrss;  // KiB on Linux
  run->status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace

std::vector<ChildRun> runChildrenAtOnce(const std::string& program,
                                        const std::vector<std::vector<std::string>>& args_per_child) {
  std::vector<StartedChild> children;
  std::vector<ChildRun> runs;
  // A child's wall time ends when wait4 returns; the waits follow the order of the lists, so a
  // child that exits early is timed late by up to its siblings' remaining time. The benchmark
  // reads the times each child measured itself for that reason.
  auto finish = [&]() {
    runs.resize(children.size());
    drainOutputs(children, runs);
    for (size_t i = 0; i < children.size(); ++i) waitFor(children[i], &runs[i]);
  };
  try {
    for (const std::vector<std::string>& args : args_per_child) children.push_back(startChild(program, args));
  } catch (...) {  // the children already started are still read and waited for: no zombies
    finish();
    throw;
  }
  finish();
  return runs;
}

ChildRun runChild(const std::string& program, const std::vector<std::string>& args) {
  return runChildrenAtOnce(program, {args}).front();
}

}  // namespace kinefit::internal
