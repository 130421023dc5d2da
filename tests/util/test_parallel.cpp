// parallelFor: every index runs exactly once on up to the asked threads, results land in their
// own slots whatever the thread count, and the lowest index's error is the one reported.
#include <atomic>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include "util/parallel.hpp"
#include "kinefit/fit.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

TEST(Parallel, RunsEveryIndexOnceOnSeveralThreads) {
  std::vector<std::atomic<int>> runs(100);
  std::mutex mutex;
  std::set<std::thread::id> threads;
  parallelFor(100, 3, [&](int i) {
    ++runs[i];
    std::this_thread::sleep_for(std::chrono::milliseconds(1));  // lets every worker get a turn
    std::lock_guard<std::mutex> lock(mutex);
    threads.insert(std::this_thread::get_id());
  });
  for (int i = 0; i < 100; ++i) EXPECT_EQ(runs[i].load(), 1) << i;
  EXPECT_GE(threads.size(), 2u);
  EXPECT_LE(threads.size(), 3u);
}

TEST(Parallel, OneThreadRunsInTheCallersThreadInOrder) {
  std::vector<int> order;
  const auto caller = std::this_thread::get_id();
  parallelFor(5, 1, [&](int i) {
    EXPECT_EQ(std::this_thread::get_id(), caller);
    order.push_back(i);
  });
  EXPECT_EQ(order, std::vector<int>({0, 1, 2, 3, 4}));
  parallelFor(0, 4, [&](int) { ADD_FAILURE() << "no job for count 0"; });
}

TEST(Parallel, RethrowsTheLowestIndexsErrorAfterRunningTheRest) {
  std::atomic<int> ran{0};
  const std::string message = errorOf([&] {
    parallelFor(20, 4, [&](int i) {
      ++ran;
      if (i == 13 || i == 4) throw Error("job " + std::to_string(i));
    });
  });
  EXPECT_EQ(message, "job 4");
  EXPECT_EQ(ran.load(), 20);
}

TEST(Parallel, ThreadCountChecks) {
  EXPECT_GE(defaultThreadCount(), 1);
  EXPECT_EQ(errorOf([] { validateThreadCount("fit", 0); }), "fit: --threads must be at least 1, got 0");
  EXPECT_EQ(errorOf([] { validateThreadCount("bench", 1); }), "");
}

}  // namespace
}  // namespace kinefit::internal
