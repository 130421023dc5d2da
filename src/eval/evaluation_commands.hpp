// The evaluation subcommands as library functions, in the style of commands.hpp: `kinefit synth
// --protocol kinepose` (the paper's synthetic protocol) and `kinefit score` (MPJAS and PA-MPJPE
// of a fitted trajectory against a ground truth). Each returns the exit status and throws
// kinefit::Error for bad input.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>

namespace kinefit {

struct ProtocolSynthCommand {
  std::string out;                                 // output folder
  std::string model = "mjcf/kinepose_imvip22.xml";
  std::string layout = "h36m17";
  std::string format = "csv";                      // keypoint file format: csv | npy | txt
  uint64_t seed = 1;
  bool quiet = false;
};

struct ScoreCommand {
  std::string model = "mjcf/kinepose_imvip22.xml";
  std::string layout = "h36m17";
  std::string qpos;             // the fitted trajectory: qpos.csv or .npy (frames x nq)
  std::string truth;            // ground truth qpos of the same model (.csv or .npy), or
  std::string truth_rotations;  // ground truth rotations .npy (frames x (nbody-1) x 3 x 3)
  std::string keypoints;        // optional: keypoint file, adds PA-MPJPE of the mapped sites
  std::string joints = "rotating";  // rotating | all | comma list of body names
  std::string frames;           // "A:B" (0-based, B exclusive) or empty for every frame
  std::string json_out;         // optional: write the score as JSON here
};

// Generates the protocol (kineposeProtocol) and writes it (writeProtocol) into command.out;
// prints a summary to out and progress to err unless quiet.
int runProtocolSynth(const ProtocolSynthCommand& command, std::ostream& out, std::ostream& err);

// Scores command.qpos against the truth and prints a Markdown table to out; writes JSON when
// json_out is set. Exactly one of truth and truth_rotations must be given.
int runScore(const ScoreCommand& command, std::ostream& out, std::ostream& err);

}  // namespace kinefit
