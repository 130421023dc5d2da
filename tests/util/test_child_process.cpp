// runChild: the child's stdout, exit status, wall time and its own peak memory; runChildrenAtOnce:
// the same for children that run at the same time.
#include "util/child_process.hpp"

#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace kinefit::internal {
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

TEST(ChildProcess, ChildrenAtOnceOverlapAndTheirPipesAreReadTogether) {
  // Each child announces itself with a file and waits for its sibling's (so both are alive
  // together), writes more than a pipe holds, then says it is done and waits for its sibling to
  // be done too. Were the pipes read one after the other, the second child would block on its
  // full pipe before saying it is done, and the first would give up after 10 s without "met".
  const std::string dir = testing::TempDir() + "/kinefit_children_" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  auto waitFor = [&](const std::string& file) {
    return "i=0; while [ ! -e " + dir + "/" + file + " ] && [ $i -lt 1000 ]; do sleep 0.01; i=$((i+1)); done; ";
  };
  auto child = [&](const std::string& me, const std::string& sibling, int code) {
    return std::vector<std::string>{
        "-c", "touch " + dir + "/" + me + "; " + waitFor(sibling) + "head -c 200000 /dev/zero | tr '\\0' " + me +
                  "; touch " + dir + "/done_" + me + "; " + waitFor("done_" + sibling) + "[ -e " + dir + "/done_" +
                  sibling + " ] && echo met; exit " + std::to_string(code)};
  };
  const std::vector<ChildRun> runs = runChildrenAtOnce("/bin/sh", {child("a", "b", 4), child("b", "a", 5)});
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].out, std::string(200000, 'a') + "met\n");
  EXPECT_EQ(runs[1].out, std::string(200000, 'b') + "met\n");
  EXPECT_EQ(runs[0].status, 4);
  EXPECT_EQ(runs[1].status, 5);
  std::filesystem::remove_all(dir);
}

TEST(ChildProcess, ChildrenAtOnceThatCannotStartEachReport127) {
  const std::vector<ChildRun> runs = runChildrenAtOnce("/nonexistent/program", {{}, {"x"}});
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].status, 127);
  EXPECT_EQ(runs[1].status, 127);
  EXPECT_EQ(runs[1].out, "");
}

}  // namespace
}  // namespace kinefit::internal
