#include "options/algorithm_options.hpp"

#include "kinefit/option_text.hpp"

namespace kinefit::internal {

SequenceFitOptions algorithmOptions(const std::string& name) {
  FitOptions parsed;
  parseAlgorithm(name, &parsed);
  SequenceFitOptions options;
  options.algorithm = parsed.algorithm;
  options.patch_frames = parsed.patch_frames;
  return options;
}

}  // namespace kinefit::internal
