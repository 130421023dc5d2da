// Layer util/: helpers that know nothing of models or fits: atomic file writes, .npy files,
// text parsing, shipped paths, threads, progress lines, child processes, the median. May include
// no other layer of src/, only include/kinefit/.
//
// Writing output files so that a failure never leaves a half-written file behind.
#pragma once

#include <string>

namespace kinefit::internal {

// Writes bytes to path.tmp-<pid>-<n> (n unique per call, so threads never share one) and renames it onto path; throws kinefit::Error on failure and
// removes the temporary file.
void writeFileAtomically(const std::string& path, const std::string& bytes);

// A file name in the system's temporary folder that no other call of this process, in any
// thread, and no other process gets: <temp>/<prefix><pid>_<n><suffix>.
std::string uniqueTemporaryPath(const std::string& prefix, const std::string& suffix);

}  // namespace kinefit::internal
