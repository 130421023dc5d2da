// Layer eval/: synthetic motion, the paper's protocol, keypoint corruptions, scoring and the
// benchmarks. May include every layer of src/ (util/, model/, io/, solve/, physics/, api/,
// options/) and include/kinefit/, never app/.
//
// `kinefit bench --protocol kinepose`: runs the paper's algorithms on its synthetic protocol
// (protocol.hpp), scores MPJAS against the hidden truth and prints the paper's Table 1, Table 2,
// the per-joint errors of its Figure 6 (and supplementary Fig. 4) and the two boundary cases of
// supplementary C frame by frame, with the paper's published numbers (SPEC.md) next to ours.
#pragma once

#include <array>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "kinefit/evaluation.hpp"
#include "model/model.hpp"

namespace kinefit::internal {


// The suites a command runs, in the order protocol, speed, robustness, render, from its comma list
// ("all" = every one). Throws kinefit::Error naming an unknown suite and the valid ones.
std::vector<std::string> benchSuites(const BenchCommand& command);

// The algorithms a suite fits: command.algorithms when given, else the suite's defaults.
std::vector<std::string> suiteAlgorithms(const BenchCommand& command, const std::vector<std::string>& defaults);

// The paper's published figures for one algorithm (SPEC.md, "Reported results"): as printed
// (text) and as numbers. E in rad per joint; fps = optimised frames per second on an i7-9700.
struct PaperFigures {
  std::string algorithm;
  std::string e_all, fps, e_bent, e_extbent;
  double e_all_value = 0, fps_value = 0, e_bent_value = 0, e_extbent_value = 0;
};

// The paper's figures for "1a", "1b", "2_3" or "2_5"; null for any other algorithm.
const PaperFigures* paperFigures(const std::string& algorithm);

// Bodies of the bend joints (knees, elbows) and their parent bodies (hips, shoulders), in body
// order; lower: the pairs whose parent body hangs from the root body (the legs).
void limbBodies(const Model& model, std::vector<int>* limbs, std::vector<int>* lower);

// The paper's temporal weight of 2_M at a protocol speed: 0.7 at 'a' (slow), 0.5 at 'b', 0.3 at
// 'c' (fast). Throws kinefit::Error for another speed.
double paperLambda(char speed);

// The temporal weight the benchmark gives 2_M at a speed: command.lambda when it is zero or
// positive, else paperLambda(speed).
double benchLambda(const BenchCommand& command, char speed);

// One fitted sequence of the benchmark.
struct BenchSequence {
  std::string name;       // ProtocolSequence::name
  char speed = 'a';
  bool extended_phases = false;
  int boundary_case = 0;
  int frames = 0;
  double lambda = 0;      // temporal weight the fit used (SequenceFit::lambda; 0 for frame by frame)
  double seconds = 0;     // wall time of fitSequence alone [s]
  double mpjas = 0;       // over the rotating bodies and every frame [rad]
};

// Every number of one algorithm on the protocol. MPJAS values are in rad, pooled over frames
// (mean over every scored frame and body) and over the rotating bodies unless said otherwise.
struct AlgorithmBench {
  std::string algorithm;                    // algorithmName, e.g. "2_5"
  std::array<double, 3> e_speed{};          // main protocol (both halves) at speeds a, b, c
  double e_all = 0;                         // main protocol, every frame
  double e_bent = 0;                        // bent-only sequences
  double e_extbent = 0;                     // extended & bent sequences
  double e_extended_frames = 0;             // extended & bent sequences, extended frames only
  double e_bent_frames = 0;                 // extended & bent sequences, bent frames only
  std::array<int, 3> frames_speed{};        // frames fitted per speed (main protocol)
  std::array<double, 3> seconds_speed{};    // fit wall time per speed (main protocol) [s]
  std::array<double, 3> fps_speed{};        // frames_speed / seconds_speed [frames/s]
  double fps_all = 0;                       // all main frames / all main seconds [frames/s]
  std::vector<double> joint_extbent;        // per BenchResult::bodies, extended & bent half
  std::vector<double> joint_bent;           // per BenchResult::bodies, bent-only half
  // Boundary cases 1 and 2: per frame, MPJAS over BenchResult::limb_bodies averaged over the
  // three speeds; then its mean over the extended and over the bent frames, and their ratio.
  std::array<std::vector<double>, 2> boundary_frame;
  std::array<double, 2> boundary_extended{};
  std::array<double, 2> boundary_bent{};
  std::array<double, 2> boundary_ratio{};   // boundary_extended / boundary_bent
  double boundary_seconds = 0;              // fit wall time of the six boundary sequences [s]
  // The extended & bent half's opening extended frames (before the first bent frame) and its
  // bent frames, MPJAS over BenchResult::limb_bodies pooled over frames; and their ratio. The
  // same question as boundary case 2, asked of every main sequence with extended phases.
  double opening_extended = 0;
  double opening_bent = 0;
  double opening_ratio = 0;                 // opening_extended / opening_bent
  std::vector<BenchSequence> sequences;     // every sequence, in protocol order
};

struct BenchResult {
  std::string model_name;                   // <mujoco model=...>
  std::string model_path;                   // as given in the command
  std::string layout;                       // layout name
  uint64_t seed = 1;
  int sequences_per_speed = 0;
  int opening_frames = 3;                   // ProtocolOptions::opening_frames
  int frames = 0;                           // frames per main sequence
  int boundary_frames = 0;                  // frames per boundary sequence
  double lambda = -1;                       // as in BenchCommand (negative = the paper's per speed)
  std::vector<int> bodies;                  // rotatingBodies (the paper's 14 on IMVIP22)
  std::vector<std::string> body_names;
  std::vector<int> limb_bodies;             // bodies of bend joints (ScalarJoint::bend) and their parents
  std::vector<std::string> limb_body_names;
  std::vector<int> lower_limb_bodies;       // limb bodies whose upper body hangs from the root body
  std::vector<std::string> lower_limb_body_names;
  std::array<std::vector<char>, 2> boundary_extended;  // per frame of cases 1, 2: 1 = extended
  std::vector<AlgorithmBench> algorithms;   // in the command's order
  double fit_seconds = 0;                   // total fit wall time, every algorithm and sequence [s]
};

// Checks a command before any work: known suites (benchSuites), protocol "kinepose", at least
// one algorithm, every name known to parseAlgorithm and none twice, sequences_per_speed >= 1, a
// finite lambda, threads >= 1, repeats >= 1, long_frames >= 20, validate_frames >= 3 and
// batch_scale > 0. Throws kinefit::Error naming the bad value and the valid ones.
void validateBenchCommand(const BenchCommand& command);

// Generates the protocol (kineposeProtocol with command.seed and sequences_per_speed), fits every
// sequence with each algorithm (fitSequence, quiet, single thread, timed with steady_clock around
// the fit alone) and scores it. Progress (algorithm, sequence, time left) goes to err unless
// command.quiet. Throws kinefit::Error for a bad command (validateBenchCommand).
BenchResult runProtocolBench(const Model& model, const BenchCommand& command, std::ostream& err);

// The result as Markdown: a header (command, model, seed, protocol sizes, machine note), Table 1
// (E and frames/s per speed), Table 2 (bent only vs extended & bent), the per-joint MPJAS on both
// halves, the two boundary cases frame by frame, and E per sequence; the paper's figures in
// adjacent columns. Holds nothing that depends on the date.
std::string protocolBenchMarkdown(const BenchResult& result);


}  // namespace kinefit::internal
