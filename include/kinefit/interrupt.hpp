// Stopping long work cleanly. A program that wants Ctrl-C or a scheduler's SIGTERM to stop a fit
// without leaving files half-written calls requestStop from its signal handler; the fit then
// throws Interrupted at its next frame, every temporary file is removed as the stack unwinds, and
// no output file is replaced. A program that never calls requestStop sees no difference.
#pragma once

#include <stdexcept>
#include <string>

namespace kinefit {

// What a stopped fit throws; deliberately not a kinefit::Error, so that code which reports bad
// input and carries on (a batch of fits) does not mistake a stop for one input's failure.
class Interrupted : public std::runtime_error {
 public:
  Interrupted(int signal, const std::string& what) : std::runtime_error(what), signal_(signal) {}
  int signal() const { return signal_; }  // the signal that asked for the stop (SIGINT, SIGTERM)

 private:
  int signal_;
};

// Records a request to stop; async-signal-safe (a signal handler may call it). The first
// request's signal is kept.
void requestStop(int signal) noexcept;

// The signal of the first request to stop, 0 when none was made.
int stopRequested() noexcept;

// Forgets a request to stop: for a program that carries on after handling one (and tests).
void clearStopRequest() noexcept;

// Throws Interrupted when a stop was requested; long loops call it between items.
void throwIfStopRequested();

// "SIGINT", "SIGTERM", or "signal N".
std::string signalName(int signal);

}  // namespace kinefit
