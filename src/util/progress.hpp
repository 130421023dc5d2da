// Progress of long work on stderr: items done, rate and time left, at most a few lines a second.
#pragma once

#include <chrono>
#include <ostream>
#include <string>

namespace kinefit::internal {

class Progress {
 public:
  // Reports nothing when quiet; label names the work ("fit"); the items are frames.
  Progress(std::string label, int total, bool quiet, std::ostream& out);
  // Called after each item; prints when enough time has passed since the last line. Throws
  // kinefit::Interrupted when a stop was requested (kinefit/interrupt.hpp), quiet or not.
  void update(int done);
  // Prints the final line (done, total time, rate).
  void finish();
  double elapsedSeconds() const;

 private:
  void print(int done, bool final);
  std::string label_;
  int total_;
  bool quiet_;
  bool terminal_;
  std::ostream& out_;
  std::chrono::steady_clock::time_point start_, last_print_;
};

}  // namespace kinefit::internal
