#include "commands.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "error.hpp"
#include "fit_output.hpp"
#include "inspect.hpp"
#include "keypoint_io.hpp"
#include "keypoint_write.hpp"
#include "layout.hpp"
#include "model.hpp"
#include "npy.hpp"
#include "paths.hpp"
#include "sequence_fit.hpp"
#include "synthetic.hpp"

namespace kinefit {
namespace fs = std::filesystem;

namespace {

KeypointFormat parseFormat(const std::string& text) {
  if (text == "auto") return KeypointFormat::Auto;
  if (text == "txt" || text == "text") return KeypointFormat::Text;
  if (text == "npy") return KeypointFormat::Npy;
  if (text == "csv") return KeypointFormat::Csv;
  throw Error("unknown keypoint format '" + text + "'; expected auto, txt, npy or csv");
}

// Metres per input unit from the data: human links are 0.05-0.6 m, so a median link of tens or
// hundreds of units means centimetres or millimetres.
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

std::string unitName(double metres_per_unit) {
  if (metres_per_unit == 0.001) return "mm";
  if (metres_per_unit == 0.01) return "cm";
  if (metres_per_unit == 1) return "m";
  return std::to_string(metres_per_unit) + " m";
}

std::shared_ptr<const Model> loadModelAndLayout(const std::string& model_path, const std::string& layout_name) {
  const Layout layout = findLayout(layout_name, modelsDirectory());
  return loadModel(resolveDataPath(model_path), layout);
}

}  // namespace

void parseAlgorithm(const std::string& text, SequenceFitOptions* options) {
  if (text == "1a") {
    options->algorithm = Algorithm::FromInitialPose;
    return;
  }
  if (text == "1b") {
    options->algorithm = Algorithm::FromPreviousFrame;
    return;
  }
  if (text.size() > 2 && text.compare(0, 2, "2_") == 0 &&
      text.find_first_not_of("0123456789", 2) == std::string::npos && text.size() < 8) {
    const int m = std::stoi(text.substr(2));
    if (m >= 2) {
      options->algorithm = Algorithm::Patches;
      options->patch_frames = m;
      return;
    }
  }
  throw Error("unknown algorithm '" + text + "'; expected 1a, 1b or 2_M with a patch of M >= 2 frames (2_3, 2_5)");
}

int runFit(const FitCommand& command, std::ostream& out, std::ostream& err) {
  if (command.out.empty()) throw Error("fit: --out DIR is required");
  if (!(command.fps > 0)) throw Error("fit: --fps must be positive");
  SequenceFitOptions parsed;
  parseAlgorithm(command.algorithm, &parsed);  // fail on a bad name before any work
  const auto model = loadModelAndLayout(command.model, command.layout);

  KeypointReadOptions read;
  read.format = parseFormat(command.format);
  read.keypoints = static_cast<int>(model->layout.keypoints.size());
  read.names = model->layout.keypoints;
  read.fps = command.fps;
  KeypointSequence keypoints = readKeypoints(command.keypoints, read);
  int up_axis = 2, up_sign = 1;
  parseUpAxis(command.up, &up_axis, &up_sign);
  double metres = parseUnits(command.units);
  toWorldFrame(keypoints, up_axis, up_sign, 1.0);
  if (metres == 0) metres = guessMetresPerUnit(*model, keypoints);
  if (metres != 1) toWorldFrame(keypoints, 2, 1, metres);

  SequenceFitOptions options;
  parseAlgorithm(command.algorithm, &options);
  if (!(command.lambda >= 0)) throw Error("fit: --lambda must be zero or positive");
  options.patch.lambda = command.lambda;
  options.quiet = command.quiet;
  options.frame.neutral_weight = command.neutral_weight;
  options.frame.max_evaluations = command.max_evaluations;
  const SequenceFit fit = fitSequence(*model, keypoints, options, err);

  for (int f : fit.empty_frames) {
    if (!command.quiet) err << "frame " << f << ": no link vector to fit (keypoints missing); kept the previous pose\n";
  }
  const nlohmann::json options_json = {
      {"keypoints", command.keypoints}, {"out", command.out},       {"model", command.model},
      {"layout", command.layout},       {"format", command.format}, {"up", command.up},
      {"units", command.units},         {"units_used", unitName(metres)}, {"fps", command.fps},
      {"neutral_weight", command.neutral_weight}, {"max_evaluations", command.max_evaluations},
      {"algorithm", command.algorithm}, {"lambda", command.lambda}, {"init", command.init},
      {"solver", "nlopt_slsqp"}};
  writeFitOutputs(command.out, *model, keypoints, fit, options_json);

  const nlohmann::json report = fitReport(*model, keypoints, fit, options_json);
  const auto& totals = report["totals"];
  char line[512];
  std::snprintf(line, sizeof line,
                "fitted %d frames (%d empty) of %s onto %s: mean link-direction error %.2f deg (median %.2f, max "
                "%.2f), %.0f frames/s\n",
                totals["frames"].get<int>(), static_cast<int>(fit.empty_frames.size()), command.keypoints.c_str(),
                model->name.c_str(), totals["mean_link_angle_deg"].get<double>(),
                totals["median_link_angle_deg"].get<double>(), totals["max_link_angle_deg"].get<double>(),
                totals["frames_per_second"].get<double>());
  out << line;
  out << "wrote " << (fs::path(command.out) / "qpos.csv").string() << ", qpos.npy, fit.json\n";
  return 0;
}

int runInspect(const InspectCommand& command, std::ostream& out) {
  const std::string path = resolveDataPath(command.model);
  const auto mj = loadMjcf(path);
  if (command.layout.empty()) {
    out << describeModel(mj.get(), path, nullptr);
  } else {
    const Layout layout = findLayout(command.layout, modelsDirectory());
    out << describeModel(mj.get(), path, &layout);
  }
  return 0;
}

int runSynth(const SynthCommand& command, std::ostream& out, std::ostream& err) {
  if (command.out.empty()) throw Error("synth: --out DIR is required");
  if (command.frames < 1) throw Error("synth: --frames must be at least 1");
  if (!(command.fps > 0)) throw Error("synth: --fps must be positive");
  if (command.format != "csv" && command.format != "npy" && command.format != "txt") {
    throw Error("synth: unknown --format '" + command.format + "'; expected csv, npy or txt");
  }
  const auto model = loadModelAndLayout(command.model, command.layout);
  SyntheticOptions options;
  options.frames = command.frames;
  options.fps = command.fps;
  options.seed = command.seed;
  options.max_step = command.max_step_deg * M_PI / 180;
  const SyntheticMotion motion = synthesizeMotion(*model, options);

  std::error_code ec;
  fs::create_directories(command.out, ec);
  if (!fs::is_directory(command.out, ec)) throw Error(command.out + ": cannot create the output folder");
  const fs::path base(command.out);
  const std::string keypoint_file = (base / ("keypoints." + command.format)).string();
  writeKeypoints(keypoint_file, motion.keypoints, model->layout.keypoints);
  std::vector<double> truth(motion.qpos.data(), motion.qpos.data() + motion.qpos.size());
  writeNpy((base / "truth_qpos.npy").string(),
           {static_cast<size_t>(motion.qpos.rows()), static_cast<size_t>(motion.qpos.cols())}, truth);
  if (!command.quiet) {
    err << "synth: " << motion.moving_joints.size() << " of " << model->scalar_joints.size()
        << " joints move (the ones the layout's keypoints can see)\n";
  }
  out << "wrote " << keypoint_file << " (" << command.frames << " frames of layout " << model->layout.name
      << " from " << model->name << ", z up, metres) and " << (base / "truth_qpos.npy").string() << "\n";
  return 0;
}

}  // namespace kinefit
