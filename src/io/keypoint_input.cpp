#include "io/keypoint_input.hpp"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "kinefit/error.hpp"
#include "io/keypoint_io.hpp"
#include "model/virtual_keypoints.hpp"

namespace kinefit::internal {

double guessMetresPerUnit(const Model& model, const KeypointSequence& keypoints) {
  std::vector<double> lengths;
  for (const SiteLink& link : model.local_links) {
    if (link.bridge()) continue;
    for (int f = 0; f < keypoints.frames; ++f) {
      if (keypoints.present(f, link.keypoint_from) && keypoints.present(f, link.keypoint_to)) {
        lengths.push_back((keypoints.point(f, link.keypoint_to) - keypoints.point(f, link.keypoint_from)).norm());
      }
    }
  }
  if (lengths.empty()) return 1;
  std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
  const double median = lengths[lengths.size() / 2];
  if (median > 40) return 0.001;
  if (median > 4) return 0.01;
  return 1;
}

namespace {

std::string unitName(double metres_per_unit) {
  if (metres_per_unit == 0.001) return "mm";
  if (metres_per_unit == 0.01) return "cm";
  if (metres_per_unit == 1) return "m";
  return std::to_string(metres_per_unit) + " m";
}

void checkOptions(const KeypointOptions& options) {
  if (options.fps < 0) throw Error("--fps must be positive");
  if (options.up.axis < 0 || options.up.axis > 2 || (options.up.sign != 1 && options.up.sign != -1))
    throw Error("up axis " + std::to_string(options.up.axis) + " with sign " + std::to_string(options.up.sign) +
                " is invalid; expected axis 0..2 and sign +-1");
  if (!(options.metres_per_unit >= 0) || std::isinf(options.metres_per_unit))
    throw Error("metres per unit " + std::to_string(options.metres_per_unit) +
                " is invalid; expected a positive number, or 0 for the file's or guessed units");
}

}  // namespace

KeypointInput loadKeypoints(const Model& model, const std::string& path, const KeypointOptions& options) {
  checkOptions(options);  // fail on a bad option before reading
  KeypointReadOptions read = keypointReadOptions(model.layout);
  read.format = options.format;
  read.fps = options.fps > 0 ? options.fps : 30;
  return prepareKeypoints(model, readKeypoints(path, read), options);
}

KeypointInput prepareKeypoints(const Model& model, KeypointSequence raw, const KeypointOptions& options) {
  checkOptions(options);
  const int expected = model.layout.input_keypoints;
  if (raw.keypoints != expected)
    throw Error(raw.source + ": " + std::to_string(raw.keypoints) + " keypoints per frame; layout " +
                model.layout.name + " has " + std::to_string(expected));
  if (raw.xyz.size() != static_cast<size_t>(raw.frames) * raw.keypoints * 3)
    throw Error(raw.source + ": keypoint data holds " + std::to_string(raw.xyz.size()) +
                " values; expected frames x keypoints x 3 = " +
                std::to_string(static_cast<size_t>(raw.frames) * raw.keypoints * 3));
  if (raw.frames < 1) throw Error(raw.source + ": no frame of keypoints");
  KeypointInput input;
  KeypointSequence& keypoints = input.keypoints;
  keypoints = std::move(raw);
  if (options.fps > 0) keypoints.fps = options.fps;  // the user's rate wins over the file's
  if (options.min_confidence > 0) input.dropped_low_confidence = dropLowConfidence(keypoints, options.min_confidence);
  selectFrames(keypoints, options.frames);
  // Virtual keypoints before the unit guess: it measures links through the virtual pelvis.
  addVirtualKeypoints(model.layout, keypoints);

  toWorldFrame(keypoints, options.up.axis, options.up.sign, 1.0);
  double metres = options.metres_per_unit;
  if (metres == 0 && !keypoints.units.empty()) metres = metresPerUnit(keypoints.units);
  if (metres == 0) metres = guessMetresPerUnit(model, keypoints);
  if (metres != 1) toWorldFrame(keypoints, 2, 1, metres);
  input.metres_per_unit = metres;
  input.units = unitName(metres);
  return input;
}

}  // namespace kinefit::internal
