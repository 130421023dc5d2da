// `kinefit bench --suite speed`: frames per second of each fitting mode on both shipped models,
// on one thread and on --threads threads (a batch of independent sequences), the cost of a
// 10x longer sequence, and `kinefit validate` on a long trajectory. Every case runs in a fresh
// child process (kinefit re-executed), so that the peak RSS that wait4 reports is that case's
// alone and one case's heap cannot slow the next.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "eval/bench.hpp"
#include "solve/sequence_fit.hpp"

namespace kinefit::internal {

// One measured child run: a batch of synthetic sequences (synthesizeMotion, seeds seed..seed+n-1)
// of one model fitted with one algorithm on `threads` threads.
struct SpeedCase {
  std::string model;      // MJCF path as the commands take it
  std::string layout;
  std::string algorithm;  // parseAlgorithm name
  int sequences = 1;
  int frames = 100;       // per sequence
  int threads = 1;
  uint64_t seed = 1;
  std::string qpos_out;   // optional: every fitted qpos (sequence order, row-major doubles) written here
  // Optional: fit this keypoint file (up axis `up`) played forwards then backwards to `frames`
  // (palindromeTiling) instead of synthetic motion; `seed` is then unused.
  std::string input;
  std::string up;
};

// Frame i of a sequence of `frames` frames played forwards, backwards, forwards, ...: k = i mod
// 2F if k < F, else 2F - 1 - k. The turns repeat a frame, so no jump is added.
int palindromeFrame(int i, int frames);

// keypoints played so (palindromeFrame) and cut at frames.
KeypointSequence palindromeTiling(const KeypointSequence& keypoints, int frames);

// "ALGORITHM+contacts" is the algorithm followed by the floor placement and the contact stage of
// `kinefit fit --contacts`. Parses the algorithm into options (throws kinefit::Error like
// parseAlgorithm) and says whether contacts follow.
bool parseSpeedAlgorithm(const std::string& name, SequenceFitOptions* options);

// "key=value;key=value" and back (the child's --speed-case argument). parseSpeedCase throws
// kinefit::Error for an unknown key or a malformed number.
std::string formatSpeedCase(const SpeedCase& speed_case);
SpeedCase parseSpeedCase(const std::string& text);

// The child side: loads the model, synthesises the batch, fits it (parallelFor over sequences,
// quiet) and prints one line "seconds=<wall time of the fits> cpu_seconds=<their CPU time>
// frames=<total> rss_before_kb=<peak RSS before fitting>". Returns 0; throws kinefit::Error for a bad case.
int runSpeedCase(const SpeedCase& speed_case, std::ostream& out);

// A case measured `repeats` times.
struct SpeedRow {
  std::string model_path, model_name, algorithm;
  int sequences = 0, frames = 0, threads = 1;
  std::vector<double> seconds;   // fit wall time per repeat [s]
  std::vector<double> cpu_seconds;  // CPU time (user + system, every thread) of the fits per repeat [s]
  double median_seconds = 0;
  double fps = 0;                // sequences * frames / median_seconds [frames/s]
  long peak_rss_kb = 0;          // largest over repeats [KiB]
  long rss_before_kb = 0;        // the child's peak before fitting (model + input) [KiB]
  bool identical = true;         // qpos bytes equal to the first one-thread run (every repeat)
};

struct ValidateRow {
  std::string model_path;
  int frames = 0;
  std::vector<double> seconds;   // whole `kinefit validate` process, per repeat [s]
  double median_seconds = 0;
  long peak_rss_kb = 0;
};

// `kinefit fit FILE --out DIR --threads 1 --quiet` (the default fit, checks included) on one
// synthetic file of `frames` frames: a 10,000-frame motion tiled forwards and backwards.
struct FileRow {
  int frames = 0;
  int chunks = 1;                // fit.json "chunks", 1 for a whole fit
  std::vector<double> seconds;   // the whole process, per run [s]
  double median_seconds = 0;
  long peak_rss_kb = 0;          // largest over the runs [KiB]
  long fit_json_bytes = 0;
};

// Writes F x J x 3 float64 keypoints (J = base.keypoints, the layout's input keypoints) to an
// .npy at path: base's frames forwards, then backwards, then forwards ..., so that the motion
// stays continuous for any length; written a block at a time (a million frames are 400 MB).
void writeTiledKeypoints(const std::string& path, const KeypointSequence& base, int input_keypoints, int frames);

struct SpeedResult {
  int cores = 1;                 // std::thread::hardware_concurrency
  double load_average = 0;       // 1-minute load average when the suite started
  int threads = 1;
  int repeats = 1;
  std::vector<SpeedRow> rows;    // per model and algorithm: the one-thread row, then the threads row
  // Per model and algorithm (one per pair of rows): `threads` one-thread children of the same
  // batch at the same time. seconds[r] = one batch's frames / the children's summed frames/s, so
  // fps is what the machine gives that many independent processes: the ceiling for threads.
  std::vector<SpeedRow> processes;
  SpeedRow short_run, long_run;  // sequence mode, long_frames / 10 and long_frames
  // Each long run against the mean of the short runs just before and after it (runs go short,
  // long, short, ..., short), so that a drift of the machine's speed over the suite cancels.
  std::vector<double> length_ratios;
  double length_ratio = 0;       // median of length_ratios
  // The real keypoints (BenchCommand::real_keypoints) as read and tiled to real_frames, run in
  // the same alternation; empty rows (and real_skipped the reason) when the file is absent.
  SpeedRow real_short, real_long;
  std::string real_skipped;
  std::vector<ValidateRow> validate;
  std::vector<FileRow> files;    // one per command.file_frames, in its order
  // The largest file against the second largest: each of its runs against the mean of the runs
  // of the other on either side of it (bracketedRatios), then the median; 0 with fewer lengths.
  std::vector<double> file_ratios;
  double file_ratio = 0;
  double seconds = 0;            // the whole suite [s]
};

// between[i] / the mean of around[i] and around[i + 1]: each run of one kind against the runs of
// the other kind on either side of it. Throws kinefit::Error unless around has one more run.
// Frames per second that the frames beyond the short run's cost: (long frames - short frames) /
// (long median time - short median time); the fixed costs (start, first frame) drop out.
// 0 when the long run is not slower.
double marginalFps(const SpeedRow& short_run, const SpeedRow& long_run);

std::vector<double> bracketedRatios(const std::vector<double>& around, const std::vector<double>& between);

// The median over repeats r of baseline.seconds[r] / faster.seconds[r]: each run against the one
// of the other row made next to it in time (the rows take turns), not the ratio of medians,
// so that the machine's spells fall on both sides of a ratio. 0 when either row has no runs.
double pairedSpeedup(const SpeedRow& baseline, const SpeedRow& faster);

// Runs the suite by re-executing `executable` (kinefit; "/proc/self/exe" from the command line)
// with `bench --speed-case`. Progress goes to err unless command.quiet. Throws kinefit::Error
// when a child fails.
SpeedResult runSpeedBench(const BenchCommand& command, const std::string& executable, std::ostream& err);

// The suite's Markdown: machine and method notes, the per-mode table, the threads table, the
// length table and the validate table, each with the targets.
std::string speedBenchMarkdown(const BenchCommand& command, const SpeedResult& result);

}  // namespace kinefit::internal
