// The kinefit subcommands as library functions: the executable only parses arguments into these
// structs and calls them. Each returns the process exit status and throws kinefit::Error for bad
// input (the caller prints it as one line and exits non-zero).
#pragma once

#include <cstdint>
#include <ostream>
#include <string>

namespace kinefit {

struct FitCommand {
  std::string keypoints;                  // input file
  std::string out;                        // output folder
  std::string model = "mjcf/humanoid.xml";
  std::string layout = "h36m17";
  std::string format = "auto";            // auto | txt | npy | csv
  std::string up = "z";                   // the input's up axis, e.g. -y for camera coordinates
  std::string units = "auto";             // m | cm | mm | auto (guessed from link lengths)
  double fps = 30;
  std::string algorithm = "1b";           // 1a | 1b | 2_M (M >= 2)
  double lambda = 0.5;                    // temporal weight of 2_M
  std::string init;                       // initial pose: qpos file or keyframe name
  double neutral_weight = 1e-3;
  int max_evaluations = 400;
  bool quiet = false;
};

// Parses "1a", "1b" or "2_M" into options.algorithm / patch_frames; throws kinefit::Error.
void parseAlgorithm(const std::string& text, struct SequenceFitOptions* options);

struct InspectCommand {
  std::string model = "mjcf/humanoid.xml";
  std::string layout;  // optional
};

struct SynthCommand {
  std::string out;                        // output folder
  std::string model = "mjcf/humanoid.xml";
  std::string layout = "h36m17";
  std::string format = "csv";             // keypoint file format: csv | npy | txt
  int frames = 60;
  double fps = 30;
  uint64_t seed = 1;
  double max_step_deg = 1.8;              // largest per-frame joint change [deg]
  bool quiet = false;
};

int runFit(const FitCommand& command, std::ostream& out, std::ostream& err);
int runInspect(const InspectCommand& command, std::ostream& out);
int runSynth(const SynthCommand& command, std::ostream& out, std::ostream& err);

}  // namespace kinefit
