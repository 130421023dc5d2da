// The evaluation commands of kinefit/evaluation.hpp: synth, protocol synth, score.
#include "kinefit/evaluation.hpp"
#include "kinefit/report.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "eval/bench_speed.hpp"
#include "eval/corruption.hpp"
#include "eval/lowpass.hpp"
#include "eval/protocol.hpp"
#include "eval/score.hpp"
#include "eval/synthetic.hpp"
#include "io/keypoint_io.hpp"
#include "io/qpos_file.hpp"
#include "kinefit/error.hpp"
#include "kinefit/outputs.hpp"
#include "model/layout.hpp"
#include "model/model.hpp"
#include "model/virtual_keypoints.hpp"
#include "util/atomic_file.hpp"
#include "util/paths.hpp"

namespace kinefit {
namespace fs = std::filesystem;
using namespace internal;

int runSynth(const SynthCommand& command, std::ostream& out, std::ostream& err) {
  if (command.out.empty()) throw Error("synth: --out DIR is required");
  if (command.frames < 1) throw Error("synth: --frames must be at least 1");
  if (!(command.fps > 0)) throw Error("synth: --fps must be positive");
  if (!(command.noise >= 0) || !std::isfinite(command.noise)) {
    throw Error("synth: --noise must be a finite deviation >= 0 [m]");
  }
  if (command.lowpass_hz != 0 && !(command.lowpass_hz > 0 && command.lowpass_hz < command.fps / 2)) {
    throw Error("synth: --lowpass must be a cutoff between 0 and half of --fps (" + std::to_string(command.fps / 2) +
                " Hz), or 0 for none");
  }
  if (command.format != "csv" && command.format != "npy" && command.format != "txt") {
    throw Error("synth: unknown --format '" + command.format + "'; expected csv, npy or txt");
  }
  const auto model = loadModelAndLayout(command.model, command.layout);
  SyntheticOptions options;
  options.frames = command.frames;
  options.fps = command.fps;
  options.seed = command.seed;
  options.max_step = command.max_step_deg * M_PI / 180;
  options.planted_foot = command.stance;
  const SyntheticMotion motion = synthesizeMotion(*model, options);

  std::error_code ec;
  fs::create_directories(command.out, ec);
  if (!fs::is_directory(command.out, ec)) throw Error(command.out + ": cannot create the output folder");
  const fs::path base(command.out);
  const std::string keypoint_file = (base / ("keypoints." + command.format)).string();
  KeypointSequence written = motion.keypoints;
  dropVirtualKeypoints(model->layout, written);  // files hold only what an estimator emits
  // Its own stream, so that the motion of a seed does not change with the noise.
  if (command.noise > 0) addKeypointNoise(written, command.noise, command.seed * 2 + 1);
  // As multi-camera pipelines filter their triangulated markers (Pose2Sim: order 4, 6 Hz).
  if (command.lowpass_hz > 0) lowpassKeypoints(&written, command.lowpass_hz);  // at the motion's fps
  writeKeypoints(keypoint_file, written, model->layout.inputNames());
  writeQposNpy((base / "truth_qpos.npy").string(), motion.qpos);
  if (!command.quiet) {
    err << "synth: " << motion.moving_joints.size() << " of " << model->scalar_joints.size()
        << " joints move (the ones the layout's keypoints can see)\n";
  }
  out << "wrote " << keypoint_file << " (" << command.frames << " frames of layout " << model->layout.name
      << " from " << model->name << ", z up, metres";
  if (command.noise > 0) out << ", Gaussian noise of " << command.noise << " m on every coordinate";
  if (command.lowpass_hz > 0) out << ", low-passed at " << command.lowpass_hz << " Hz";
  out << ") and " << (base / "truth_qpos.npy").string() << "\n";
  return 0;
}

int runProtocolSynth(const ProtocolSynthCommand& command, std::ostream& out, std::ostream& err) {
  if (command.out.empty()) throw Error("synth: --out DIR is required");
  if (command.format != "csv" && command.format != "npy" && command.format != "txt") {
    throw Error("synth: unknown --format '" + command.format + "'; expected csv, npy or txt");
  }
  const auto model = loadModelAndLayout(command.model, command.layout);
  ProtocolOptions options;
  options.seed = command.seed;
  options.opening_frames = command.opening_frames;
  if (!command.quiet) err << "synth: generating the KinePose protocol on " << model->name << "\n";
  const std::vector<ProtocolSequence> sequences = kineposeProtocol(*model, options);
  writeProtocol(command.out, *model, sequences, command.format);

  const fs::path base(command.out);
  out << "wrote " << sequences.size() << " sequences of model " << model->name << " (layout " << model->layout.name
      << ", seed " << command.seed << "): " << 6 * options.sequences_per_speed << " of " << options.frames
      << " frames at speeds a, b, c (largest joint change pi/500, pi/200, pi/70 rad per frame), half bent only and"
      << " half with extended knees and elbows (opening with " << options.opening_frames
      << " extended frames of " << options.frames << "), and 6 boundary cases of " << options.boundary_frames << " frames\n"
      << "  keypoints (z up, metres): " << (base / "keypoints").string() << "/<name>." << command.format << "\n"
      << "  hidden truth: " << (base / "truth").string() << "/<name>_qpos.npy and <name>_rotations.npy\n"
      << "  manifest: " << (base / "manifest.json").string() << "\n";
  return 0;
}

int runScore(const ScoreCommand& command, std::ostream& out, std::ostream& err) {
  if (command.qpos.empty()) throw Error("score: --qpos FILE (the fitted trajectory) is required");
  if (command.truth.empty() == command.truth_rotations.empty()) {
    throw Error("score: give exactly one ground truth: --truth QPOS_FILE or --truth-rotations ROTATIONS_NPY");
  }
  const auto model = loadModelAndLayout(command.model, command.layout);
  const std::vector<int> bodies = resolveBodySet(*model, command.joints);
  const QposTrajectory predicted = readQposFile(command.qpos, *model).qpos;

  const std::string truth_file = command.truth.empty() ? command.truth_rotations : command.truth;
  const RotationTrajectory truth = command.truth.empty() ? readRotationsFile(command.truth_rotations, *model)
                                                         : bodyRotations(*model, readQposFile(command.truth, *model).qpos);
  if (truth.frames != predicted.rows()) {
    throw Error("score: " + command.qpos + " has " + std::to_string(predicted.rows()) + " frames, the truth " +
                truth_file + " has " + std::to_string(truth.frames));
  }
  const std::vector<int> frames = parseFrameRange(command.frames, truth.frames);

  KeypointSequence keypoints;
  if (!command.keypoints.empty()) {
    KeypointReadOptions read;
    read.keypoints = static_cast<int>(model->layout.keypoints.size());
    read.names = model->layout.keypoints;
    keypoints = readKeypoints(command.keypoints, read);
    if (keypoints.frames != predicted.rows()) {
      throw Error("score: " + command.keypoints + " has " + std::to_string(keypoints.frames) + " frames, " +
                  command.qpos + " has " + std::to_string(predicted.rows()));
    }
  }
  const Score score =
      scoreTrajectory(*model, predicted, truth, bodies, frames, command.keypoints.empty() ? nullptr : &keypoints);

  if (score.has_positions && score.positions.pa_frames_left_out > 0) {
    err << "score: " << score.positions.pa_frames_left_out
        << " frame(s) have fewer than 3 mapped keypoints and are left out of PA-MPJPE\n";
  }
  out << scoreTable(score);
  if (!command.json_out.empty()) {
    nlohmann::json json = scoreJson(score);
    json["inputs"] = {{"model", command.model},   {"layout", command.layout},   {"qpos", command.qpos},
                      {"truth", command.truth},   {"truth_rotations", command.truth_rotations},
                      {"keypoints", command.keypoints}, {"joints", command.joints}, {"frames", command.frames}};
    writeFileAtomically(command.json_out, json.dump(2) + "\n");
    out << "wrote " << command.json_out << "\n";
  }
  if (!command.plot_out.empty()) {
    BarChart chart;
    char title[256];
    std::snprintf(title, sizeof title, "MPJAS per joint: %s (mean %.2f deg)", command.qpos.c_str(),
                  score.angles.mpjas * 180 / M_PI);
    chart.title = title;
    chart.unit = "deg";
    chart.labels = score.body_names;
    for (double v : score.angles.per_body) chart.values.push_back(v * 180 / M_PI);
    writeFileAtomically(command.plot_out, svgBarChart(chart) + "\n");
    out << "wrote " << command.plot_out << "\n";
  }
  return 0;
}

int runBenchSpeedCase(const std::string& speed_case, std::ostream& out) {
  return runSpeedCase(parseSpeedCase(speed_case), out);
}

}  // namespace kinefit
