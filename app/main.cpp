// app/: the kinefit command line, a shell over the library. Includes only the public headers
// include/kinefit/ and its own files, never src/.
//
// kinefit command line: parses arguments into the commands' option structs and runs them
// (fit_command.hpp, validate_command.hpp, kinefit/evaluation.hpp).
#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdint>
#include <iostream>

#include "fit_batch.hpp"
#include "fit_command.hpp"
#include "kinefit/interrupt.hpp"
#include "kinefit/kinefit.hpp"
#include "shards.hpp"
#include "summary_command.hpp"
#include "render_command.hpp"
#include "report_command.hpp"
#include "validate_command.hpp"

namespace {

void onStopSignal(int signal) { kinefit::requestStop(signal); }

// SIGINT (Ctrl-C) and SIGTERM (kill, a scheduler's time limit) ask a fit to stop at its next
// frame, so that it can remove its temporary files and say what it finished.
void stopOnSignals() {
  struct sigaction action = {};
  action.sa_handler = onStopSignal;
  action.sa_flags = SA_RESTART;  // reads and writes carry on; the fit stops at its next frame
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"kinefit: fit 3D keypoint sequences to MJCF humanoids (KinePose-style temporal IK on MuJoCo)"};
  app.set_version_flag("--version", kinefit::version());
  app.require_subcommand(1);

  kinefit::cli::FitCommand fit;
  CLI::App* fit_app = app.add_subcommand("fit", "Fit a keypoint sequence and write qpos.csv, qpos.npy, fit.json");
  std::vector<std::string> fit_inputs;
  int fit_threads = kinefit::defaultThreadCount();
  std::string fit_list, fit_shard;
  kinefit::cli::BatchOptions fit_batch;
  fit_app->add_option("keypoints", fit_inputs,
                      "Keypoint file(s): .txt (F*J rows of x y z), .npy (F x J x 3|4), .csv, .trc; with several, "
                      "each is fitted into OUT/<file stem>/");
  fit_app->add_option("--inputs", fit_list,
                      "A file listing keypoint files, one per line (# comments); each is fitted into OUT/<file stem>/");
  fit_app->add_option("--shard", fit_shard,
                      "With --inputs: fit only shard I/N of the list (input k belongs to shard k mod N, 0-based), or "
                      "'slurm' for this task's share of a Slurm job array");
  fit_app->add_flag("--resume", fit_batch.resume,
                    "Skip inputs whose folder already holds complete outputs for the same input and options "
                    "(fit.json \"request\"); fit the rest");
  fit_app->add_option("--threads", fit_threads, "Threads for several inputs (one fit per thread; results do not "
                      "depend on it)")->capture_default_str();
  fit_app->add_option("--out", fit.out, "Output folder")->required();
  fit_app->add_option("--model", fit.model, "MJCF model")->capture_default_str();
  fit_app->add_option("--layout", fit.layout,
                      "Keypoint layout name (models/NAME.xml), XML path, or auto (chosen from a TRC's or CSV's names)")
      ->capture_default_str();
  fit_app->add_option("--format", fit.format, "Input format: auto, txt, npy, csv, trc")->capture_default_str();
  fit_app->add_option("--up", fit.up, "The input's up axis: x, y, z, -x, -y, -z (MotionBERT camera output: -y)")
      ->capture_default_str();
  fit_app->add_option("--units", fit.units, "Input units: m, cm, mm, auto")->capture_default_str();
  fit_app->add_option("--fps", fit.fps, "Frames per second of the input (default: the file's rate, else 30)");
  fit_app->add_option("--min-confidence", fit.min_confidence, "Keypoints with a lower confidence are missing")
      ->capture_default_str();
  fit_app->add_option("--frames", fit.frames, "Fit frames A:B only (0-based, B excluded; A: and :B work)");
  fit_app->add_option("--init", fit.init, "Initial pose: qpos.csv/.npy row, keyframe XML (file.xml#name) or keyframe name");
  fit_app->add_option("--scale", fit.scale, "Subject scaling: none, auto (from the keypoints), FACTOR, or body=f,...")
      ->capture_default_str();
  fit_app->add_option("--smooth-window", fit.smooth_window, "Savitzky-Golay window of the output (odd; 0 = off)")
      ->capture_default_str();
  fit_app->add_option("--smooth-order", fit.smooth_order, "Savitzky-Golay polynomial order")->capture_default_str();
  fit_app->add_option("--jitter-cap", fit.jitter_cap,
                      "sequence: refit with the weakest stronger acceleration prior under which the sites accelerate at most this many times as much as the keypoints (validate's jitter ratio; 1: no added jitter; 0 = off; auto: 1 where the keypoints' bone lengths spread well beyond their noise, as a monocular lifter's and low-passed markers' do)")
      ->capture_default_str();
  fit_app->add_option("--export", fit.exports, "Extra outputs: mot, poses, velocities, all (comma separated)");
  fit_app->add_option("--keyframe", fit.keyframe, "Also write keyframe_K.xml of frame K (for --init)");
  fit_app->add_option("--algorithm", fit.algorithm,
                      "sequence (kinefit's Levenberg-Marquardt solver with windowed temporal refinement, looking ahead and back), frame (the same solver frame by frame), or the paper's 1b (each frame from the previous one), 1a (each from the initial pose), 2_M (patches of M frames) on NLopt SLSQP")
      ->capture_default_str();
  fit_app->add_option("--lambda", fit.lambda,
                      "Temporal weight of 2_M (paper: 0.7 slow, 0.5 medium, 0.3 fast motion)")
      ->capture_default_str();
  fit_app->add_option("--neutral-weight", fit.neutral_weight, "Pull of unseen joints towards the rest pose")
      ->capture_default_str();
  fit_app->add_option("--max-evaluations", fit.max_evaluations, "Objective evaluations per frame at most")
      ->capture_default_str();
  fit_app->add_option("--ground", fit.ground,
                      "Floor: auto (estimated from the feet; applied when reliable), none, or HEIGHT, the floor's z "
                      "in the input's frame after --up/--units [m]; moved to the model's floor (z = 0)")
      ->capture_default_str();
  fit_app->add_flag_function("--no-checks", [&fit](std::int64_t) { fit.checks = false; },
                    "Skip the physical checks (fit.json \"physics\" is null)");
  fit_app->add_flag("--contacts", fit.contacts,
                    "Refine every frame so that no body sinks into the floor or into another body and planted "
                    "feet do not slide (floor, self-penetration and stance terms; any --algorithm)");
  fit_app->add_option("--contact-terms", fit.contact_terms, "The terms --contacts uses: comma list of floor, self, stance")
      ->capture_default_str();
  fit_app->add_option("--contact-sweeps", fit.contact_sweeps,
                      "--contacts: sweeps between both neighbours after the forward pass, at most (0: the forward "
                      "pass alone, cheaper and rougher)")
      ->capture_default_str();
  fit_app->add_flag("--keep-spikes", fit.keep_spikes,
                    "frame and sequence: fit keypoints that leap off their track for one frame instead of "
                    "dropping them (fit.json \"spikes\" lists what was dropped)");
  fit_app->add_option("--chunk-frames", fit.chunk_frames,
                      "A longer sequence is read, fitted, checked and written this many frames at a time, so that "
                      "memory does not grow with its length (0: fit every sequence whole)")
      ->capture_default_str();
  fit_app->add_flag("--report", fit.report,
                    "Also write OUT/report.html (summary, checks, plots and rendered frames; kinefit report)");
  fit_app->add_flag("--quiet", fit.quiet, "No progress on stderr, no check table (only its verdict line)");

  kinefit::cli::SummaryCommand summary;
  CLI::App* summary_app =
      app.add_subcommand("summary", "Gather the per-input results of a batch (DIR/<stem>/fit.json) into one CSV");
  summary_app->add_option("dir", summary.dir, "The --out folder of the fits")->required();
  summary_app->add_option("--inputs", summary.inputs, "The --inputs list: one row per listed input, missing ones too");
  summary_app->add_option("--out", summary.out, "The CSV to write (default DIR/summary.csv)");

  std::string inspect_model = "mjcf/humanoid.xml", inspect_layout;
  CLI::App* inspect_app = app.add_subcommand("inspect", "Show a model's bodies, joints, sites and a layout check");
  inspect_app->add_option("model", inspect_model, "MJCF model")->capture_default_str();
  inspect_app->add_option("--layout", inspect_layout, "Keypoint layout to check against the model");

  kinefit::SynthCommand synth;
  CLI::App* synth_app = app.add_subcommand("synth", "Generate a synthetic keypoint sequence with hidden ground truth");
  synth_app->add_option("--out", synth.out, "Output folder")->required();
  synth_app->add_option("--model", synth.model, "MJCF model")->capture_default_str();
  synth_app->add_option("--layout", synth.layout, "Keypoint layout")->capture_default_str();
  synth_app->add_option("--format", synth.format, "Keypoint file format: csv, npy, txt")->capture_default_str();
  synth_app->add_option("--frames", synth.frames, "Number of frames")->capture_default_str();
  synth_app->add_option("--fps", synth.fps, "Frames per second")->capture_default_str();
  synth_app->add_option("--seed", synth.seed, "Random seed")->capture_default_str();
  synth_app->add_option("--max-step", synth.max_step_deg, "Largest joint change per frame [deg]")->capture_default_str();
  synth_app->add_option("--stance", synth.stance,
                        "A foot body (foot_r, foot_l) planted flat and still on the floor: a one-leg stance");
  synth_app->add_option("--noise", synth.noise, "Gaussian noise on every keypoint coordinate [m] (deviation)")
      ->capture_default_str();
  synth_app->add_option("--lowpass", synth.lowpass_hz,
                        "Then a zero-phase Butterworth low-pass (order 4) at this cutoff [Hz], as Pose2Sim filters")
      ->capture_default_str();
  synth_app->add_flag("--quiet", synth.quiet, "No progress on stderr");
  std::string protocol;
  synth_app->add_option("--protocol", protocol,
                        "Generate a whole evaluation protocol instead: kinepose (24 sequences + boundary cases)");
  int protocol_opening_frames = 3;
  synth_app->add_option("--opening-frames", protocol_opening_frames,
                        "--protocol: extended frames opening each extended-and-bent sequence, of 30 (paper: 3; 1-11)")
      ->capture_default_str();

  kinefit::ScoreCommand score;
  CLI::App* score_app = app.add_subcommand("score", "Score a fitted qpos trajectory against a ground truth (MPJAS, PA-MPJPE)");
  score_app->add_option("--model", score.model, "MJCF model of both trajectories")->capture_default_str();
  score_app->add_option("--layout", score.layout, "Keypoint layout (for --keypoints)")->capture_default_str();
  score_app->add_option("--qpos", score.qpos, "Fitted qpos.csv or .npy")->required();
  score_app->add_option("--truth", score.truth, "Ground-truth qpos (.csv or .npy)");
  score_app->add_option("--truth-rotations", score.truth_rotations, "Ground-truth body rotations .npy (F x nbody-1 x 3 x 3)");
  score_app->add_option("--keypoints", score.keypoints, "Keypoints, to add MPJPE after similarity alignment");
  score_app->add_option("--joints", score.joints, "rotating, all, or a comma list of bodies")->capture_default_str();
  score_app->add_option("--frames", score.frames, "Score frames A:B only");
  score_app->add_option("--json", score.json_out, "Also write the score as JSON");
  score_app->add_option("--plot", score.plot_out, "Also write per-joint MPJAS bars as SVG (the paper's Figure 6)");

  kinefit::CompareCommand compare;
  CLI::App* compare_app = app.add_subcommand(
      "compare",
      "Compare a fit's joint-angle curves with a reference's (OpenSim IK .mot, or a qpos): r and offset-free SD per "
      "joint (exit 0 all pass, 1 a joint fails, 2 bad input)");
  compare_app->add_option("--model", compare.model, "MJCF model of the fit")->capture_default_str();
  compare_app->add_option("--qpos", compare.qpos, "The fit: qpos.csv or .npy")->required();
  compare_app->add_option("--reference", compare.reference,
                          "OpenSim storage (.mot, .sto), or a qpos (.csv, .npy) of the same model")->required();
  compare_app->add_option("--map", compare.map,
                          "For a .mot: 'reference,joint[,sign]' lines (shipped: models/opensim_coordinates.csv); "
                          "default: columns named as the model's joints");
  compare_app->add_option("--joints", compare.joints, "Comma list of the model's joints (default: every one matched)");
  compare_app->add_option("--frames", compare.frames, "Compare frames A:B only");
  compare_app->add_option("--min-r", compare.min_correlation, "A joint passes with r at least this")->capture_default_str();
  compare_app->add_option("--max-sd", compare.max_sd_deg, "... and an offset-free SD at most this [deg]")->capture_default_str();
  compare_app->add_option("--json", compare.json_out, "Also write the comparison as JSON");
  compare_app->add_flag("--quiet", compare.quiet, "No notes on stderr");

  kinefit::cli::ValidateCommand validate;
  CLI::App* validate_app = app.add_subcommand(
      "validate", "Headless physical checks of a qpos trajectory (exit 0 all pass, 1 a check fails, 2 bad input)");
  validate_app->add_option("--model", validate.model, "MJCF model or scene")->capture_default_str();
  validate_app->add_option("--qpos", validate.qpos, "qpos.csv or qpos.npy (frames x nq)")->required();
  validate_app->add_option("--keypoints", validate.keypoints, "Keypoints to add the link-direction check");
  validate_app->add_option("--layout", validate.layout, "Keypoint layout (or auto, as for fit)")->capture_default_str();
  validate_app->add_option("--format", validate.format, "Keypoint format")->capture_default_str();
  validate_app->add_option("--up", validate.up, "The keypoints' up axis")->capture_default_str();
  validate_app->add_option("--out", validate.out, "Folder (or .json file) for validation.json");
  validate_app->add_option("--ground", validate.ground, "auto (the model's floor, else z = 0), none, or a height [m]")
      ->capture_default_str();
  validate_app->add_option("--fps", validate.fps, "Frames per second")->capture_default_str();
  validate_app->add_option("--foot-contact-tolerance", validate.foot_contact_tolerance, "[m]")->capture_default_str();
  auto& t = validate.thresholds;
  validate_app->add_option("--max-floor-penetration", t.max_floor_penetration, "[m]")->capture_default_str();
  validate_app->add_option("--max-self-penetration", t.max_self_penetration, "[m]")->capture_default_str();
  validate_app->add_option("--max-float", t.max_mean_float, "Mean height of the lowest geom [m]")->capture_default_str();
  validate_app->add_option("--skating-speed", t.skating_speed, "A planted foot faster than this skates [m/s]")
      ->capture_default_str();
  validate_app->add_option("--max-skating-ratio", t.max_skating_ratio, "Share of frame pairs with skating")
      ->capture_default_str();
  validate_app->add_option("--max-jitter", t.max_mean_jitter, "Mean site acceleration without --keypoints [m/s^2]")
      ->capture_default_str();
  validate_app->add_option("--max-jitter-ratio", t.max_jitter_ratio,
                           "With --keypoints: the mapped sites' mean acceleration over the keypoints' own")
      ->capture_default_str();
  validate_app->add_option("--jitter-floor", t.jitter_floor,
                           "With --keypoints: the keypoints' own mean acceleration counts as at least this [m/s^2]")
      ->capture_default_str();
  validate_app->add_option("--joint-range-tolerance", t.joint_range_tolerance, "[rad]")->capture_default_str();
  validate_app->add_option("--max-link-angle", t.max_mean_link_angle, "Mean link-direction error [rad]")
      ->capture_default_str();
  validate_app->add_flag("--quiet", validate.quiet, "Only the verdict line");

  kinefit::cli::RenderCommand render;
  CLI::App* render_app = app.add_subcommand(
      "render", "Draw a qpos trajectory offscreen (MuJoCo on the CPU): an .mp4, one .png (--frame) or a folder of .png");
  render_app->add_option("--model", render.model, "MJCF model or scene")->capture_default_str();
  render_app->add_option("--qpos", render.qpos, "qpos.csv or qpos.npy (frames x nq)")->required();
  render_app->add_option("--keypoints", render.keypoints, "Keypoints to draw (spheres and link lines), same frames as the qpos");
  render_app->add_option("--layout", render.layout, "Keypoint layout")->capture_default_str();
  render_app->add_option("--format", render.format, "Keypoint format")->capture_default_str();
  render_app->add_option("--up", render.up, "The keypoints' up axis")->capture_default_str();
  render_app->add_option("--units", render.units, "The keypoints' units: m, cm, mm, auto")->capture_default_str();
  render_app->add_option("--frames", render.frames, "Frames A:B of the qpos (an .mp4 or a folder)");
  render_app->add_option("--frame", render.frame, "The frame of a .png (0-based; negative counts from the end)")
      ->capture_default_str();
  render_app->add_option("--size", render.size, "WIDTHxHEIGHT in pixels")->capture_default_str();
  render_app->add_option("--camera", render.camera, "track (follows the root), fixed, or a <camera> name of the model")
      ->capture_default_str();
  render_app->add_option("--fps", render.fps, "Frame rate of the video (default: qpos.csv's time column, else 30)");
  render_app->add_option("--out", render.out, "OUT.mp4, OUT.png or a folder of frame_NNNNN.png")->required();
  render_app->add_flag("--quiet", render.quiet, "No progress on stderr");

  kinefit::cli::ReportCommand report;
  CLI::App* report_app = app.add_subcommand(
      "report", "Write FIT_DIR/report.html: summary, checks, plots, rendered frames (and the video), all inline");
  report_app->add_option("fit_dir", report.fit_dir, "A kinefit fit --out folder")->required();
  report_app->add_option("--out", report.out, "The page to write (default FIT_DIR/report.html)");
  report_app->add_flag("--video", report.video, "Render FIT_DIR/render.mp4 (640x480) first and inline it");
  report_app->add_flag("--no-frames", report.no_frames, "No contact sheet of rendered frames (needs no OpenGL)");
  report_app->add_flag("--quiet", report.quiet, "No progress on stderr");

  kinefit::BenchCommand bench;
  CLI::App* bench_app =
      app.add_subcommand("bench", "Benchmarks: the paper's protocol and tables, speed, robustness, IK agreement (Markdown)");
  bench_app->add_option("--suite", bench.suite,
                        "Benchmark suite: protocol (the paper's tables), speed (frames/s, threads, memory), "
                        "robustness (noise, missing keypoints, bone lengths), render (frames/s to .mp4), agreement "
                        "(joint-angle curves against a known truth, r and offset-free SD), all, or a comma list")
      ->capture_default_str();
  bench_app->add_option("--protocol", bench.protocol, "Protocol: kinepose (24 sequences + 6 boundary cases)")
      ->capture_default_str();
  bench_app->add_option("--model", bench.model, "MJCF model")->capture_default_str();
  bench_app->add_option("--layout", bench.layout, "Keypoint layout")->capture_default_str();
  bench_app->add_option("--algorithms", bench.algorithms, "Comma list: 1a, 1b, 2_M, frame, sequence")
      ->delimiter(',')
      ->capture_default_str();
  bench_app->add_option("--seed", bench.seed, "Protocol seed")->capture_default_str();
  bench_app->add_option("--sequences-per-speed", bench.sequences_per_speed,
                        "Bent / extended-and-bent pairs per speed (paper: 4)")
      ->capture_default_str();
  bench_app->add_option("--opening-frames", bench.opening_frames,
                        "protocol, robustness: extended frames opening each extended-and-bent sequence, of 30 "
                        "(paper: 3; 1-11)")
      ->capture_default_str();
  bench_app->add_option("--lambda", bench.lambda,
                        "Temporal weight of 2_M (default: the paper's 0.7, 0.5, 0.3 at speeds a, b, c)");
  bench_app->add_option("--threads", bench.threads, "Threads: speed's batch runs, robustness's fits at once")
      ->capture_default_str();
  bench_app->add_option("--repeats", bench.repeats, "speed: runs per case (medians reported)")->capture_default_str();
  bench_app->add_option("--long-frames", bench.long_frames, "speed: frames of the long sequence-mode run (short: 1/10)")
      ->capture_default_str();
  bench_app->add_option("--file-frames", bench.file_frames,
                        "speed: lengths of the long-file runs (kinefit fit FILE, checks included), comma list")
      ->delimiter(',')
      ->capture_default_str();
  bench_app->add_option("--file-chunk-frames", bench.file_chunk_frames, "speed: the long-file runs' --chunk-frames")
      ->capture_default_str();
  bench_app->add_option("--validate-frames", bench.validate_frames, "speed: frames for kinefit validate")
      ->capture_default_str();
  bench_app->add_option("--real-keypoints", bench.real_keypoints,
                        "speed: real keypoints timed against the synthetic long run (skipped when absent)")
      ->capture_default_str();
  bench_app->add_option("--real-up", bench.real_up, "speed: the real keypoints' up axis")->capture_default_str();
  bench_app->add_option("--real-frames", bench.real_frames,
                        "speed: the real keypoints played forwards then backwards to this many frames")
      ->capture_default_str();
  bench_app->add_option("--batch-scale", bench.batch_scale, "speed: multiplies the batches' frame counts")
      ->capture_default_str();
  std::string speed_case;  // internal: the speed suite re-runs kinefit with one case to measure it alone
  bench_app->add_option("--speed-case", speed_case)->group("");
  bench_app->add_option("--out", bench.out, "Also write the Markdown to this file");
  bench_app->add_option("--sequences-csv", bench.sequences_csv,
                        "robustness: also write every fit's MPJAS (mode, corruption, sequence) to this CSV");
  bench_app->add_flag("--quiet", bench.quiet, "No progress on stderr");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (*fit_app) {
      if (!fit_list.empty()) {
        if (!fit_inputs.empty()) throw kinefit::Error("fit: give keypoint files or --inputs LIST, not both");
        fit_inputs = kinefit::cli::readInputList(fit_list);
        fit_batch.folder_per_input = true;
        if (!fit_shard.empty()) fit_inputs = kinefit::cli::shardInputs(fit_inputs, kinefit::cli::parseShard(fit_shard));
      } else if (!fit_shard.empty()) {
        throw kinefit::Error("fit: --shard needs --inputs LIST (the whole list, which every shard reads)");
      }
      if (fit_inputs.empty() && fit_list.empty()) throw kinefit::Error("fit: no keypoint file given (KEYPOINTS... or --inputs LIST)");
      if (fit_inputs.empty()) {
        std::cout << "fit: shard " << fit_shard << " of " << fit_list << " holds no input\n";
        return 0;
      }
      fit_batch.threads = fit_threads;
      stopOnSignals();
      return kinefit::cli::runFitBatch(fit, fit_inputs, fit_batch, std::cout, std::cerr);
    }
    if (*summary_app) return kinefit::cli::runSummary(summary, std::cout, std::cerr);
    if (*inspect_app) {
      std::cout << kinefit::describeModel(inspect_model, inspect_layout);
      return 0;
    }
    if (*synth_app && !protocol.empty()) {
      if (protocol != "kinepose") throw kinefit::Error("unknown --protocol '" + protocol + "'; expected kinepose");
      kinefit::ProtocolSynthCommand command;
      command.out = synth.out;
      command.format = synth.format;
      command.seed = synth.seed;
      command.opening_frames = protocol_opening_frames;
      command.quiet = synth.quiet;
      if (synth_app->count("--model")) command.model = synth.model;
      if (synth_app->count("--layout")) command.layout = synth.layout;
      return kinefit::runProtocolSynth(command, std::cout, std::cerr);
    }
    if (*synth_app && synth_app->count("--opening-frames")) {
      throw kinefit::Error("synth: --opening-frames shapes a protocol; give it with --protocol kinepose");
    }
    if (*synth_app) return kinefit::runSynth(synth, std::cout, std::cerr);
    if (*score_app) return kinefit::runScore(score, std::cout, std::cerr);
    if (*compare_app) return kinefit::runCompare(compare, std::cout, std::cerr);
    if (*bench_app && !speed_case.empty()) return kinefit::runBenchSpeedCase(speed_case, std::cout);
    if (*bench_app) {
      bench.algorithms_given = bench_app->count("--algorithms") > 0;
      return kinefit::runBench(bench, std::cout, std::cerr);
    }
    if (*report_app) return kinefit::cli::runReport(report, std::cout, std::cerr);
    if (*render_app) return kinefit::cli::runRender(render, std::cout, std::cerr);
    if (*validate_app) return kinefit::cli::runValidate(validate, std::cout, std::cerr);
  } catch (const kinefit::Error& e) {
    std::cerr << "kinefit: error: " << e.what() << "\n";
    return 2;
  } catch (const kinefit::Interrupted& e) {
    // 128 + the signal, as a shell reports a process the signal ended: 130 SIGINT, 143 SIGTERM.
    std::cerr << "kinefit: interrupted by " << kinefit::signalName(e.signal()) << ": " << e.what() << "\n";
    return 128 + e.signal();
  } catch (const std::exception& e) {
    std::cerr << "kinefit: internal error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
