// Writing keypoint sequences in kinefit's input formats (for `kinefit synth` and round trips).
#include "kinefit/keypoints.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "util/atomic_file.hpp"
#include "kinefit/error.hpp"
#include "util/npy.hpp"

namespace kinefit::internal {
namespace {

void appendNumber(std::string* text, double value) {
  char number[32];
  if (std::isfinite(value)) {
    std::snprintf(number, sizeof number, "%.17g", value);
  } else {
    std::snprintf(number, sizeof number, "nan");
  }
  *text += number;
}

}  // namespace
}  // namespace kinefit::internal

namespace kinefit {

void writeKeypoints(const std::string& path, const KeypointSequence& keypoints,
                    const std::vector<std::string>& names) {
  // Lower-cased, as readKeypoints decides by the same rule.
  std::string extension = std::filesystem::path(path).extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const size_t n = static_cast<size_t>(keypoints.frames) * keypoints.keypoints;
  if (keypoints.xyz.size() != 3 * n) {
    throw Error(path + ": the sequence holds " + std::to_string(keypoints.xyz.size()) + " values, expected " +
                std::to_string(keypoints.frames) + " frames x " + std::to_string(keypoints.keypoints) + " keypoints x 3");
  }
  if (extension == ".npy") {
    internal::writeNpy(path, {static_cast<size_t>(keypoints.frames), static_cast<size_t>(keypoints.keypoints), 3},
             keypoints.xyz);
    return;
  }
  std::string text;
  if (extension == ".csv") {
    if (static_cast<int>(names.size()) != keypoints.keypoints) {
      throw Error(path + ": need one name per keypoint to write a CSV header");
    }
    for (int k = 0; k < keypoints.keypoints; ++k) {
      text += (k ? "," : "") + names[k] + "_x," + names[k] + "_y," + names[k] + "_z";
    }
    text += "\n";
    for (int f = 0; f < keypoints.frames; ++f) {
      for (int c = 0; c < 3 * keypoints.keypoints; ++c) {
        if (c) text += ",";
        internal::appendNumber(&text, keypoints.xyz[static_cast<size_t>(f) * keypoints.keypoints * 3 + c]);
      }
      text += "\n";
    }
  } else {
    for (size_t i = 0; i < n; ++i) {
      for (int c = 0; c < 3; ++c) {
        if (c) text += " ";
        internal::appendNumber(&text, keypoints.xyz[3 * i + c]);
      }
      text += "\n";
    }
  }
  internal::writeFileAtomically(path, text);
}

}  // namespace kinefit
