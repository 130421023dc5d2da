// The check table that `kinefit fit` and `kinefit validate` print: one row per check in mm and
// degrees, then one FAIL line per failed check.
#pragma once

#include <ostream>
#include <vector>

#include "kinefit/validate.hpp"

namespace kinefit::cli {

void printCheckTable(const std::vector<CheckSummary>& summaries, std::ostream& out);

// One "FAIL <check>: ..." line per failed check.
void printCheckFailures(const std::vector<CheckSummary>& summaries, std::ostream& out);

}  // namespace kinefit::cli
