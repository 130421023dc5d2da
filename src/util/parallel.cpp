#include "util/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <string>
#include <thread>
#include <vector>

#include "kinefit/error.hpp"
#include "kinefit/fit.hpp"

namespace kinefit {

int defaultThreadCount() {
  const unsigned cores = std::thread::hardware_concurrency();
  return cores > 0 ? static_cast<int>(cores) : 1;
}

}  // namespace kinefit

namespace kinefit::internal {

void validateThreadCount(const char* command, int threads) {
  if (threads < 1) {
    throw Error(std::string(command) + ": --threads must be at least 1, got " + std::to_string(threads));
  }
}

void parallelFor(int count, int threads, const std::function<void(int)>& job) {
  if (count <= 0) return;
  std::vector<std::exception_ptr> errors(count);
  std::atomic<int> next{0};
  // Jobs differ in length (sequences of different sizes), so indices are taken one at a time
  // rather than split into fixed blocks up front.
  auto work = [&]() {
    for (int i = next++; i < count; i = next++) {
      try {
        job(i);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  const int workers = std::max(1, std::min(threads, count));
  std::vector<std::thread> pool;
  pool.reserve(workers - 1);
  for (int t = 1; t < workers; ++t) pool.emplace_back(work);
  work();
  for (std::thread& thread : pool) thread.join();
  for (const std::exception_ptr& error : errors) {
    if (error) std::rethrow_exception(error);
  }
}

}  // namespace kinefit::internal
