#include "eval/bench.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <set>
#include <sstream>

#include "util/atomic_file.hpp"
#include "eval/bench_render.hpp"
#include "eval/bench_agreement.hpp"
#include "eval/bench_robustness.hpp"
#include "eval/bench_speed.hpp"
#include "kinefit/error.hpp"
#include "model/layout.hpp"
#include "eval/metrics.hpp"
#include "util/paths.hpp"
#include "eval/protocol.hpp"
#include "eval/score.hpp"
#include "solve/sequence_fit.hpp"
#include "eval/synthetic.hpp"
#include "options/algorithm_options.hpp"
#include "util/parallel.hpp"

namespace kinefit::internal {

namespace {

constexpr char kSpeeds[3] = {'a', 'b', 'c'};

// SPEC.md, "Reported results" (rad per joint; fps on an Intel i7-9700).
const PaperFigures kPaper[] = {
    {"1a", "0.0890", "0.073", "0.0584", "0.120", 0.0890, 0.073, 0.0584, 0.120},
    {"1b", "0.0693", "0.092", "0.0605", "0.0780", 0.0693, 0.092, 0.0605, 0.0780},
    {"2_3", "0.0701", "0.027", "0.0539", "0.0864", 0.0701, 0.027, 0.0539, 0.0864},
    {"2_5", "0.0653", "0.014", "0.0564", "0.0743", 0.0653, 0.014, 0.0564, 0.0743},
};
// The paper's 2_5 on the lower limbs (SPEC.md): with extended phases, and bent only.
const char* const kPaperLowerLimbsExtbent = "0.0271";
const char* const kPaperLowerLimbsBent = "0.0016";

int speedIndex(char speed) {
  for (int s = 0; s < 3; ++s) {
    if (kSpeeds[s] == speed) return s;
  }
  throw Error(std::string("bench: unknown speed '") + speed + "'; expected a, b or c");
}

std::string joined(const std::vector<std::string>& items, const std::string& separator) {
  std::string text;
  for (size_t i = 0; i < items.size(); ++i) text += (i ? separator : "") + items[i];
  return text;
}

std::string fixed(double value, int decimals) {
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  if (!std::isfinite(value)) return "n/a";
  std::ostringstream s;
  s << std::fixed << std::setprecision(decimals) << value;
  return s.str();
}

// An angle error [rad] as the tables print it.
std::string rad(double value) { return fixed(value, 4); }

// A rate with about three significant digits.
std::string rate(double value) {
  if (!std::isfinite(value)) return fixed(value, 0);
  const double magnitude = std::abs(value);
  return fixed(value, magnitude >= 100 ? 0 : magnitude >= 10 ? 1 : magnitude >= 1 ? 2 : 3);
}

std::string duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long total = std::lround(seconds);
  if (total < 60) return std::to_string(total) + " s";
  return std::to_string(total / 60) + " min " + std::to_string(total % 60) + " s";
}

// The command line that reproduces a command.
std::string commandLine(const BenchCommand& command) {
  std::ostringstream s;
  s << "kinefit bench --suite " << command.suite << " --protocol " << command.protocol << " --model " << command.model
    << " --layout " << command.layout << " --algorithms " << joined(command.algorithms, ",") << " --seed "
    << command.seed << " --sequences-per-speed " << command.sequences_per_speed;
  if (command.opening_frames != ProtocolOptions().opening_frames) s << " --opening-frames " << command.opening_frames;
  if (command.lambda >= 0) s << " --lambda " << command.lambda;
  return s.str();
}

// Running sums for means pooled over frames.
struct Mean {
  double sum = 0;
  long count = 0;
  void add(double value, long n = 1) {
    sum += value * n;
    count += n;
  }
  double value() const { return count > 0 ? sum / count : std::nan(""); }
};

std::vector<int> everyFrame(int frames) {
  std::vector<int> all(frames);
  for (int f = 0; f < frames; ++f) all[f] = f;
  return all;
}

}  // namespace

void limbBodies(const Model& model, std::vector<int>* limbs, std::vector<int>* lower) {
  const mjModel* m = model.mj.get();
  std::set<int> all, legs;
  for (const ScalarJoint& sj : model.scalar_joints) {
    if (!sj.bend) continue;
    const int body = m->jnt_bodyid[sj.joint];
    const int parent = m->body_parentid[body];
    all.insert(body);
    if (parent > 0 && m->body_jntnum[parent] > 0) all.insert(parent);
    if (parent > 0 && m->body_parentid[parent] == model.root_body) {
      legs.insert(body);
      if (m->body_jntnum[parent] > 0) legs.insert(parent);
    }
  }
  limbs->assign(all.begin(), all.end());
  lower->assign(legs.begin(), legs.end());
}

const PaperFigures* paperFigures(const std::string& algorithm) {
  for (const PaperFigures& row : kPaper) {
    if (row.algorithm == algorithm) return &row;
  }
  return nullptr;
}

double paperLambda(char speed) {
  switch (speed) {
    case 'a': return 0.7;
    case 'b': return 0.5;
    case 'c': return 0.3;
    default: throw Error(std::string("bench: unknown speed '") + speed + "'; expected a, b or c");
  }
}

double benchLambda(const BenchCommand& command, char speed) {
  return command.lambda >= 0 ? command.lambda : paperLambda(speed);
}

std::vector<std::string> benchSuites(const BenchCommand& command) {
  static const std::vector<std::string> known = {"protocol", "speed", "robustness", "render", "agreement"};
  std::set<std::string> asked;
  std::string rest = command.suite;
  do {
    const size_t comma = rest.find(',');
    const std::string item = rest.substr(0, comma);
    rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
    if (item == "all") {
      asked.insert(known.begin(), known.end());
    } else if (std::find(known.begin(), known.end(), item) != known.end()) {
      asked.insert(item);
    } else {
      throw Error("bench: unknown --suite '" + item + "'; expected protocol, speed, robustness, render, agreement or all");
    }
  } while (!rest.empty());
  std::vector<std::string> suites;
  for (const std::string& suite : known) {
    if (asked.count(suite)) suites.push_back(suite);
  }
  return suites;
}

std::vector<std::string> suiteAlgorithms(const BenchCommand& command, const std::vector<std::string>& defaults) {
  return command.algorithms_given ? command.algorithms : defaults;
}

void validateBenchCommand(const BenchCommand& command) {
  const std::vector<std::string> suites = benchSuites(command);
  if (!command.sequences_csv.empty() && std::find(suites.begin(), suites.end(), "robustness") == suites.end()) {
    throw Error("bench: --sequences-csv needs the robustness suite (--suite robustness)");
  }
  validateThreadCount("bench", command.threads);
  if (command.repeats < 1) throw Error("bench: --repeats must be at least 1, got " + std::to_string(command.repeats));
  if (command.real_frames < 2) {
    throw Error("bench: --real-frames must be at least 2, got " + std::to_string(command.real_frames));
  }
  if (command.long_frames < 20) {
    throw Error("bench: --long-frames must be at least 20, got " + std::to_string(command.long_frames));
  }
  for (int frames : command.file_frames) {
    if (frames < 100) throw Error("bench: --file-frames must each be at least 100, got " + std::to_string(frames));
  }
  if (command.validate_frames < 3) {
    throw Error("bench: --validate-frames must be at least 3, got " + std::to_string(command.validate_frames));
  }
  if (!(command.batch_scale > 0)) throw Error("bench: --batch-scale must be positive");
  if (command.protocol != "kinepose") {
    throw Error("bench: unknown --protocol '" + command.protocol + "'; expected kinepose");
  }
  if (command.algorithms.empty()) throw Error("bench: --algorithms is empty; give e.g. 1a,1b,2_3,2_5");
  std::set<std::string> seen;
  for (const std::string& name : command.algorithms) {
    SequenceFitOptions options;
    bool contacts = false;
    try {
      contacts = parseSpeedAlgorithm(name, &options);  // "+contacts" only means something to the speed suite
    } catch (const Error& e) {
      throw Error(std::string("bench: ") + e.what());
    }
    if (!seen.insert(algorithmName(options) + (contacts ? "+contacts" : "")).second) {
      throw Error("bench: algorithm '" + name + "' is listed twice in --algorithms");
    }
  }
  if (command.sequences_per_speed < 1) {
    throw Error("bench: --sequences-per-speed must be at least 1, got " + std::to_string(command.sequences_per_speed));
  }
  if (command.opening_frames < 1 || command.opening_frames > 11) {
    throw Error("bench: --opening-frames must be 1-11 (of the paper's 30), got " + std::to_string(command.opening_frames));
  }
  if (!std::isfinite(command.lambda)) {
    throw Error("bench: --lambda must be a finite number (negative = the paper's 0.7, 0.5, 0.3 per speed)");
  }
}

BenchResult runProtocolBench(const Model& model, const BenchCommand& command, std::ostream& err) {
  validateBenchCommand(command);

  BenchResult result;
  result.model_name = model.name;
  result.model_path = command.model;
  result.layout = model.layout.name;
  result.seed = command.seed;
  result.sequences_per_speed = command.sequences_per_speed;
  result.opening_frames = command.opening_frames;
  result.lambda = command.lambda;
  result.bodies = rotatingBodies(model);
  for (int b : result.bodies) result.body_names.push_back(model.bodyName(b));
  limbBodies(model, &result.limb_bodies, &result.lower_limb_bodies);
  for (int b : result.limb_bodies) result.limb_body_names.push_back(model.bodyName(b));
  for (int b : result.lower_limb_bodies) result.lower_limb_body_names.push_back(model.bodyName(b));
  if (result.bodies.empty()) throw Error("bench: " + model.mjcf_path + " has no body with a joint to score");

  ProtocolOptions protocol_options;
  protocol_options.seed = command.seed;
  protocol_options.sequences_per_speed = command.sequences_per_speed;
  protocol_options.opening_frames = command.opening_frames;
  result.frames = protocol_options.frames;
  result.boundary_frames = protocol_options.boundary_frames;
  if (!command.quiet) {
    err << "bench: generating the KinePose protocol on " << model.name << " (seed " << command.seed << ", "
        << 6 * command.sequences_per_speed << " + 6 sequences)\n";
  }
  const std::vector<ProtocolSequence> sequences = kineposeProtocol(model, protocol_options);

  // The truth, once for every algorithm.
  std::vector<RotationTrajectory> truth;
  truth.reserve(sequences.size());
  long frames_per_algorithm = 0;
  for (const ProtocolSequence& sequence : sequences) {
    truth.push_back(bodyRotations(model, sequence.motion.qpos));
    frames_per_algorithm += sequence.motion.keypoints.frames;
    if (sequence.boundary_case >= 1 && sequence.boundary_case <= 2) {
      result.boundary_extended[sequence.boundary_case - 1] = sequence.extended;
    }
  }
  std::array<int, 2> boundary_speeds{};
  for (const ProtocolSequence& sequence : sequences) {
    if (sequence.boundary_case >= 1 && sequence.boundary_case <= 2) ++boundary_speeds[sequence.boundary_case - 1];
  }

  const int nbodies = static_cast<int>(result.bodies.size());
  for (size_t a = 0; a < command.algorithms.size(); ++a) {
    SequenceFitOptions options = algorithmOptions(command.algorithms[a]);
    options.quiet = true;
    const std::string name = algorithmName(options);
    const bool patches = options.algorithm == Algorithm::Patches;

    AlgorithmBench bench;
    bench.algorithm = name;
    std::array<Mean, 3> e_speed;
    Mean e_all, e_bent, e_extbent, e_extended_frames, e_bent_frames, opening_extended, opening_bent;
    std::vector<Mean> joint_extbent(nbodies), joint_bent(nbodies);
    for (int c = 0; c < 2; ++c) bench.boundary_frame[c].assign(result.boundary_extended[c].size(), 0.0);

    double algorithm_seconds = 0;
    long frames_done = 0;
    for (size_t i = 0; i < sequences.size(); ++i) {
      const ProtocolSequence& sequence = sequences[i];
      const KeypointSequence& keypoints = sequence.motion.keypoints;
      BenchSequence row;
      row.name = sequence.name;
      row.speed = sequence.speed;
      row.extended_phases = sequence.extended_phases;
      row.boundary_case = sequence.boundary_case;
      row.frames = keypoints.frames;
      if (patches) options.patch.lambda = benchLambda(command, sequence.speed);

      // Time the fit alone: one thread, steady clock.
      const auto started = std::chrono::steady_clock::now();
      const SequenceFit fit = fitSequence(model, keypoints, options, err);
      row.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      row.lambda = fit.lambda;

      const RotationTrajectory predicted = bodyRotations(model, fit.qpos);
      const std::vector<int> frames = everyFrame(row.frames);
      const AngleScore score = scoreAngles(predicted, truth[i], result.bodies, frames);
      row.mpjas = score.mpjas;

      if (sequence.boundary_case == 0) {
        const int s = speedIndex(sequence.speed);
        e_speed[s].add(score.mpjas, row.frames);
        e_all.add(score.mpjas, row.frames);
        bench.frames_speed[s] += row.frames;
        bench.seconds_speed[s] += row.seconds;
        (sequence.extended_phases ? e_extbent : e_bent).add(score.mpjas, row.frames);
        std::vector<Mean>& joints = sequence.extended_phases ? joint_extbent : joint_bent;
        for (int b = 0; b < nbodies; ++b) joints[b].add(score.per_body[b], row.frames);
        if (sequence.extended_phases) {
          for (int f = 0; f < row.frames; ++f) {
            (sequence.extended[f] ? e_extended_frames : e_bent_frames).add(score.per_frame[f]);
          }
          if (!result.limb_bodies.empty()) {
            const AngleScore limbs = scoreAngles(predicted, truth[i], result.limb_bodies, frames);
            bool opening = true;
            for (int f = 0; f < row.frames; ++f) {
              opening = opening && sequence.extended[f];
              if (opening) opening_extended.add(limbs.per_frame[f]);
              else if (!sequence.extended[f]) opening_bent.add(limbs.per_frame[f]);
            }
          }
        }
      } else {
        const int c = sequence.boundary_case - 1;
        bench.boundary_seconds += row.seconds;
        if (!result.limb_bodies.empty()) {
          const AngleScore limbs = scoreAngles(predicted, truth[i], result.limb_bodies, frames);
          for (int f = 0; f < row.frames; ++f) bench.boundary_frame[c][f] += limbs.per_frame[f] / boundary_speeds[c];
        }
      }
      bench.sequences.push_back(row);

      algorithm_seconds += row.seconds;
      frames_done += row.frames;
      if (!command.quiet) {
        const double left = algorithm_seconds / frames_done * (frames_per_algorithm - frames_done);
        err << "bench " << name << " (" << a + 1 << "/" << command.algorithms.size() << "): " << i + 1 << "/"
            << sequences.size() << " " << row.name << ", " << row.frames << " frames in " << fixed(row.seconds, 2)
            << " s, MPJAS " << rad(row.mpjas) << " rad; " << name << " about " << duration(left) << " left\n";
      }
    }

    double main_seconds = 0;
    int main_frames = 0;
    for (int s = 0; s < 3; ++s) {
      bench.e_speed[s] = e_speed[s].value();
      bench.fps_speed[s] = bench.seconds_speed[s] > 0 ? bench.frames_speed[s] / bench.seconds_speed[s] : std::nan("");
      main_seconds += bench.seconds_speed[s];
      main_frames += bench.frames_speed[s];
    }
    bench.fps_all = main_seconds > 0 ? main_frames / main_seconds : std::nan("");
    bench.e_all = e_all.value();
    bench.e_bent = e_bent.value();
    bench.e_extbent = e_extbent.value();
    bench.e_extended_frames = e_extended_frames.value();
    bench.e_bent_frames = e_bent_frames.value();
    bench.opening_extended = opening_extended.value();
    bench.opening_bent = opening_bent.value();
    bench.opening_ratio = bench.opening_extended / bench.opening_bent;
    for (int b = 0; b < nbodies; ++b) {
      bench.joint_extbent.push_back(joint_extbent[b].value());
      bench.joint_bent.push_back(joint_bent[b].value());
    }
    for (int c = 0; c < 2; ++c) {
      Mean extended, bent;
      for (size_t f = 0; f < bench.boundary_frame[c].size(); ++f) {
        (result.boundary_extended[c][f] ? extended : bent).add(bench.boundary_frame[c][f]);
      }
      if (result.limb_bodies.empty()) extended = bent = Mean();
      bench.boundary_extended[c] = extended.value();
      bench.boundary_bent[c] = bent.value();
      bench.boundary_ratio[c] = bench.boundary_extended[c] / bench.boundary_bent[c];
    }
    result.fit_seconds += algorithm_seconds;
    if (!command.quiet) {
      err << "bench " << name << ": E " << rad(bench.e_all) << " rad, " << rate(bench.fps_all) << " frames/s, "
          << duration(algorithm_seconds) << " of fitting\n";
    }
    result.algorithms.push_back(std::move(bench));
  }
  return result;
}

std::string protocolBenchMarkdown(const BenchResult& result) {
  std::ostringstream md;
  BenchCommand command;
  command.model = result.model_path;
  command.layout = result.layout;
  command.algorithms.clear();
  for (const AlgorithmBench& a : result.algorithms) command.algorithms.push_back(a.algorithm);
  command.seed = result.seed;
  command.sequences_per_speed = result.sequences_per_speed;
  command.opening_frames = result.opening_frames;
  command.lambda = result.lambda;
  const int main_sequences = 6 * result.sequences_per_speed;
  const std::string lambda_text = result.lambda >= 0 ? fixed(result.lambda, 3) + " at every speed"
                                                     : "the paper's 0.7 (a), 0.5 (b), 0.3 (c)";

  md << "# KinePose protocol benchmark\n\n";
  md << "`" << commandLine(command) << "`\n\n";
  md << "Model `" << result.model_name << "` (" << result.model_path << "), layout " << result.layout << ", seed "
     << result.seed << ": " << main_sequences << " sequences of " << result.frames << " frames ("
     << result.sequences_per_speed << " bent only + " << result.sequences_per_speed
     << " extended & bent per speed, each opening with " << result.opening_frames
     << " extended frames of 30; largest joint change per frame pi/500 (a), pi/200 (b), pi/70 (c) rad) and 6 "
     << "boundary sequences of " << result.boundary_frames << " frames. E = MPJAS in rad per joint over the N = "
     << result.bodies.size() << " rotating bodies (" << joined(result.body_names, ", ")
     << "), pooled over frames. Temporal weight of 2_M: " << lambda_text << ".\n\n";
  md << "frames/s: single thread on this machine (wall time of the fit alone); the paper's on an Intel i7-9700. "
     << "Total fit time " << duration(result.fit_seconds) << ".\n\n";

  // Table 1.
  md << "## Table 1: E and optimised frames per second per speed\n\n";
  md << "| algorithm | E a | E b | E c | E all | E all (paper) | fps a | fps b | fps c | fps all | fps all (paper) |"
        " fps ours / paper |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const AlgorithmBench& a : result.algorithms) {
    const PaperFigures* paper = paperFigures(a.algorithm);
    md << "| " << a.algorithm << " | " << rad(a.e_speed[0]) << " | " << rad(a.e_speed[1]) << " | "
       << rad(a.e_speed[2]) << " | " << rad(a.e_all) << " | " << (paper ? paper->e_all : "-") << " | "
       << rate(a.fps_speed[0]) << " | " << rate(a.fps_speed[1]) << " | " << rate(a.fps_speed[2]) << " | "
       << rate(a.fps_all) << " | " << (paper ? paper->fps : "-") << " | "
       << (paper ? rate(a.fps_all / paper->fps_value) + "x" : std::string("-")) << " |\n";
  }
  md << "\n";

  // Table 2.
  md << "## Table 2: bent only vs extended & bent\n\n";
  md << "| algorithm | E bent only | E bent only (paper) | E extended & bent | E extended & bent (paper) |"
        " extended & bent: extended frames | extended & bent: bent frames |\n";
  md << "|---|---|---|---|---|---|---|\n";
  for (const AlgorithmBench& a : result.algorithms) {
    const PaperFigures* paper = paperFigures(a.algorithm);
    md << "| " << a.algorithm << " | " << rad(a.e_bent) << " | " << (paper ? paper->e_bent : "-") << " | "
       << rad(a.e_extbent) << " | " << (paper ? paper->e_extbent : "-") << " | " << rad(a.e_extended_frames)
       << " | " << rad(a.e_bent_frames) << " |\n";
  }
  md << "\n";

  // Per-joint tables (paper Fig. 6 and supplementary Fig. 4).
  const bool has_2_5 = std::any_of(result.algorithms.begin(), result.algorithms.end(),
                                   [](const AlgorithmBench& a) { return a.algorithm == "2_5"; });
  auto subsetMean = [&](const std::vector<double>& per_body, const std::vector<int>& subset) {
    Mean mean;
    for (size_t b = 0; b < result.bodies.size(); ++b) {
      if (std::find(subset.begin(), subset.end(), result.bodies[b]) != subset.end()) mean.add(per_body[b]);
    }
    return mean.value();
  };
  auto jointTable = [&](const std::string& title, bool extbent) {
    md << "## " << title << "\n\n| body |";
    for (const AlgorithmBench& a : result.algorithms) md << " " << a.algorithm << " |";
    if (has_2_5) md << " 2_5 (paper) |";
    md << "\n|---|";
    for (size_t i = 0; i < result.algorithms.size() + (has_2_5 ? 1 : 0); ++i) md << "---|";
    md << "\n";
    for (size_t b = 0; b < result.bodies.size(); ++b) {
      md << "| " << result.body_names[b] << " |";
      for (const AlgorithmBench& a : result.algorithms) {
        md << " " << rad(extbent ? a.joint_extbent[b] : a.joint_bent[b]) << " |";
      }
      if (has_2_5) md << " - |";
      md << "\n";
    }
    md << "| **all " << result.bodies.size() << " (E)** |";
    for (const AlgorithmBench& a : result.algorithms) md << " " << rad(extbent ? a.e_extbent : a.e_bent) << " |";
    if (has_2_5) md << " " << (extbent ? paperFigures("2_5")->e_extbent : paperFigures("2_5")->e_bent) << " |";
    md << "\n";
    if (!result.limb_bodies.empty()) {
      md << "| limb joints (" << joined(result.limb_body_names, ", ") << ") |";
      for (const AlgorithmBench& a : result.algorithms) {
        md << " " << rad(subsetMean(extbent ? a.joint_extbent : a.joint_bent, result.limb_bodies)) << " |";
      }
      if (has_2_5) md << " - |";
      md << "\n";
    }
    if (!result.lower_limb_bodies.empty()) {
      md << "| lower limbs (" << joined(result.lower_limb_body_names, ", ") << ") |";
      for (const AlgorithmBench& a : result.algorithms) {
        md << " " << rad(subsetMean(extbent ? a.joint_extbent : a.joint_bent, result.lower_limb_bodies)) << " |";
      }
      if (has_2_5) md << " " << (extbent ? kPaperLowerLimbsExtbent : kPaperLowerLimbsBent) << " |";
      md << "\n";
    }
    md << "\n";
  };
  jointTable("Per-joint MPJAS [rad], extended & bent sequences (paper Fig. 6)", true);
  jointTable("Per-joint MPJAS [rad], bent-only sequences (paper supplementary Fig. 4)", false);
  if (has_2_5) {
    md << "The paper gives per-joint values only as bar charts; its text reports 2_5 on the lower limbs (0.0271 rad "
          "with extended phases, 0.0016 bent only), shown in the 2_5 (paper) column.\n\n";
  }

  // Boundary cases (supplementary C).
  const char* const case_text[2] = {"bent, then extended at the end", "extended at the start, then bent"};
  for (int c = 0; c < 2; ++c) {
    const std::vector<char>& extended = result.boundary_extended[c];
    md << "## Boundary case " << c + 1 << " (supplementary C): " << case_text[c] << "\n\n";
    md << "MPJAS [rad] over the limb joints (" << joined(result.limb_body_names, ", ")
       << ") per frame, averaged over the three speeds. E = limbs extended (every bend joint at 0), b = bent";
    if (c == 0) md << " (frame 12 has its bend angles halved, between the phases, and counts as bent)";
    md << ".\n\n| frame | limbs |";
    for (const AlgorithmBench& a : result.algorithms) md << " " << a.algorithm << " |";
    md << "\n|---|---|";
    for (size_t i = 0; i < result.algorithms.size(); ++i) md << "---|";
    md << "\n";
    for (size_t f = 0; f < extended.size(); ++f) {
      md << "| " << f + 1 << " | " << (extended[f] ? "E" : "b") << " |";
      for (const AlgorithmBench& a : result.algorithms) {
        md << " " << (result.limb_bodies.empty() ? std::string("n/a") : rad(a.boundary_frame[c][f])) << " |";
      }
      md << "\n";
    }
    md << "| **mean, extended frames** | E |";
    for (const AlgorithmBench& a : result.algorithms) md << " " << rad(a.boundary_extended[c]) << " |";
    md << "\n| **mean, bent frames** | b |";
    for (const AlgorithmBench& a : result.algorithms) md << " " << rad(a.boundary_bent[c]) << " |";
    md << "\n| **ratio extended / bent** | E/b |";
    for (const AlgorithmBench& a : result.algorithms) md << " " << rate(a.boundary_ratio[c]) << " |";
    md << "\n\n";
  }
  if (!result.limb_bodies.empty()) {
    md << "## Extended frames that open a sequence\n\n"
       << "The extended & bent half of the main protocol: MPJAS [rad] over the same limb joints, pooled over the "
          "frames before each sequence's first bent frame and over its bent frames (issue 4: extended at most 1.5 "
          "times bent).\n\n| |";
    for (const AlgorithmBench& a : result.algorithms) md << " " << a.algorithm << " |";
    md << "\n|---|";
    for (size_t i = 0; i < result.algorithms.size(); ++i) md << "---|";
    md << "\n| **opening extended frames** |";
    for (const AlgorithmBench& a : result.algorithms) md << " " << rad(a.opening_extended) << " |";
    md << "\n| **bent frames** |";
    for (const AlgorithmBench& a : result.algorithms) md << " " << rad(a.opening_bent) << " |";
    md << "\n| **ratio** |";
    for (const AlgorithmBench& a : result.algorithms) md << " " << rate(a.opening_ratio) << " |";
    md << "\n\n";
  }

  // Per sequence.
  md << "## E per sequence [rad]\n\n| sequence | frames |";
  for (const AlgorithmBench& a : result.algorithms) md << " " << a.algorithm << " |";
  md << "\n|---|---|";
  for (size_t i = 0; i < result.algorithms.size(); ++i) md << "---|";
  md << "\n";
  if (!result.algorithms.empty()) {
    const std::vector<BenchSequence>& rows = result.algorithms.front().sequences;
    for (size_t i = 0; i < rows.size(); ++i) {
      md << "| " << rows[i].name << " | " << rows[i].frames << " |";
      for (const AlgorithmBench& a : result.algorithms) md << " " << rad(a.sequences[i].mpjas) << " |";
      md << "\n";
    }
  }
  md << "\n";
  return md.str();
}

}  // namespace kinefit::internal

namespace kinefit {

int runBench(const BenchCommand& command, std::ostream& out, std::ostream& err) {
  internal::validateBenchCommand(command);
  std::string markdown;
  for (const std::string& suite : internal::benchSuites(command)) {
    std::string text;
    if (suite == "protocol") {
      BenchCommand protocol = command;
      protocol.suite = "protocol";
      const auto model = internal::loadModelAndLayout(command.model, command.layout);
      text = internal::protocolBenchMarkdown(internal::runProtocolBench(*model, protocol, err));
    } else if (suite == "speed") {
      // The link, not its target's name: a rebuild during the run must not swap the binary.
      text = internal::speedBenchMarkdown(command, internal::runSpeedBench(command, "/proc/self/exe", err));
    } else if (suite == "render") {
      text = internal::renderBenchMarkdown(command, internal::runRenderBench(command, err));
    } else if (suite == "agreement") {
      text = internal::agreementBenchMarkdown(command, internal::runAgreementBench(command, err));
    } else {
      const internal::RobustnessResult result = internal::runRobustnessBench(command, err);
      text = internal::robustnessBenchMarkdown(command, result);
      if (!command.sequences_csv.empty()) {
        internal::writeFileAtomically(command.sequences_csv, internal::robustnessSequencesCsv(result));
        if (!command.quiet) err << "bench: wrote " << command.sequences_csv << "\n";
      }
    }
    out << text << std::flush;
    markdown += text;
  }
  if (!command.out.empty()) {
    internal::writeFileAtomically(command.out, markdown);
    if (!command.quiet) err << "bench: wrote " << command.out << "\n";
  }
  return 0;
}

}  // namespace kinefit
