// One libFuzzer executable per target (harnesses.hpp): tools/fuzz.sh builds it with
// KINEFIT_FUZZ_TARGET set to the target's name.
#include <cstdio>
#include <cstdlib>

#include "harnesses.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  kinefit::fuzz::prepareTargets();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const kinefit::fuzz::Target* target = [] {
    const kinefit::fuzz::Target* found = kinefit::fuzz::findTarget(KINEFIT_FUZZ_TARGET);
    if (!found) {
      std::fprintf(stderr, "no fuzz target %s\n", KINEFIT_FUZZ_TARGET);
      std::abort();
    }
    return found;
  }();
  target->run(data, size);
  return 0;
}
