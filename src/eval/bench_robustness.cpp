#include "eval/bench_robustness.hpp"
#include "options/algorithm_options.hpp"

#include <chrono>
#include <cmath>
#include <sstream>

#include "eval/bench_text.hpp"
#include "eval/corruption.hpp"
#include "kinefit/error.hpp"
#include "eval/metrics.hpp"
#include "util/parallel.hpp"
#include "eval/protocol.hpp"
#include "eval/score.hpp"
#include "solve/sequence_fit.hpp"
#include "model/virtual_keypoints.hpp"

namespace kinefit::internal {

const std::vector<RobustnessCondition>& robustnessConditions() {
  static const std::vector<RobustnessCondition> conditions = {
      {"clean", 0, 0, 0},
      {"noise 1 cm", 0.01, 0, 0},
      {"noise 2 cm", 0.02, 0, 0},
      {"noise 5 cm", 0.05, 0, 0},
      {"missing 10%", 0, 0.1, 0},
      {"missing 30%", 0, 0.3, 0},
      {"bone lengths +-10%", 0, 0, 0.1},
      {"outliers 1% (20-40 cm, one frame)", 0, 0, 0, 0.01},
      // Last, so that the rows above keep their seeds: an estimator's output is noisy and has gaps.
      {"noise 2 cm + missing 30%", 0.02, 0.3, 0},
  };
  return conditions;
}

KeypointSequence corruptKeypoints(const Model& model, const KeypointSequence& clean,
                                  const RobustnessCondition& condition, uint64_t seed) {
  KeypointSequence keypoints = clean;
  dropVirtualKeypoints(model.layout, keypoints);
  // Each corruption its own stream, so that adding one to a condition leaves the others as they were.
  if (condition.bone_spread > 0) varyBoneLengths(model, keypoints, condition.bone_spread, seed * 3 + 0);
  if (condition.noise_sigma > 0) addKeypointNoise(keypoints, condition.noise_sigma, seed * 3 + 1);
  if (condition.outlier_share > 0) {
    addSingleFrameOutliers(keypoints, condition.outlier_share, 0.2, 0.4, seed * 3 + 0x5bd1e995);
  }
  if (condition.missing_share > 0) dropKeypoints(keypoints, condition.missing_share, seed * 3 + 2);
  addVirtualKeypoints(model.layout, keypoints);
  return keypoints;
}

RobustnessResult runRobustnessBench(const BenchCommand& command, std::ostream& err) {
  validateBenchCommand(command);
  const auto started = std::chrono::steady_clock::now();
  const auto model = loadModelAndLayout(command.model, command.layout);
  RobustnessResult result;
  result.model_name = model->name;
  result.model_path = command.model;
  result.layout = model->layout.name;
  result.seed = command.seed;
  result.threads = command.threads;
  result.algorithms = suiteAlgorithms(command, {"1b", "frame", "sequence"});
  result.conditions = robustnessConditions();
  std::vector<SequenceFitOptions> options(result.algorithms.size());
  for (size_t a = 0; a < options.size(); ++a) {
    options[a] = algorithmOptions(result.algorithms[a]);
    options[a].quiet = true;
  }

  ProtocolOptions protocol_options;
  protocol_options.seed = command.seed;
  protocol_options.sequences_per_speed = command.sequences_per_speed;
  protocol_options.opening_frames = command.opening_frames;
  std::vector<ProtocolSequence> sequences;
  for (ProtocolSequence& s : kineposeProtocol(*model, protocol_options)) {
    if (s.boundary_case == 0) sequences.push_back(std::move(s));
  }
  result.sequences = static_cast<int>(sequences.size());
  for (const ProtocolSequence& s : sequences) result.sequence_names.push_back(s.name);
  result.frames_per_sequence = protocol_options.frames;
  const std::vector<int> bodies = rotatingBodies(*model);
  std::vector<RotationTrajectory> truth;
  for (const ProtocolSequence& s : sequences) truth.push_back(bodyRotations(*model, s.motion.qpos));

  const int nconditions = static_cast<int>(result.conditions.size());
  const int nsequences = result.sequences;
  // Corrupted inputs, shared by every mode (the same noise for every mode).
  std::vector<KeypointSequence> inputs(static_cast<size_t>(nconditions) * nsequences);
  for (int c = 0; c < nconditions; ++c) {
    for (int i = 0; i < nsequences; ++i) {
      const uint64_t seed = command.seed * 1000003ULL + static_cast<uint64_t>(c) * 7919 + i;
      inputs[c * nsequences + i] = corruptKeypoints(*model, sequences[i].motion.keypoints, result.conditions[c], seed);
    }
  }

  // One job per (algorithm, condition, sequence); each writes only its own slot.
  struct Outcome {
    double mpjas = 0;
    long frames = 0, completed = 0, empty = 0;
    std::string error;
  };
  const int nalgorithms = static_cast<int>(result.algorithms.size());
  std::vector<Outcome> outcomes(static_cast<size_t>(nalgorithms) * nconditions * nsequences);
  if (!command.quiet) {
    err << "bench robustness: " << outcomes.size() << " fits (" << nalgorithms << " modes x " << nconditions
        << " conditions x " << nsequences << " sequences) on " << command.threads << " thread(s)\n";
  }
  parallelFor(static_cast<int>(outcomes.size()), command.threads, [&](int job) {
    const int a = job / (nconditions * nsequences);
    const int c = (job / nsequences) % nconditions;
    const int i = job % nsequences;
    Outcome& outcome = outcomes[job];
    const KeypointSequence& keypoints = inputs[c * nsequences + i];
    outcome.frames = keypoints.frames;
    SequenceFitOptions fit_options = options[a];
    if (fit_options.algorithm == Algorithm::Patches) fit_options.patch.lambda = benchLambda(command, sequences[i].speed);
    try {
      std::ostringstream log;
      const SequenceFit fit = fitSequence(*model, keypoints, fit_options, log);
      for (Eigen::Index f = 0; f < fit.qpos.rows(); ++f) outcome.completed += fit.qpos.row(f).allFinite();
      outcome.empty = static_cast<long>(fit.empty_frames.size());
      std::vector<int> frames(keypoints.frames);
      for (int f = 0; f < keypoints.frames; ++f) frames[f] = f;
      outcome.mpjas = scoreAngles(bodyRotations(*model, fit.qpos), truth[i], bodies, frames).mpjas;
    } catch (const Error& e) {
      outcome.error = e.what();
    }
  });

  result.cells.assign(nconditions, std::vector<RobustnessCell>(nalgorithms));
  for (const Outcome& o : outcomes) result.sequence_mpjas.push_back(o.error.empty() ? o.mpjas : std::nan(""));
  for (int a = 0; a < nalgorithms; ++a) {
    for (int c = 0; c < nconditions; ++c) {
      RobustnessCell& cell = result.cells[c][a];
      double sum = 0;
      long scored = 0;
      for (int i = 0; i < nsequences; ++i) {
        const Outcome& o = outcomes[(a * nconditions + c) * nsequences + i];
        cell.frames += o.frames;
        if (!o.error.empty()) {
          if (cell.failed_sequences++ == 0) cell.first_error = o.error;
          continue;
        }
        cell.completed_frames += o.completed;
        cell.empty_frames += o.empty;
        sum += o.mpjas * o.frames;  // pooled over frames, as the protocol bench pools them
        scored += o.frames;
      }
      cell.mpjas = scored > 0 ? sum / scored : std::nan("");
    }
    if (!command.quiet) {
      err << "bench robustness " << result.algorithms[a] << ": clean " << fixedText(result.cells[0][a].mpjas, 4)
          << " rad, noise 2 cm " << fixedText(result.cells[2][a].mpjas, 4) << " rad\n";
    }
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

std::string robustnessBenchMarkdown(const BenchCommand& command, const RobustnessResult& result) {
  std::ostringstream md;
  std::string algorithms;
  for (const std::string& a : result.algorithms) algorithms += (algorithms.empty() ? "" : ",") + a;
  md << "# kinefit robustness benchmark\n\n";
  md << "`kinefit bench --suite robustness --model " << result.model_path << " --layout " << result.layout
     << " --algorithms " << algorithms << " --seed " << result.seed << " --sequences-per-speed "
     << command.sequences_per_speed
     << (command.opening_frames != ProtocolOptions().opening_frames ? " --opening-frames " + std::to_string(command.opening_frames) : "")
     << " --threads " << result.threads << "`\n\n";
  md << "Model `" << result.model_name << "`: the KinePose protocol's " << result.sequences << " main sequences of "
     << result.frames_per_sequence << " frames (seed " << result.seed << "), keypoints corrupted per row, seeded "
     << "(the same corrupted input for every mode). E = MPJAS in rad over the paper's rotating bodies, pooled over "
     << "frames, against the hidden truth, as the protocol bench scores it. Noise: independent Gaussian per "
     << "coordinate (keypoints in metres). Missing: each keypoint NaN with the given probability, per frame (after the noise where a row has both). "
     << "Bone lengths: per frame, each link vector scaled about its parent keypoint by its own factor in "
     << "[0.9, 1.1], propagated down the chain. 2_5 is left out by default (about 7 frames/s: 5,000 fits would "
     << "take over 10 minutes); --algorithms 1b,frame,sequence,2_5 adds it. Suite time "
     << fixedText(result.seconds, 0) << " s on " << result.threads << " thread(s).\n\n";

  md << "## MPJAS [rad] per mode and corruption\n\n| corruption |";
  for (const std::string& a : result.algorithms) md << " " << a << " |";
  md << " frames completed (sum over the modes) |\n|---|";
  for (size_t a = 0; a < result.algorithms.size(); ++a) md << "---|";
  md << "---|\n";
  for (size_t c = 0; c < result.conditions.size(); ++c) {
    md << "| " << result.conditions[c].name << " |";
    long completed = 0, frames = 0, empty = 0;
    for (const RobustnessCell& cell : result.cells[c]) {
      md << " " << fixedText(cell.mpjas, 4) << (cell.failed_sequences ? " (" + std::to_string(cell.failed_sequences) +
                                                                          " failed)" : "") << " |";
      completed += cell.completed_frames;
      frames += cell.frames;
      empty += cell.empty_frames;
    }
    md << " " << completed << " / " << frames;
    if (empty > 0) md << " (" << empty << " without any link: previous pose kept)";
    md << " |\n";
  }
  md << "\n";

  md << "## Targets (issues 4 and 15)\n\n| target |";
  for (const std::string& a : result.algorithms) md << " " << a << " |";
  md << "\n|---|";
  for (size_t a = 0; a < result.algorithms.size(); ++a) md << "---|";
  md << "\n";
  auto row = [&](const std::string& title, auto cellText) {
    md << "| " << title << " |";
    for (size_t a = 0; a < result.algorithms.size(); ++a) md << " " << cellText(a) << " |";
    md << "\n";
  };
  auto mark = [](bool pass) { return std::string(pass ? "yes" : "**no**"); };
  const auto& cells = result.cells;
  auto index = [&](const std::string& name) {
    for (size_t c = 0; c < result.conditions.size(); ++c) {
      if (result.conditions[c].name == name) return c;
    }
    throw Error("robustness: no condition " + name);
  };
  const size_t clean = index("clean"), noise2 = index("noise 2 cm"), missing30 = index("missing 30%"),
               bones = index("bone lengths +-10%");
  row("noise 2 cm: MPJAS <= 0.10 rad", [&](size_t a) {
    return fixedText(cells[noise2][a].mpjas, 4) + " " + mark(cells[noise2][a].mpjas <= 0.10);
  });
  row("noise 2 cm: MPJAS <= 0.050 rad (issue 15)", [&](size_t a) {
    return fixedText(cells[noise2][a].mpjas, 4) + " " + mark(cells[noise2][a].mpjas <= 0.050);
  });
  row("missing 30%: MPJAS <= 0.020 rad (issue 15)", [&](size_t a) {
    return fixedText(cells[missing30][a].mpjas, 4) + " " + mark(cells[missing30][a].mpjas <= 0.020);
  });
  row("bone lengths +-10%: <= 1.2x clean", [&](size_t a) {
    const double ratio = cells[bones][a].mpjas / cells[clean][a].mpjas;
    return fixedText(ratio, 2) + "x " + mark(ratio <= 1.2);
  });
  row("missing 30%: every frame completes", [&](size_t a) {
    const RobustnessCell& cell = cells[missing30][a];
    return std::to_string(cell.completed_frames) + "/" + std::to_string(cell.frames) + " " +
           mark(cell.completed_frames == cell.frames && cell.failed_sequences == 0);
  });
  md << "\n";
  return md.str();
}

std::string robustnessSequencesCsv(const RobustnessResult& result) {
  std::ostringstream csv;
  csv << "algorithm,condition,sequence,mpjas_rad\n";
  const size_t nconditions = result.conditions.size(), nsequences = result.sequence_names.size();
  for (size_t job = 0; job < result.sequence_mpjas.size(); ++job) {
    const size_t a = job / (nconditions * nsequences), c = (job / nsequences) % nconditions, i = job % nsequences;
    csv << result.algorithms[a] << "," << result.conditions[c].name << "," << result.sequence_names[i] << ",";
    if (std::isfinite(result.sequence_mpjas[job])) csv << fixedText(result.sequence_mpjas[job], 6);
    csv << "\n";
  }
  return csv.str();
}

}  // namespace kinefit::internal
