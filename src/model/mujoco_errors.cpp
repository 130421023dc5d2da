#include "model/mujoco_errors.hpp"

#include <mujoco/mujoco.h>

#include <atomic>
#include <mutex>

#include "kinefit/error.hpp"

namespace kinefit::internal {
namespace {

std::atomic<int> g_warning_count{0};
std::mutex g_warning_mutex;
std::string g_last_warning;

// MuJoCo is C, but Debian builds it with unwind tables (the x86-64 default), so an exception
// thrown here unwinds through its frames back to our caller.
void throwingErrorHandler(const char* message) {
  throw Error(std::string("MuJoCo error: ") + message);
}

void recordingWarningHandler(const char* message) {
  ++g_warning_count;
  std::lock_guard<std::mutex> lock(g_warning_mutex);
  g_last_warning = message;
}

}  // namespace

void installMujocoErrorHandlers() {
  mju_user_error = throwingErrorHandler;
  mju_user_warning = recordingWarningHandler;
}

void ensureMujocoErrorHandlers() {
  if (!mju_user_error) mju_user_error = throwingErrorHandler;
  if (!mju_user_warning) mju_user_warning = recordingWarningHandler;
}

int mujocoWarningCount() { return g_warning_count.load(); }

std::string lastMujocoWarning() {
  std::lock_guard<std::mutex> lock(g_warning_mutex);
  return g_last_warning;
}

void resetMujocoWarnings() {
  g_warning_count = 0;
  std::lock_guard<std::mutex> lock(g_warning_mutex);
  g_last_warning.clear();
}

}  // namespace kinefit::internal
