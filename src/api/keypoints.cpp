// Reading and preparing keypoints (kinefit/keypoints.hpp).
#include "kinefit/keypoints.hpp"

#include <utility>

#include <algorithm>

#include "io/keypoint_input.hpp"
#include "io/keypoint_io.hpp"
#include "kinefit/error.hpp"
#include "model/layout.hpp"
#include "model/model.hpp"
#include "util/paths.hpp"

namespace kinefit {

LayoutChoice chooseLayout(const std::string& path, const std::string& mjcf, KeypointFormat format) {
  const std::vector<std::string> names = internal::keypointNamesInFile(path, format);
  const std::string models = internal::modelsDirectory();
  struct Candidate {
    internal::Layout layout;
    internal::LayoutMatch match;
  };
  std::vector<Candidate> fitting;
  std::string others;
  for (const std::string& name : internal::shippedLayoutNames(models)) {
    Candidate candidate{internal::findLayout(name, models), {}};
    candidate.match = internal::matchLayout(candidate.layout, names);
    if (candidate.match.missing.empty()) {
      fitting.push_back(std::move(candidate));
      continue;
    }
    std::string missing;
    for (const std::string& k : candidate.match.missing) missing += (missing.empty() ? "" : ", ") + k;
    others += (others.empty() ? "" : "; ") + name + " lacks " + missing;
  }
  std::stable_sort(fitting.begin(), fitting.end(), [](const Candidate& a, const Candidate& b) {
    return a.match.present + a.match.derived > b.match.present + b.match.derived;
  });
  const std::string model_path = internal::resolveDataPath(mjcf);
  for (const Candidate& c : fitting) {
    try {
      internal::loadModel(model_path, c.layout);
    } catch (const Error&) {
      others += (others.empty() ? "" : "; ") + c.layout.name + " has no mapping onto " + model_path;
      continue;
    }
    LayoutChoice choice{c.layout.name, ""};
    choice.reason = c.layout.name + ": " + std::to_string(c.match.present) + " of its " +
                    std::to_string(c.layout.input_keypoints) + " keypoints are in the file" +
                    (c.match.derived ? ", " + std::to_string(c.match.derived) + " derived" : "");
    for (const Candidate& other : fitting) {
      if (other.layout.name != c.layout.name) {
        others += (others.empty() ? "" : "; ") + other.layout.name + " takes " +
                  std::to_string(other.match.present + other.match.derived);
      }
    }
    if (!others.empty()) choice.reason += " (" + others + ")";
    return choice;
  }
  throw Error(path + ": --layout auto: no shipped layout fits its keypoint names (" + others +
              "); give a layout file that names them");
}

KeypointInput readKeypoints(const Model& model, const std::string& path, const KeypointOptions& options) {
  return internal::loadKeypoints(model.impl(), path, options);
}

KeypointInput prepareKeypoints(const Model& model, KeypointSequence raw, const KeypointOptions& options) {
  return internal::prepareKeypoints(model.impl(), std::move(raw), options);
}

}  // namespace kinefit
