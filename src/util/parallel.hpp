// Independent jobs on several threads. Each job writes only its own result slot, so the results
// do not depend on the thread count or on which thread ran which job: a fit with --threads 8 is
// bit-identical to --threads 1. Threads share read-only data (a Model); anything mutable (a
// Workspace) must be made inside the job.
#pragma once

#include <functional>

namespace kinefit::internal {

// Checks a --threads value (at least 1); throws kinefit::Error naming the command, e.g.
// "fit: --threads must be at least 1, got 0".
void validateThreadCount(const char* command, int threads);

// Runs job(i) for every i in [0, count) on min(threads, count) threads (the calling thread is
// one of them), handing out indices in increasing order as threads become free. Returns when
// every job has finished. When jobs throw, the others still run, and the exception of the
// lowest index is rethrown, so that which error is reported does not depend on timing either.
void parallelFor(int count, int threads, const std::function<void(int)>& job);

}  // namespace kinefit::internal
