// Running programs as child processes to measure them: their wall time, their stdout, and their
// peak resident memory from wait4, which counts each child alone (in-process counters would
// include whatever the parent allocated before, and never go down).
#pragma once

#include <string>
#include <vector>

namespace kinefit::internal {

struct ChildRun {
  int status = -1;        // exit status; 128 + signal number when killed by a signal
  std::string out;        // everything it wrote to stdout
  double seconds = 0;     // wall time from fork to exit [s]
  long peak_rss_kb = 0;   // ru_maxrss of the child [KiB]
};

// Runs program with args (argv[1..]), stdin from /dev/null, stderr inherited, stdout captured.
// Throws kinefit::Error when the process cannot be started (the exec failure shows as status 127).
ChildRun runChild(const std::string& program, const std::vector<std::string>& args);

// Runs one child per argument list, all at the same time, as runChild runs one; the runs come back
// in the order of the lists. Used to measure what the machine gives several independent processes
// at once. Throws kinefit::Error when a process cannot be started (those already started are
// waited for first).
std::vector<ChildRun> runChildrenAtOnce(const std::string& program,
                                        const std::vector<std::vector<std::string>>& args_per_child);

}  // namespace kinefit::internal
