#include "io/keypoint_input.hpp"

#include <algorithm>
#include <vector>

#include "kinefit/error.hpp"
#include "io/keypoint_io.hpp"
#include "model/virtual_keypoints.hpp"

namespace kinefit {

KeypointFormat parseKeypointFormat(const std::string& text) {
  if (text == "auto") return KeypointFormat::Auto;
  if (text == "txt" || text == "text") return KeypointFormat::Text;
  if (text == "npy") return KeypointFormat::Npy;
  if (text == "csv") return KeypointFormat::Csv;
  if (text == "trc") return KeypointFormat::Trc;
  throw Error("unknown keypoint format '" + text + "'; expected auto, txt, npy, csv or trc");
}

double guessMetresPerUnit(const Model& model, const KeypointSequence& keypoints) {
  std::vector<double> lengths;
  for (const SiteLink& link : model.local_links) {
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

}  // namespace

KeypointInput loadKeypoints(const Model& model, const std::string& path, const KeypointInputOptions& options) {
  if (options.fps < 0) throw Error("--fps must be positive");
  int up_axis = 2, up_sign = 1;
  parseUpAxis(options.up, &up_axis, &up_sign);  // fail on a bad axis before reading
  double metres = parseUnits(options.units);

  KeypointReadOptions read = keypointReadOptions(model.layout);
  read.format = parseKeypointFormat(options.format);
  read.fps = options.fps > 0 ? options.fps : 30;
  KeypointInput input;
  KeypointSequence& keypoints = input.keypoints;
  keypoints = readKeypoints(path, read);
  if (options.fps > 0) keypoints.fps = options.fps;  // the user's rate wins over the file's
  if (options.min_confidence > 0) input.dropped_low_confidence = dropLowConfidence(keypoints, options.min_confidence);
  if (!options.frames.empty()) selectFrames(keypoints, options.frames);
  // Virtual keypoints before the unit guess: it measures links through the virtual pelvis.
  addVirtualKeypoints(model.layout, keypoints);

  toWorldFrame(keypoints, up_axis, up_sign, 1.0);
  if (metres == 0 && !keypoints.units.empty()) metres = parseUnits(keypoints.units);
  if (metres == 0) metres = guessMetresPerUnit(model, keypoints);
  if (metres != 1) toWorldFrame(keypoints, 2, 1, metres);
  input.metres_per_unit = metres;
  input.units = unitName(metres);
  return input;
}

}  // namespace kinefit
