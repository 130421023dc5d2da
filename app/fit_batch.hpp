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

struct BatchOptions {
  int threads = 1;
  // Every input into OUT/<stem>/ even when there is only one (an --inputs list, whose shards
  // may hold a single input); otherwise a single input writes into OUT itself.
  bool folder_per_input = false;
  // Skip inputs whose folder already holds complete outputs for the same input and options
  // (incompleteReason), and fit the rest.
  bool resume = false;
};

// Fits every input with command's options (command.keypoints is ignored). One input without
// folder_per_input: exactly runFit with command.out as the output folder. Otherwise
// command.out/<stem of the input>/ each, on min(threads, inputs) threads; each fit's stdout and
// stderr are held back and printed whole, in input order, as soon as the fits before it are
// done, so output does not depend on timing. When fits fail, the others still finish and are
// written; each failure is printed to err as "kinefit: error: <input>: <message>" and then a
// kinefit::Error says how many failed. A stop (kinefit/interrupt.hpp) starts no further fit and
// ends the running ones at their next frame without writing them; the finished ones are
// printed and kinefit::Interrupted says which inputs were finished, stopped and not started.
// Throws kinefit::Error before any work for threads < 1, no input, or two inputs with the same
// stem. Returns the largest exit status of the fits.
int runFitBatch(const FitCommand& command, const std::vector<std::string>& inputs, const BatchOptions& options,
                std::ostream& out, std::ostream& err);

}  // namespace kinefit::cli
