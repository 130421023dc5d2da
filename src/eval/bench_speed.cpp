#include "eval/bench_speed.hpp"
#include "options/algorithm_options.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <thread>

#include "eval/bench_text.hpp"
#include "util/atomic_file.hpp"
#include "util/child_process.hpp"
#include "physics/contact_fit.hpp"
#include "kinefit/error.hpp"
#include "physics/fit_physics.hpp"
#include "util/npy.hpp"
#include "util/parallel.hpp"
#include "solve/sequence_fit.hpp"
#include "eval/synthetic.hpp"
#include "io/keypoint_input.hpp"
#include "kinefit/option_text.hpp"

namespace kinefit::internal {
namespace fs = std::filesystem;

namespace {

// The two shipped models the suite measures (both with the command's layout).
const char* const kModels[] = {"mjcf/humanoid.xml", "mjcf/kinepose_imvip22.xml"};

}  // namespace

bool parseSpeedAlgorithm(const std::string& name, SequenceFitOptions* options) {
  const std::string suffix = "+contacts";
  const bool contacts = name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
  *options = algorithmOptions(contacts ? name.substr(0, name.size() - suffix.size()) : name);
  return contacts;
}

namespace {

// Batch sizes per algorithm: long enough to time, short enough for the slow modes. The paper's
// 2_M solves every patch with SLSQP over all its frames' variables, so it gets a short input.
void batchSize(const std::string& algorithm, double scale, int* sequences, int* frames) {
  SequenceFitOptions options;
  parseSpeedAlgorithm(algorithm, &options);
  int base = 50;
  *sequences = 4;
  // The fast modes get sixteen sequences each long enough (a second or two per run) that a
  // sequence's fixed costs (the first frame's several starts, the set-up) and the uneven ends of
  // the threads' shares do not decide the threads' speed-up. Sequences of one length still
  // differ in cost, and the last one runs alone at the end of a batch: sixteen make that tail
  // half as long as eight (docs/decisions/2026-12-15-bench-speed-batch-sizes.md).
  switch (options.algorithm) {
    case Algorithm::FastFrames: base = 1000, *sequences = 16; break;
    case Algorithm::FastSequence: base = 500, *sequences = 16; break;
    case Algorithm::Patches: base = 10, *sequences = 2; break;
    default: base = 50; break;
  }
  *frames = std::max(5, static_cast<int>(std::lround(base * scale)));
}

double selfCpuSeconds() {
  struct rusage usage {};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec + 1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

long selfPeakRssKb() {
  struct rusage usage {};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

double loadAverage() {
  double load = std::nan("");
  if (FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &load) != 1) load = std::nan("");
    std::fclose(f);
  }
  return load;
}

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

// "key=value" of a child's output line; throws when absent.
double childValue(const std::string& out, const std::string& key) {
  const size_t at = out.find(key + "=");
  if (at == std::string::npos) throw Error("bench: a speed case printed no " + key + " (output: " + out + ")");
  return std::stod(out.substr(at + key.size() + 1));
}

std::string megabytes(long kb) { return fixedText(kb / 1024.0, 0); }

// An empty row for speed_case's batch on `threads` threads (or processes).
SpeedRow rowFor(const SpeedCase& speed_case, const std::string& model_name, int threads) {
  SpeedRow row;
  row.model_path = speed_case.model;
  row.model_name = model_name;
  row.algorithm = speed_case.algorithm;
  row.sequences = speed_case.sequences;
  row.frames = speed_case.frames;
  row.threads = threads;
  return row;
}

// Median time and the frames/s of one batch at it.
void summarise(SpeedRow* row) {
  row->median_seconds = row->seconds.empty() ? 0 : median(row->seconds);
  row->fps = row->median_seconds > 0 ? row->sequences * static_cast<double>(row->frames) / row->median_seconds : 0;
}

void checkChildStatus(const ChildRun& run, const SpeedCase& speed_case, const std::string& context) {
  if (run.status == 0) return;
  throw Error("bench: speed case " + formatSpeedCase(speed_case) + " failed with status " +
              std::to_string(run.status) + context);
}

// Runs one fit case `repeats` times (a fresh child each time) into row.
SpeedRow measureFit(const std::string& executable, SpeedCase speed_case, int repeats, const std::string& model_name,
                    const std::string& reference_qpos, std::ostream& err, bool quiet) {
  SpeedRow row = rowFor(speed_case, model_name, speed_case.threads);
  for (int r = 0; r < repeats; ++r) {
    const ChildRun run = runChild(executable, {"bench", "--speed-case", formatSpeedCase(speed_case)});
    checkChildStatus(run, speed_case, "");
    row.seconds.push_back(childValue(run.out, "seconds"));
    row.cpu_seconds.push_back(childValue(run.out, "cpu_seconds"));
    row.peak_rss_kb = std::max(row.peak_rss_kb, run.peak_rss_kb);
    row.rss_before_kb = std::max(row.rss_before_kb, static_cast<long>(childValue(run.out, "rss_before_kb")));
    if (!reference_qpos.empty() && !speed_case.qpos_out.empty()) {
      row.identical = row.identical && readBytes(speed_case.qpos_out) == readBytes(reference_qpos);
    }
    if (!quiet) {
      err << "bench speed: " << model_name << " " << speed_case.algorithm << ", " << speed_case.sequences << " x "
          << speed_case.frames << " frames on " << speed_case.threads << " thread(s): "
          << fixedText(row.seconds.back(), 2) << " s\n";
    }
  }
  summarise(&row);
  return row;
}

// The machine's ceiling for `workers` workers: that many one-thread children of the same case
// at once, sharing nothing. Their batches' frames over the time from the first child's start of
// fitting to the last one's end (on the machine's one monotonic clock), so that a child fitting
// alone while its sibling still loads, or after it has finished, does not pass for parallel
// work. One run: seconds = that time / workers, one batch's time at the combined rate. Below
// `workers` times one alone, the cores themselves share something (a core's hyperthreads,
// caches, memory bandwidth), not the code.
SpeedRow measureAtOnce(const std::string& executable, const SpeedCase& speed_case, int workers,
                       const std::string& model_name, std::ostream& err, bool quiet) {
  SpeedRow row = rowFor(speed_case, model_name, workers);
  const std::vector<ChildRun> runs = runChildrenAtOnce(
      executable, std::vector<std::vector<std::string>>(workers, {"bench", "--speed-case", formatSpeedCase(speed_case)}));
  double first_start = std::numeric_limits<double>::infinity(), last_end = -first_start;
  for (const ChildRun& run : runs) {
    checkChildStatus(run, speed_case, " beside " + std::to_string(workers - 1) + " other(s)");
    first_start = std::min(first_start, childValue(run.out, "started"));
    last_end = std::max(last_end, childValue(run.out, "finished"));
    row.peak_rss_kb = std::max(row.peak_rss_kb, run.peak_rss_kb);
  }
  row.seconds.push_back((last_end - first_start) / workers);
  summarise(&row);
  if (!quiet) {
    err << "bench speed: " << model_name << " " << speed_case.algorithm << ", " << workers
        << " one-thread processes at once: " << fixedText(row.fps, 0) << " frames/s in all\n";
  }
  return row;
}

// Adds the runs of more (the same case) to *into, which may still be empty.
void appendRuns(SpeedRow* into, const SpeedRow& more) {
  if (into->seconds.empty()) {
    *into = more;
    return;
  }
  into->seconds.insert(into->seconds.end(), more.seconds.begin(), more.seconds.end());
  into->cpu_seconds.insert(into->cpu_seconds.end(), more.cpu_seconds.begin(), more.cpu_seconds.end());
  into->peak_rss_kb = std::max(into->peak_rss_kb, more.peak_rss_kb);
  into->rss_before_kb = std::max(into->rss_before_kb, more.rss_before_kb);
  into->identical = into->identical && more.identical;
  summarise(into);
}

}  // namespace

std::vector<double> bracketedRatios(const std::vector<double>& around, const std::vector<double>& between) {
  if (around.size() != between.size() + 1) {
    throw Error("bench: " + std::to_string(between.size()) + " long runs need " + std::to_string(between.size() + 1) +
                " short runs around them, got " + std::to_string(around.size()));
  }
  std::vector<double> ratios;
  for (size_t i = 0; i < between.size(); ++i) ratios.push_back(between[i] / (0.5 * (around[i] + around[i + 1])));
  return ratios;
}

double pairedSpeedup(const SpeedRow& baseline, const SpeedRow& faster) {
  const size_t pairs = std::min(baseline.seconds.size(), faster.seconds.size());
  if (pairs == 0) return 0;
  std::vector<double> ratios;
  for (size_t r = 0; r < pairs; ++r) ratios.push_back(baseline.seconds[r] / faster.seconds[r]);
  return median(ratios);
}

double marginalFps(const SpeedRow& short_run, const SpeedRow& long_run) {
  const double extra = long_run.median_seconds - short_run.median_seconds;
  if (!(extra > 0)) return 0;
  return (static_cast<double>(long_run.sequences) * long_run.frames -
          static_cast<double>(short_run.sequences) * short_run.frames) / extra;
}

int palindromeFrame(int i, int frames) {
  const int k = i % (2 * frames);
  return k < frames ? k : 2 * frames - 1 - k;
}

KeypointSequence palindromeTiling(const KeypointSequence& keypoints, int frames) {
  if (keypoints.frames < 1) throw Error("bench: " + keypoints.source + " has no frame to tile");
  KeypointSequence tiled = keypoints;
  tiled.frames = frames;
  const size_t per_frame = static_cast<size_t>(keypoints.keypoints);
  tiled.xyz.assign(static_cast<size_t>(frames) * per_frame * 3, 0.0);
  if (!keypoints.confidence.empty()) tiled.confidence.assign(static_cast<size_t>(frames) * per_frame, 1.0);
  for (int i = 0; i < frames; ++i) {
    const int source = palindromeFrame(i, keypoints.frames);
    std::copy_n(keypoints.xyz.begin() + source * per_frame * 3, per_frame * 3, tiled.xyz.begin() + i * per_frame * 3);
    if (!keypoints.confidence.empty()) {
      std::copy_n(keypoints.confidence.begin() + source * per_frame, per_frame,
                  tiled.confidence.begin() + i * per_frame);
    }
  }
  return tiled;
}

std::string formatSpeedCase(const SpeedCase& c) {
  std::ostringstream s;
  s << "model=" << c.model << ";layout=" << c.layout << ";algorithm=" << c.algorithm << ";sequences=" << c.sequences
    << ";frames=" << c.frames << ";threads=" << c.threads << ";seed=" << c.seed << ";qpos=" << c.qpos_out;
  if (!c.input.empty()) s << ";input=" << c.input << ";up=" << c.up;
  return s.str();
}

SpeedCase parseSpeedCase(const std::string& text) {
  SpeedCase c;
  std::istringstream in(text);
  std::string item;
  while (std::getline(in, item, ';')) {
    const size_t eq = item.find('=');
    if (eq == std::string::npos) throw Error("bench: malformed speed case item '" + item + "'");
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    try {
      if (key == "model") c.model = value;
      else if (key == "layout") c.layout = value;
      else if (key == "algorithm") c.algorithm = value;
      else if (key == "sequences") c.sequences = std::stoi(value);
      else if (key == "frames") c.frames = std::stoi(value);
      else if (key == "threads") c.threads = std::stoi(value);
      else if (key == "seed") c.seed = std::stoull(value);
      else if (key == "qpos") c.qpos_out = value;
      else if (key == "input") c.input = value;
      else if (key == "up") c.up = value;
      else throw Error("bench: unknown speed case key '" + key + "'");
    } catch (const std::logic_error&) {
      throw Error("bench: speed case " + key + "=" + value + " is not a number");
    }
  }
  return c;
}

int runSpeedCase(const SpeedCase& c, std::ostream& out) {
  validateThreadCount("bench", c.threads);
  if (c.sequences < 1 || c.frames < 2) throw Error("bench: a speed case needs sequences >= 1 and frames >= 2");
  SequenceFitOptions options;
  const bool contacts = parseSpeedAlgorithm(c.algorithm, &options);
  options.quiet = true;
  const auto model = loadModelAndLayout(c.model, c.layout);
  std::vector<KeypointSequence> inputs;
  if (!c.input.empty()) {
    KeypointOptions read;
    read.up = parseUpAxis(c.up.empty() ? "z" : c.up);
    const KeypointSequence real = loadKeypoints(*model, c.input, read).keypoints;
    for (int i = 0; i < c.sequences; ++i) inputs.push_back(palindromeTiling(real, c.frames));
  }
  for (int i = 0; c.input.empty() && i < c.sequences; ++i) {
    SyntheticOptions synthetic;
    synthetic.frames = c.frames;
    synthetic.seed = c.seed + i;
    inputs.push_back(synthesizeMotion(*model, synthetic).keypoints);  // the truth is dropped at once
  }
  const long rss_before = selfPeakRssKb();
  std::vector<QposTrajectory> fitted(c.sequences);
  const double cpu_started = selfCpuSeconds();
  const auto started = std::chrono::steady_clock::now();
  parallelFor(c.sequences, c.threads, [&](int i) {
    std::ostringstream log;
    SequenceFit fit = fitSequence(*model, inputs[i], options, log);
    if (contacts) {  // as `kinefit fit --contacts` does it, set-up included
      FitPhysics physics(model);
      placeOnGround(*model, &physics, inputs[i], GroundSpec(), &fit);
      const ContactModel contact_model(model, physics.checks, ContactFitOptions());
      ContactWorkspace contact_ws(contact_model);
      refineContacts(contact_model, contact_ws, inputs[i], &fit.qpos, true, log);
    }
    fitted[i] = std::move(fit.qpos);
  });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const double cpu_seconds = selfCpuSeconds() - cpu_started;
  if (!c.qpos_out.empty()) {
    std::ofstream file(c.qpos_out, std::ios::binary | std::ios::trunc);
    for (const QposTrajectory& q : fitted) {
      file.write(reinterpret_cast<const char*>(q.data()), static_cast<std::streamsize>(q.size() * sizeof(double)));
    }
    if (!file) throw Error(c.qpos_out + ": cannot write the fitted qpos");
  }
  // steady_clock is CLOCK_MONOTONIC, one clock for every process on the machine: children run at
  // once can tell how long their fits overlapped.
  const auto since_boot = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(t.time_since_epoch()).count();
  };
  char line[300];
  std::snprintf(line, sizeof line,
                "seconds=%.6f cpu_seconds=%.6f frames=%ld rss_before_kb=%ld started=%.6f finished=%.6f\n", seconds,
                cpu_seconds, static_cast<long>(c.sequences) * c.frames, rss_before, since_boot(started),
                since_boot(started) + seconds);
  out << line;
  return 0;
}

void writeTiledKeypoints(const std::string& path, const KeypointSequence& base, int input_keypoints, int frames) {
  const size_t j = static_cast<size_t>(input_keypoints);
  FileWriter file(path, path);
  file.write(npyHeader({static_cast<size_t>(frames), j, 3}));
  std::vector<double> block;
  for (int written = 0; written < frames;) {
    const int count = std::min(base.frames, frames - written);
    block.clear();
    for (int i = 0; i < count; ++i) {
      const int f = palindromeFrame(written + i, base.frames);
      for (size_t k = 0; k < j; ++k) {
        for (int axis = 0; axis < 3; ++axis) block.push_back(base.point(f, static_cast<int>(k))[axis]);
      }
    }
    file.write(npyData(block.data(), block.size()));
    written += count;
  }
  file.close();
}

namespace {

// The long-file runs: the smaller lengths --repeats times each, then the largest bracketed by
// the second largest (second, largest, second, ...), --repeats times.
void measureFiles(const BenchCommand& command, const std::string& executable, const fs::path& scratch,
                  SpeedResult* result, std::ostream& err) {
  if (command.file_frames.empty()) return;
  const auto model = loadModelAndLayout(kModels[0], command.layout);
  SyntheticOptions synthetic;
  synthetic.frames = std::min(10000, *std::max_element(command.file_frames.begin(), command.file_frames.end()));
  synthetic.seed = command.seed;
  const KeypointSequence base = synthesizeMotion(*model, synthetic).keypoints;
  for (int frames : command.file_frames) {
    FileRow row;
    row.frames = frames;
    result->files.push_back(row);
  }
  auto runOnce = [&](size_t index) {
    FileRow& row = result->files[index];
    const std::string input = (scratch / ("file_" + std::to_string(row.frames) + ".npy")).string();
    if (!fs::exists(input)) writeTiledKeypoints(input, base, model->layout.input_keypoints, row.frames);
    const std::string out = (scratch / ("file_" + std::to_string(row.frames))).string();
    const ChildRun run = runChild(executable, {"fit", input, "--out", out, "--model", kModels[0], "--layout",
                                               command.layout, "--chunk-frames",
                                               std::to_string(command.file_chunk_frames), "--threads", "1", "--quiet"});
    if (run.status != 0) {
      throw Error("bench: kinefit fit on " + std::to_string(row.frames) + " frames failed with status " +
                  std::to_string(run.status));
    }
    row.seconds.push_back(run.seconds);
    row.peak_rss_kb = std::max(row.peak_rss_kb, run.peak_rss_kb);
    row.fit_json_bytes = static_cast<long>(fs::file_size(fs::path(out) / "fit.json"));
    const nlohmann::json fit = nlohmann::json::parse(readBytes((fs::path(out) / "fit.json").string()));
    row.chunks = fit.contains("chunks") ? fit["chunks"].value("chunks", 1) : 1;
    if (!command.quiet) {
      err << "bench speed: kinefit fit, " << row.frames << " frames: " << fixedText(run.seconds, 2) << " s, "
          << megabytes(run.peak_rss_kb) << " MB\n";
    }
  };
  // By length: the two largest compared, the others measured alone.
  std::vector<size_t> order(result->files.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return result->files[a].frames < result->files[b].frames; });
  const size_t largest = order.back();
  const bool compared = order.size() >= 2;
  const size_t second = compared ? order[order.size() - 2] : largest;
  for (size_t i : order) {
    if (i == largest || (compared && i == second)) continue;
    for (int r = 0; r < command.repeats; ++r) runOnce(i);
  }
  for (int r = 0; r < command.repeats; ++r) {
    if (compared) runOnce(second);
    runOnce(largest);
  }
  if (compared) runOnce(second);
  for (FileRow& row : result->files) row.median_seconds = median(row.seconds);
  if (compared) {
    result->file_ratios = bracketedRatios(result->files[second].seconds, result->files[largest].seconds);
    result->file_ratio = median(result->file_ratios);
  }
}

}  // namespace

SpeedResult runSpeedBench(const BenchCommand& command, const std::string& executable, std::ostream& err) {
  validateBenchCommand(command);
  const auto started = std::chrono::steady_clock::now();
  SpeedResult result;
  result.cores = defaultThreadCount();
  result.load_average = loadAverage();
  result.threads = command.threads;
  result.repeats = command.repeats;
  const std::vector<std::string> algorithms =
      suiteAlgorithms(command, {"frame", "frame+contacts", "sequence", "sequence+contacts", "1b", "2_5"});
  for (const std::string& name : algorithms) {
    SequenceFitOptions options;
    parseSpeedAlgorithm(name, &options);  // before any child runs
  }

  const fs::path scratch = fs::temp_directory_path() / ("kinefit_bench_speed_" + std::to_string(getpid()));
  fs::create_directories(scratch);
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{scratch};

  for (const char* model_path : kModels) {
    const auto model = loadModelAndLayout(model_path, command.layout);
    for (const std::string& algorithm : algorithms) {
      SpeedCase c;
      c.model = model_path;
      c.layout = command.layout;
      c.algorithm = algorithm;
      c.seed = command.seed;
      batchSize(algorithm, command.batch_scale, &c.sequences, &c.frames);
      // One thread, N threads and N one-thread processes take turns, so that a change in the
      // machine's load during the suite hits all alike; the ratios pair the runs of one turn,
      // and every other turn runs backwards so that a steady drift falls on both sides of them.
      // The first run of all writes the reference qpos.
      const std::string reference = (scratch / "qpos_reference.bin").string();
      const std::string check = (scratch / "qpos_check.bin").string();
      SpeedRow one, many, processes;
      for (int r = 0; r < command.repeats; ++r) {
        auto runOne = [&]() {
          c.threads = 1;
          c.qpos_out = r == 0 ? reference : check;
          appendRuns(&one, measureFit(executable, c, 1, model->name, r == 0 ? "" : reference, err, command.quiet));
        };
        auto runMany = [&]() {
          c.threads = command.threads;
          c.qpos_out = check;
          appendRuns(&many, measureFit(executable, c, 1, model->name, reference, err, command.quiet));
        };
        auto runProcesses = [&]() {
          if (command.threads < 2) return;
          c.threads = 1;
          c.qpos_out.clear();  // the children must not write one file
          appendRuns(&processes, measureAtOnce(executable, c, command.threads, model->name, err, command.quiet));
        };
        if (r % 2 == 0) {
          runOne();
          runMany();
          runProcesses();
        } else {
          runProcesses();
          runMany();
          runOne();
        }
      }
      result.rows.push_back(one);
      result.rows.push_back(many);
      result.processes.push_back(processes);
    }
  }

  // Cost of length: the sequence mode on one long sequence of the humanoid (the model the issue's
  // speed targets name), one thread.
  {
    const auto model = loadModelAndLayout(kModels[0], command.layout);
    SpeedCase c;
    c.model = kModels[0];
    c.layout = command.layout;
    c.algorithm = "sequence";
    c.seed = command.seed;
    // Short and long runs alternate, --repeats long ones with a short one on either side of each:
    // this shared machine's speed can change by a third for minutes at a time, and a long run
    // alone in a slow spell against short runs in a fast one (or the other way round) measures
    // noise, not length (docs/decisions/2026-12-15-bench-speed-alternating-runs.md).
    SpeedCase short_case = c, long_case = c;
    short_case.frames = command.long_frames / 10;
    long_case.frames = command.long_frames;
    for (int r = 0; r < command.repeats; ++r) {
      appendRuns(&result.short_run, measureFit(executable, short_case, 1, model->name, "", err, command.quiet));
      appendRuns(&result.long_run, measureFit(executable, long_case, 1, model->name, "", err, command.quiet));
    }
    appendRuns(&result.short_run, measureFit(executable, short_case, 1, model->name, "", err, command.quiet));
    result.length_ratios = bracketedRatios(result.short_run.seconds, result.long_run.seconds);
    result.length_ratio = median(result.length_ratios);

    // The same on real estimator output: the file as it is, then tiled to real_frames.
    if (!fs::exists(command.real_keypoints)) {
      result.real_skipped = command.real_keypoints + " is absent";
    } else {
      SpeedCase real = c;
      real.input = fs::absolute(command.real_keypoints).string();
      real.up = command.real_up;
      KeypointOptions read;
      read.up = parseUpAxis(real.up);
      SpeedCase real_short = real, real_long = real;
      real_short.frames = loadKeypoints(*model, real.input, read).keypoints.frames;
      real_long.frames = command.real_frames;
      for (int r = 0; r < command.repeats; ++r) {
        appendRuns(&result.real_short, measureFit(executable, real_short, 1, model->name, "", err, command.quiet));
        appendRuns(&result.real_long, measureFit(executable, real_long, 1, model->name, "", err, command.quiet));
      }
      appendRuns(&result.real_short, measureFit(executable, real_short, 1, model->name, "", err, command.quiet));
    }
  }

  // `kinefit validate` as a user runs it, on a synthetic trajectory of each model.
  for (const char* model_path : kModels) {
    const auto model = loadModelAndLayout(model_path, command.layout);
    SyntheticOptions synthetic;
    synthetic.frames = command.validate_frames;
    synthetic.seed = command.seed;
    const SyntheticMotion motion = synthesizeMotion(*model, synthetic);
    const std::string qpos_file = (scratch / "validate_qpos.npy").string();
    writeNpy(qpos_file, {static_cast<size_t>(motion.qpos.rows()), static_cast<size_t>(motion.qpos.cols())},
             std::vector<double>(motion.qpos.data(), motion.qpos.data() + motion.qpos.size()));
    // The humanoid is validated in its scene (with the floor), as validate does by default.
    const std::string checked = std::string(model_path) == "mjcf/humanoid.xml" ? "mjcf/scene.xml" : model_path;
    ValidateRow row;
    row.model_path = checked;
    row.frames = command.validate_frames;
    for (int r = 0; r < command.repeats; ++r) {
      const ChildRun run = runChild(executable, {"validate", "--model", checked, "--qpos", qpos_file, "--out",
                                                 (scratch / "validation.json").string(), "--quiet"});
      if (run.status != 0 && run.status != 1) {
        throw Error("bench: kinefit validate on " + checked + " failed with status " + std::to_string(run.status));
      }
      row.seconds.push_back(run.seconds);
      row.peak_rss_kb = std::max(row.peak_rss_kb, run.peak_rss_kb);
    }
    row.median_seconds = median(row.seconds);
    if (!command.quiet) {
      err << "bench speed: validate " << checked << ", " << row.frames << " frames: " << fixedText(row.median_seconds, 3)
          << " s\n";
    }
    result.validate.push_back(row);
  }
  measureFiles(command, executable, scratch, &result, err);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

std::string speedBenchMarkdown(const BenchCommand& command, const SpeedResult& result) {
  std::ostringstream md;
  const int n = result.threads;
  md << "# kinefit speed benchmark\n\n";
  md << "`kinefit bench --suite speed --threads " << n << " --repeats " << result.repeats << " --long-frames "
     << command.long_frames << " --validate-frames " << command.validate_frames << " --seed " << command.seed;
  if (command.batch_scale != 1) md << " --batch-scale " << command.batch_scale;
  md << "`\n\n";
  md << "Machine: " << result.cores << " cores (std::thread::hardware_concurrency); 1-minute load average "
     << fixedText(result.load_average, 2) << " when the suite started (other processes on the machine slow "
     << "every figure, the threaded ones most). All times are wall clock (steady_clock), medians of "
     << result.repeats << " runs unless said otherwise. Every case runs in a fresh child process (kinefit "
     << "re-executed through /proc/self/exe); frames/s = frames fitted / wall time of the fits inside the child "
     << "(model loading and input synthesis excluded); peak RSS = ru_maxrss of the child from wait4 (largest over "
     << "the runs), so it includes the model, the synthetic input and the fit. Inputs: synthesizeMotion sequences "
     << "(seed " << command.seed << " and up), layout " << command.layout << ". Suite time "
     << fixedText(result.seconds, 0) << " s.\n\n";

  md << "## Frames per second per mode, one thread and " << n << " threads\n\n";
  md << "A batch of independent sequences; with " << n << " threads each thread fits whole sequences (its own "
        "Workspace, the Model shared). 2_M gets a short batch: SLSQP over all the variables of a patch makes "
        "it the slowest mode by far. frames/s are medians; the speedup pairs the runs of each turn (next "
        "section), so it need not equal the ratio of the two frames/s.\n\n";
  md << "| model | mode | batch (sequences x frames) | fps, 1 thread | fps, " << n << " threads | speedup | "
        "peak RSS 1 thread [MB] | peak RSS " << n << " threads [MB] |\n";
  md << "|---|---|---|---|---|---|---|---|\n";
  for (size_t i = 0; i + 1 < result.rows.size(); i += 2) {
    const SpeedRow& one = result.rows[i];
    const SpeedRow& many = result.rows[i + 1];
    md << "| " << one.model_name << " | " << one.algorithm << " | " << one.sequences << " x " << one.frames << " | "
       << fixedText(one.fps, 0) << " | " << fixedText(many.fps, 0) << " | " << fixedText(pairedSpeedup(one, many), 2)
       << "x | " << megabytes(one.peak_rss_kb) << " | " << megabytes(many.peak_rss_kb) << " |\n";
  }
  md << "\n";

  md << "## Threads: " << n << " threads vs 1 on the same batch\n\n";
  md << "Target (issue 4): --threads 2 gives at least 1.7x the one-thread throughput on a batch, with bit-identical "
        "qpos. Identical = every run's fitted qpos (all sequences, raw doubles) byte for byte equal to the first "
        "one-thread run's.";
  if (n >= 2) {
    md << " The cases take turns (one thread, " << n << " threads, " << n << " processes, then the other way "
       << "round); a speedup is the median over the turns of the one-thread run's time against the other run's "
          "of the same turn.";
  }
  md << "\n\n";
  md << "Cores obtained = CPU time / wall time of the fits (median): how much of the machine the child actually "
        "got; below the thread count, other processes held the cores and no speedup is possible.\n\n";
  if (n >= 2) {
    md << "Machine ceiling = " << n << " one-thread children of the same batch started at once, sharing nothing: "
       << n << " batches' frames over the time from the first child's start of fitting to the last one's end, "
          "against one alone. When it stays below " << n
       << "x, the cores themselves share something (a physical core's hyperthreads behind the VM's vCPUs, "
          "caches, memory bandwidth); threads / ceiling is then what the threading itself keeps of it.\n\n";
  }
  md << "| model | mode | speedup (" << n << " threads / 1) | >= 1.7x | machine ceiling (" << n
     << " processes / 1) | threads / ceiling | cores obtained, 1 thread | cores obtained, " << n
     << " threads | qpos bytes identical |\n";
  md << "|---|---|---|---|---|---|---|---|---|\n";
  for (size_t i = 0; i + 1 < result.rows.size(); i += 2) {
    const SpeedRow& one = result.rows[i];
    const SpeedRow& many = result.rows[i + 1];
    const double speedup = pairedSpeedup(one, many);
    const double ceiling = i / 2 < result.processes.size() ? pairedSpeedup(one, result.processes[i / 2]) : 0;
    md << "| " << one.model_name << " | " << one.algorithm << " | " << fixedText(speedup, 2) << "x | "
       << (n < 2 ? "n/a (1 thread)" : speedup >= 1.7 ? "yes" : "**no**") << " | "
       << (ceiling > 0 ? fixedText(ceiling, 2) + "x" : "n/a") << " | "
       << (ceiling > 0 ? fixedText(speedup / ceiling, 2) : "n/a") << " | "
       << fixedText(median(one.cpu_seconds) / one.median_seconds, 2) << " | "
       << fixedText(median(many.cpu_seconds) / many.median_seconds, 2) << " | "
       << (one.identical && many.identical ? "yes" : "**no**") << " |\n";
  }
  md << "\n";

  md << "## Length: sequence mode, " << result.short_run.frames << " vs " << result.long_run.frames << " frames\n\n";
  md << "One sequence of " << result.short_run.model_name << " (whatever --model says: the model of the issue's "
        "target), one thread; runs alternate short, long, ..., short ("
     << result.long_run.seconds.size() << " long, " << result.short_run.seconds.size()
     << " short; medians below). The ratio is the median over the long runs of each one's time against the mean of "
        "the two short runs on either side of it, so that a drift of the machine's speed during the suite cancels. "
        "Targets: time ratio <= 12 (linear cost); peak RSS of the long fit < 300 MB.\n\n";
  md << "| frames | fit wall time [s] | frames/s | peak RSS [MB] | RSS before the fit (model + input) [MB] |\n";
  md << "|---|---|---|---|---|\n";
  for (const SpeedRow* row : {&result.short_run, &result.long_run}) {
    md << "| " << row->frames << " | " << fixedText(row->median_seconds, 2) << " | " << fixedText(row->fps, 0) << " | "
       << megabytes(row->peak_rss_kb) << " | " << megabytes(row->rss_before_kb) << " |\n";
  }
  std::string each;
  for (double ratio : result.length_ratios) each += (each.empty() ? "" : ", ") + fixedText(ratio, 2);
  md << "| **ratio** | " << fixedText(result.length_ratio, 2) << " (each long run: " << each << "; target <= 12: "
     << (result.length_ratio <= 12 ? "yes" : "**no**") << ") | | peak " << megabytes(result.long_run.peak_rss_kb)
     << " MB (target < 300: " << (result.long_run.peak_rss_kb < 300 * 1024 ? "yes" : "**no**") << ") | |\n\n";

  md << "## Real keypoints against synthetic: sequence mode, one thread\n\n";
  if (!result.real_skipped.empty()) {
    md << "Not run: " << result.real_skipped << " (`--real-keypoints`).\n\n";
  } else {
    md << "`" << fs::path(command.real_keypoints).filename().string() << "` (up " << command.real_up
       << ") as read, and played forwards then backwards to " << result.real_long.frames
       << " frames, in the same alternation as the synthetic runs above. The marginal rate is what the frames "
          "beyond the short run cost: (long frames - short frames) / (long time - short time), medians; the fixed "
          "costs (process start, the first frame's several starts) drop out.\n\n";
    md << "| input | short: frames, s | long: frames, s | marginal frames/s | long-run frames/s |\n";
    md << "|---|---|---|---|---|\n";
    auto row = [&](const std::string& name, const SpeedRow& a, const SpeedRow& b) {
      md << "| " << name << " | " << a.frames << ", " << fixedText(a.median_seconds, 2) << " | " << b.frames << ", "
         << fixedText(b.median_seconds, 2) << " | " << fixedText(marginalFps(a, b), 0) << " | " << fixedText(b.fps, 0)
         << " |\n";
    };
    row("synthetic (" + result.short_run.model_name + ")", result.short_run, result.long_run);
    row("real (" + fs::path(command.real_keypoints).filename().string() + ")", result.real_short, result.real_long);
    md << "\n";
  }

  if (!result.files.empty()) {
    int longest = 0;
    for (const FileRow& row : result.files) longest = std::max(longest, row.frames);
    md << "## Long file: `kinefit fit FILE` with checks, " << longest << " frames and fewer\n\n";
    md << "The whole command as a user runs it (process start, model load, reading the .npy, the default "
          "sequence fit, the floor, every physical check, writing qpos.csv, qpos.npy, frames.csv and fit.json) on a "
          "synthetic file: a motion of at most 10,000 frames tiled forwards and backwards. Past --chunk-frames "
       << command.file_chunk_frames << " the file is read, fitted, checked and written a chunk at a time (README "
          "\"Long sequences\"). The largest length runs between runs of the second largest (second, largest, "
          "second, ...); the ratio is each of its runs against the mean of the two on either side, median over "
          "the runs. Targets: peak RSS < 300 MB at every length, time ratio <= 11 for 10x the frames, fit.json "
          "the same size at every length.\n\n";
    md << "| frames | chunks | wall time [s] | frames/s | peak RSS [MB] | < 300 MB | fit.json [bytes] |\n";
    md << "|---|---|---|---|---|---|---|\n";
    for (const FileRow& row : result.files) {
      md << "| " << row.frames << " | " << row.chunks << " | " << fixedText(row.median_seconds, 2) << " | "
         << fixedText(row.frames / row.median_seconds, 0) << " | " << megabytes(row.peak_rss_kb) << " | "
         << (row.peak_rss_kb < 300 * 1024 ? "yes" : "**no**") << " | " << row.fit_json_bytes << " |\n";
    }
    if (!result.file_ratios.empty()) {
      std::string each;
      for (double ratio : result.file_ratios) each += (each.empty() ? "" : ", ") + fixedText(ratio, 2);
      const auto sorted = [&] {
        std::vector<int> frames;
        for (const FileRow& row : result.files) frames.push_back(row.frames);
        std::sort(frames.begin(), frames.end());
        return frames;
      }();
      const double scale = static_cast<double>(sorted.back()) / sorted[sorted.size() - 2];
      md << "| **ratio** " << sorted.back() << " / " << sorted[sorted.size() - 2] << " | | "
         << fixedText(result.file_ratio, 2) << " (each run: " << each << "; target <= " << fixedText(1.1 * scale, 1)
         << ": " << (result.file_ratio <= 1.1 * scale ? "yes" : "**no**") << ") | | | | |\n";
    }
    md << "\n";
  }

  md << "## kinefit validate on " << command.validate_frames << " frames\n\n";
  md << "The whole command as a user runs it (process start, model load, reading qpos.npy, every physical check, "
        "writing validation.json). Target: < 1 s.\n\n";
  md << "| model | frames | wall time [s] | < 1 s | peak RSS [MB] |\n|---|---|---|---|---|\n";
  for (const ValidateRow& row : result.validate) {
    md << "| " << row.model_path << " | " << row.frames << " | " << fixedText(row.median_seconds, 3) << " | "
       << (row.median_seconds < 1 ? "yes" : "**no**") << " | " << megabytes(row.peak_rss_kb) << " |\n";
  }
  md << "\n";
  return md.str();
}

}  // namespace kinefit::internal
