// A request to stop long work (kinefit/interrupt.hpp): one lock-free atomic that a signal handler
// sets and the work polls.
#include "kinefit/interrupt.hpp"

#include <atomic>
#include <csignal>

namespace kinefit {
namespace {

std::atomic<int> requested_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "a signal handler may only touch lock-free atomics");

}  // namespace

void requestStop(int signal) noexcept {
  int none = 0;
  requested_signal.compare_exchange_strong(none, signal);
}

void clearStopRequest() noexcept { requested_signal.store(0); }

int stopRequested() noexcept { return requested_signal.load(std::memory_order_relaxed); }

std::string signalName(int signal) {
  if (signal == SIGINT) return "SIGINT";
  if (signal == SIGTERM) return "SIGTERM";
  return "signal " + std::to_string(signal);
}

void throwIfStopRequested() {
  if (const int signal = stopRequested()) throw Interrupted(signal, "stopped by " + signalName(signal));
}

}  // namespace kinefit
