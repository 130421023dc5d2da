// Layer options/: option text parsed into typed options (kinefit/option_text.hpp) and
// algorithm names turned into the solver's options, for the edges and the benchmarks. May
// include util/, model/, io/, solve/ and include/kinefit/.
//
// An algorithm name ("sequence", "frame", "1a", "1b", "2_M") as the solver's options, for the
// benchmarks, whose suites are lists of names, and for tests.
#pragma once

#include <string>

#include "solve/sequence_fit.hpp"

namespace kinefit::internal {

// The default SequenceFitOptions with the algorithm (and patch size) of name; throws
// kinefit::Error as kinefit::parseAlgorithm does.
SequenceFitOptions algorithmOptions(const std::string& name);

}  // namespace kinefit::internal
