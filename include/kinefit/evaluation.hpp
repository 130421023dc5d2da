// The evaluation commands: synthetic motion with a hidden truth (`kinefit synth`), scoring a
// fitted trajectory against a truth (`kinefit score`), comparing its joint-angle curves with
// another tool's (`kinefit compare`) and the benchmarks (`kinefit bench`).
// Each takes its command's options, prints its report (Markdown for score and bench) to out and
// progress to err, returns the exit status and throws kinefit::Error for bad input.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "kinefit/fit.hpp"

namespace kinefit {

struct SynthCommand {
  std::string out;                        // output folder
  std::string model = "mjcf/humanoid.xml";
  std::string layout = "h36m17";
  std::string format = "csv";             // keypoint file format: csv | npy | txt
  int frames = 60;
  double fps = 30;
  uint64_t seed = 1;
  double max_step_deg = 1.8;              // largest per-frame joint change [deg]
  std::string stance;                     // a foot body kept flat and still (one-leg stance), or none
  double noise = 0;                       // Gaussian noise added to every keypoint coordinate [m] (deviation)
  double lowpass_hz = 0;                  // then a zero-phase Butterworth low-pass (order 4) at this cutoff; 0: none
  bool quiet = false;
};

struct ProtocolSynthCommand {
  std::string out;                                 // output folder
  std::string model = "mjcf/kinepose_imvip22.xml";
  std::string layout = "h36m17";
  std::string format = "csv";                      // keypoint file format: csv | npy | txt
  uint64_t seed = 1;
  int opening_frames = 3;                          // extended frames opening each extended-and-bent sequence (1-11)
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
  std::string plot_out;         // optional: per-joint MPJAS bars as SVG here (the paper's Figure 6)
};

// `kinefit compare`: a fit's joint-angle curves against a reference's, joint by joint.
struct CompareCommand {
  std::string model = "mjcf/humanoid.xml";
  std::string qpos;       // the fit: qpos.csv or .npy of model
  // The curves to compare with: an OpenSim storage file (.mot, .sto: inverse kinematics' output)
  // or a qpos (.csv, .npy) of the same model, such as a synthetic motion's hidden truth.
  std::string reference;
  std::string map;        // .mot / .sto: "reference,joint[,sign]" lines; none: columns named as the joints
  std::string joints;     // comma list of the model's joints; empty: every one matched (and not flat in both)
  std::string frames;     // "A:B" (0-based, B exclusive) of both, or empty for every frame
  double min_correlation = 0.9;  // a joint passes with r at least this ...
  double max_sd_deg = 6;         // ... and an offset-free SD of the difference at most this [deg]
  std::string json_out;   // optional: write the comparison as JSON here
  bool quiet = false;     // no notes on stderr
};

struct BenchCommand {
  // protocol (the paper's tables), speed (frames/s, threads, memory), robustness (noise, gaps,
  // bone lengths, outliers), render (frames/s of kinefit render to .mp4), agreement (joint-angle
  // curves against a known truth through BODY_25B markers), all, or a comma list of them.
  std::string suite = "protocol";
  std::string protocol = "kinepose";                          // the only protocol so far
  std::string model = "mjcf/kinepose_imvip22.xml";
  std::string layout = "h36m17";
  // parseAlgorithm names; the protocol suite runs the paper's algorithms beside kinefit's modes.
  std::vector<std::string> algorithms = {"1a", "1b", "2_3", "2_5", "frame", "sequence"};
  uint64_t seed = 1;                                          // ProtocolOptions::seed
  int sequences_per_speed = 4;                                // bent/extbent pairs per speed (paper: 4)
  int opening_frames = 3;  // ProtocolOptions::opening_frames: extended frames opening each extbent sequence
  double lambda = -1;  // temporal weight of 2_M; negative = the paper's per speed (0.7 a, 0.5 b, 0.3 c)
  std::string out;     // optional: also write the Markdown to this file (atomically)
  std::string sequences_csv;  // robustness, optional: every fit's MPJAS as CSV (atomically)
  bool quiet = false;  // no progress on stderr
  // False: each suite fits its own default algorithms (speed: frame, sequence, 1b, 2_5;
  // robustness: 1b, frame, sequence); true: every suite fits `algorithms`.
  bool algorithms_given = false;
  int threads = defaultThreadCount();  // speed: the batch's threads; robustness: fits at once
  int repeats = 3;                     // speed: runs per case (medians are reported)
  int long_frames = 100000;            // speed: sequence-mode frames of the long run (short: / 10)
  int validate_frames = 10000;         // speed: trajectory length for `kinefit validate`
  // speed: real keypoints timed as the synthetic long run is, as read and played forwards then
  // backwards to real_frames (so that tiling adds no jump); skipped when the file is absent.
  std::string real_keypoints = "../shared/data/motionbert_baseball_277f_h36m17.npy";
  std::string real_up = "-y";          // its up axis (parseUpAxis)
  int real_frames = 5540;
  // speed: lengths of the long-file runs (`kinefit fit FILE`, checks included, chunked past
  // file_chunk_frames); the ratio compares the two largest.
  std::vector<int> file_frames = {10000, 100000, 1000000};
  int file_chunk_frames = 20000;       // speed: the long-file runs' --chunk-frames
  double batch_scale = 1;              // speed, agreement: multiplies every batch's frames (tests: tiny runs)
};

// A smooth random motion of the joints the layout sees, written as OUT/keypoints.<format> (z up,
// metres) and its truth OUT/truth_qpos.npy.
int runSynth(const SynthCommand& command, std::ostream& out, std::ostream& err);

// The paper's synthetic protocol (24 sequences and 6 boundary cases) written into command.out.
int runProtocolSynth(const ProtocolSynthCommand& command, std::ostream& out, std::ostream& err);

// MPJAS (and with keypoints PA-MPJPE) of command.qpos against the truth, as a Markdown table;
// JSON too with json_out. Exactly one of truth and truth_rotations must be given.
int runScore(const ScoreCommand& command, std::ostream& out, std::ostream& err);

// Prints a Markdown table of every compared joint (Pearson's r, the offset-free SD and the mean
// of the difference, its RMS, both curves' ranges) and returns 0 when every joint passes, 1 when
// one does not. Throws kinefit::Error for bad input (unreadable files, a different number of
// frames, a map or joint list that names what the model or the reference lacks, nothing to compare).
int runCompare(const CompareCommand& command, std::ostream& out, std::ostream& err);

// Runs the command's suites (protocol, speed, robustness, render) and prints their Markdown, writing it
// to command.out too when given. The speed suite re-executes this process's executable (kinefit
// itself) with `bench --speed-case` for every case it measures.
int runBench(const BenchCommand& command, std::ostream& out, std::ostream& err);

// The child side of the speed suite: one case ("key=value;..." as the suite formats it) measured
// in this process, one line of results on out.
int runBenchSpeedCase(const std::string& speed_case, std::ostream& out);

}  // namespace kinefit
