#include "util/progress.hpp"

#include <unistd.h>

#include <cstdio>
#include <iostream>

#include "kinefit/interrupt.hpp"

namespace kinefit::internal {

Progress::Progress(std::string label, int total, bool quiet, std::ostream& out)
    // Only the real stderr can be a terminal; any other stream (a log, a test's buffer) gets
    // plain lines.
    : label_(std::move(label)), total_(total), quiet_(quiet), terminal_(&out == &std::cerr && isatty(STDERR_FILENO)),
      out_(out),
      start_(std::chrono::steady_clock::now()), last_print_(start_) {}

double Progress::elapsedSeconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::update(int done) {
  throwIfStopRequested();  // every long loop reports progress, so this is where a stop takes effect
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  // A terminal gets a refreshed line several times a second; a log file one line every 2 s.
  const double interval = terminal_ ? 0.2 : 2.0;
  if (std::chrono::duration<double>(now - last_print_).count() < interval) return;
  last_print_ = now;
  print(done, false);
}

void Progress::finish() {
  if (quiet_) return;
  print(total_, true);
}

void Progress::print(int done, bool final) {
  const double elapsed = elapsedSeconds();
  const double rate = elapsed > 0 ? done / elapsed : 0;
  const double left = rate > 0 ? (total_ - done) / rate : 0;
  char line[256];
  if (final) {
    std::snprintf(line, sizeof line, "%s: %d/%d frames in %.2f s (%.0f frames/s)", label_.c_str(), done,
                  total_, elapsed, rate);
  } else {
    std::snprintf(line, sizeof line, "%s: %d/%d frames, %.0f frames/s, %.1f s left", label_.c_str(), done,
                  total_, rate, left);
  }
  if (terminal_) {
    out_ << '\r' << line << "\033[K" << (final ? "\n" : "") << std::flush;
  } else {
    out_ << line << '\n' << std::flush;
  }
}

}  // namespace kinefit::internal
