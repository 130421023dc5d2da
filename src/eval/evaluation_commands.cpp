#include "eval/evaluation_commands.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "util/atomic_file.hpp"
#include "kinefit/error.hpp"
#include "io/keypoint_io.hpp"
#include "model/layout.hpp"
#include "model/model.hpp"
#include "util/paths.hpp"
#include "eval/protocol.hpp"
#include "io/qpos_file.hpp"
#include "eval/score.hpp"

namespace kinefit {
namespace fs = std::filesystem;


int runProtocolSynth(const ProtocolSynthCommand& command, std::ostream& out, std::ostream& err) {
  if (command.out.empty()) throw Error("synth: --out DIR is required");
  if (command.format != "csv" && command.format != "npy" && command.format != "txt") {
    throw Error("synth: unknown --format '" + command.format + "'; expected csv, npy or txt");
  }
  const auto model = loadModelAndLayout(command.model, command.layout);
  ProtocolOptions options;
  options.seed = command.seed;
  if (!command.quiet) err << "synth: generating the KinePose protocol on " << model->name << "\n";
  const std::vector<ProtocolSequence> sequences = kineposeProtocol(*model, options);
  writeProtocol(command.out, *model, sequences, command.format);

  const fs::path base(command.out);
  out << "wrote " << sequences.size() << " sequences of model " << model->name << " (layout " << model->layout.name
      << ", seed " << command.seed << "): " << 6 * options.sequences_per_speed << " of " << options.frames
      << " frames at speeds a, b, c (largest joint change pi/500, pi/200, pi/70 rad per frame), half bent only and"
      << " half with extended knees and elbows, and 6 boundary cases of " << options.boundary_frames << " frames\n"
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
  return 0;
}

}  // namespace kinefit
