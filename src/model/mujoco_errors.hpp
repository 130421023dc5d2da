// MuJoCo's default error handler prints "Press Enter to exit" and blocks on stdin, which hangs
// tests and batch jobs; these handlers turn MuJoCo errors into kinefit::Error and count warnings.
#pragma once

#include <string>

namespace kinefit::internal {

// Installs mju_user_error (throws kinefit::Error) and mju_user_warning (records the message).
// Call once at start-up of every executable and test binary; calling again is harmless.
void installMujocoErrorHandlers();

// The same, but only where the process has no handler of its own: every model load calls it,
// so that a library user never meets the blocking default.
void ensureMujocoErrorHandlers();

// Number of MuJoCo warnings seen since start-up (or since the last reset).
int mujocoWarningCount();

// Text of the most recent MuJoCo warning, empty if there was none.
std::string lastMujocoWarning();

void resetMujocoWarnings();

}  // namespace kinefit::internal
