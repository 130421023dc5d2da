// runChild: the child's stdout, exit status, wall time and its own peak memory.
#include "child_process.hpp"
#include "test_support.hpp"

namespace kinefit {
namespace {

TEST(ChildProcess, CapturesStdoutAndExitStatus) {
  const ChildRun run = runChild("/bin/sh", {"-c", "echo hello; echo world; exit 3"});
  EXPECT_EQ(run.out, "hello\nworld\n");
  EXPECT_EQ(run.status, 3);
  EXPECT_GT(run.seconds, 0);
  EXPECT_EQ(runChild("/nonexistent/program", {}).status, 127);
}

TEST(ChildProcess, PeakMemoryIsTheChildsOwn) {
  // The shell holds a 60 MB string; `true` holds next to nothing. Neither includes this process.
  const ChildRun big = runChild("/bin/sh", {"-c", "x=$(head -c 60000000 /dev/zero | tr '\\0' a); echo ${#x}"});
  EXPECT_EQ(big.out, "60000000\n");
  EXPECT_GT(big.peak_rss_kb, 55000);
  const ChildRun small = runChild("/bin/true", {});
  EXPECT_GT(small.peak_rss_kb, 0);
  EXPECT_LT(small.peak_rss_kb, 20000);
}

}  // namespace
}  // namespace kinefit
