// Running a program as a child process to measure it: its wall time, its stdout, and its peak
// resident memory from wait4, which counts the child alone (in-process counters would include
// whatever the parent allocated before, and never go down).
#pragma once

#include <string>
#include <vector>

namespace kinefit {

struct ChildRun {
  int status = -1;        // exit status; 128 + signal number when killed by a signal
  std::string out;        // everything it wrote to stdout
  double seconds = 0;     // wall time from fork to exit [s]
  long peak_rss_kb = 0;   // ru_maxrss of the child [KiB]
};

// Runs program with args (argv[1..]), stdin from /dev/null, stderr inherited, stdout captured.
// Throws kinefit::Error when the process cannot be started (the exec failure shows as status 127).
ChildRun runChild(const std::string& program, const std::vector<std::string>& args);

}  // namespace kinefit
