// Writing output files so that a failure never leaves a half-written file behind.
#pragma once

#include <string>

namespace kinefit {

// Writes bytes to path.tmp-<pid> and renames it onto path; throws kinefit::Error on failure and
// removes the temporary file.
void writeFileAtomically(const std::string& path, const std::string& bytes);

}  // namespace kinefit
