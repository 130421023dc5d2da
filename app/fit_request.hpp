// What a fit's outputs were made from, recorded in fit.json "request" so that `kinefit fit
// --resume` can tell a folder that is complete for this input and these options from one that
// is missing, partial or stale.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "fit_command.hpp"

namespace kinefit::cli {

// {"input": {"path", "bytes", "fnv1a64"}, "flags": every flag that shapes the outputs, as typed
// (not --out: the folder itself is what is checked), "kinefit_version"}. Reads the whole input once for its hash; throws kinefit::Error when it
// cannot be read.
nlohmann::json fitRequest(const FitCommand& command);

// Empty when dir holds a complete set of outputs made for request (fit.json, which is renamed
// into place last, records the same input bytes, flags and version, and qpos.csv and qpos.npy
// are there; the input's path may differ); otherwise
// why not, e.g. "no fit.json" or "fit.json was made with other options (--scale)".
std::string incompleteReason(const std::string& dir, const nlohmann::json& request);

// FNV-1a, 64 bits, of a file's bytes, as 16 hex digits; throws kinefit::Error naming the file.
std::string fileHash(const std::string& path);

}  // namespace kinefit::cli
