// `kinefit fit` with several keypoint files: each file is an independent fit (runFit) into
// OUT/<file stem>/, and the fits run on several threads. Each fit loads its own Model and makes
// its own workspaces, so the results are bit-identical for any thread count. The largest files
// (by bytes, a proxy for frames) start first.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "fit_command.hpp"

namespace kinefit::cli {

// Indices of sizes, largest first (ties in input order). The batch starts its fits in that
// order: a long file started last would leave the other threads idle while it runs alone.
std::vector<int> largestFirst(const std::vector<std::uintmax_t>& sizes);

// Fits every input with command's options (command.keypoints is ignored). One input: exactly
// runFit with command.out as the output folder. Several: command.out/<stem of the input>/ each,
// on min(threads, inputs) threads; each fit's stdout and stderr are held back and printed whole,
// in input order, as soon as the fits before it are done, so output does not depend on timing.
// When fits fail, the others still finish and are written; each failure is printed to err as
// "kinefit: error: <input>: <message>" and then a kinefit::Error says how many failed.
// Throws kinefit::Error before any work for threads < 1, no input, or two inputs with the same
// stem. Returns the largest exit status of the fits.
int runFitBatch(const FitCommand& command, const std::vector<std::string>& inputs, int threads, std::ostream& out,
                std::ostream& err);

}  // namespace kinefit::cli
