// `kinefit summary DIR`: the per-input results of a batch (one DIR/<stem>/fit.json each, from one
// run or from the shards of a cluster job) gathered into one CSV, one row per input.
#pragma once

#include <ostream>
#include <string>

namespace kinefit::cli {

struct SummaryCommand {
  std::string dir;     // the --out folder of the fits
  std::string inputs;  // optional: the --inputs list; then one row per listed input, in list order
  std::string out;     // the CSV; empty = DIR/summary.csv
};

// Columns: folder, input, status (fitted; missing or unreadable with --inputs or a broken
// fit.json), frames, fitted_frames, empty_frames, the mean, median and max link-direction error
// [deg], seconds, frames_per_second, root_scale, spikes_dropped, ground_applied, ground_shift_m,
// physics_pass, checks_failed, then the tested value and pass of each check (<check>,
// <check>_pass). Without inputs, the rows are DIR's subfolders holding a fit.json in name order
// (DIR itself first when it holds one). Prints the row count and the path to out; returns 1 when
// a listed input has no result, else 0. Throws kinefit::Error for a DIR that is not a folder or
// when nothing is found.
int runSummary(const SummaryCommand& command, std::ostream& out, std::ostream& err);

}  // namespace kinefit::cli
