#include "fit_command.hpp"

#include <cstdio>
#include <filesystem>
#include <string>

#include "check_table.hpp"
#include "fit_request.hpp"
#include "kinefit/fit_file.hpp"
#include "kinefit/kinefit.hpp"
#include "kinefit/report.hpp"

namespace kinefit::cli {
namespace fs = std::filesystem;
namespace {

// A parser's error with the command's name in front, as the fit's other option errors have it.
template <typename Parse>
auto parsedForFit(Parse parse) {
  try {
    return parse();
  } catch (const Error& e) {
    throw Error(std::string("fit: ") + e.what());
  }
}

void printSpikes(const FitResult& result, std::ostream& err) {
  const std::vector<std::string> names = result.model.keypointNames();
  err << "dropped " << result.spikes.size() << " single-frame spike(s) of keypoint tracks (--keep-spikes fits them):";
  for (size_t i = 0; i < result.spikes.size() && i < 5; ++i) {
    const Spike& spike = result.spikes[i];
    char line[160];
    // Frames count from 0 in the fitted range, as everywhere else in the output.
    std::snprintf(line, sizeof line, "%s frame %d %s %.3f m off its track", i ? ";" : "", spike.frame,
                  names[spike.keypoint].c_str(), spike.distance);
    err << line;
  }
  err << (result.spikes.size() > 5 ? "; ... (fit.json \"spikes\")\n" : "\n");
}

}  // namespace

std::string layoutFor(const std::string& keypoints, const std::string& model, const std::string& layout,
                      KeypointFormat format, bool quiet, std::ostream& err) {
  if (layout != "auto") return layout;
  const LayoutChoice choice = chooseLayout(keypoints, model, format);
  if (!quiet) err << "layout auto: " << choice.reason << "\n";
  return choice.layout;
}

void printDerived(const std::string& source, const std::vector<std::string>& derived, std::ostream& err) {
  for (const std::string& text : derived) {
    const std::string name = text.substr(0, text.find(' '));
    err << "keypoints: " << source << " has no " << name << "; derived it as " << text << "\n";
  }
}

void printDerived(const KeypointSequence& keypoints, std::ostream& err) {
  printDerived(keypoints.source, keypoints.derived, err);
}

int runFit(const FitCommand& command, std::ostream& out, std::ostream& err) {
  // Every option is checked before any work, so that a typo costs no fitting time.
  if (command.out.empty()) throw Error("fit: --out DIR is required");
  if (command.fps < 0) throw Error("fit: --fps must be positive");
  if (!(command.lambda >= 0)) throw Error("fit: --lambda must be zero or positive");
  if (command.chunk_frames != 0 && command.chunk_frames < 1000) {
    throw Error("fit: --chunk-frames must be 0 (fit whole) or at least 1000, got " + std::to_string(command.chunk_frames));
  }
  FitOptions options;
  parseAlgorithm(command.algorithm, &options);
  const ExportOptions exports = parsedForFit([&] { return parseExports(command.exports, command.keyframe); });
  if (command.keyframe < -1) throw Error("fit: --keyframe must be a frame number (0-based), got " + std::to_string(command.keyframe));
  if (command.smooth_window != 0 && (command.smooth_window < 3 || command.smooth_window % 2 == 0 ||
                                     command.smooth_order < 0 || command.smooth_order >= command.smooth_window)) {
    throw Error("fit: --smooth-window must be odd, at least 3 and larger than --smooth-order");
  }
  options.scale = parseScale(command.scale);
  options.ground = parsedForFit([&] { return parseGround(command.ground); });
  options.contact_terms = parsedForFit([&] { return parseContactTerms(command.contact_terms); });
  KeypointOptions input_options;
  input_options.format = parseKeypointFormat(command.format);
  input_options.up = parseUpAxis(command.up);
  input_options.metres_per_unit = parseUnits(command.units);
  input_options.fps = command.fps;
  input_options.min_confidence = command.min_confidence;
  input_options.frames = parseFrameRange(command.frames);
  const std::string layout = layoutFor(command.keypoints, command.model, command.layout, input_options.format,
                                       command.quiet, err);
  const Model model = Model::load(command.model, layout);
  const nlohmann::json request = fitRequest(command);
  if (!command.init.empty()) options.initial_qpos = readInitialPose(model, command.init);
  options.lambda = command.lambda;
  options.smooth_window = command.smooth_window;
  options.smooth_order = command.smooth_order;
  options.jitter_cap = parsedForFit([&] { return parseJitterCap(command.jitter_cap); });
  options.checks = command.checks;
  options.contacts = command.contacts;
  options.contact_sweeps = command.contact_sweeps;
  options.neutral_weight = command.neutral_weight;
  options.max_evaluations = command.max_evaluations;
  options.keep_spikes = command.keep_spikes;
  // fit.json records the flags as they were typed (fitFile adds the units it used).
  options.record = {{"keypoints", command.keypoints}, {"out", command.out},       {"model", command.model},
                    {"layout", command.layout},       {"layout_used", layout},
                    {"format", command.format},       {"up", command.up},
                    {"units", command.units},         {"min_confidence", command.min_confidence},
                    {"frames", command.frames},       {"init", command.init},     {"scale", command.scale},
                    {"exports", command.exports},     {"keyframe", command.keyframe}, {"ground", command.ground}};
  FileFitOptions file_options;
  file_options.chunk_frames = command.chunk_frames;
  file_options.input = input_options;
  file_options.fit = options;
  file_options.exports = exports;
  file_options.sections = {{"request", request}};  // what --resume compares
  const FileFit done = fitFile(model, command.keypoints, command.out, file_options, command.quiet ? nullptr : &err);
  const FitResult& result = done.result;
  if (!command.quiet) printDerived(command.keypoints, done.derived, err);

  if (!command.quiet) {
    for (int f : result.empty_frames) {
      err << "frame " << f << ": no link vector to fit (keypoints missing); kept the previous pose\n";
    }
    if (!result.spikes.empty()) printSpikes(result, err);
    if (done.dropped_low_confidence > 0) {
      err << "dropped " << done.dropped_low_confidence << " keypoints below confidence " << command.min_confidence
          << "\n";
    }
    if (options.ground.mode != GroundSpec::Mode::None) {
      char shift[96] = "";
      if (result.ground.applied) std::snprintf(shift, sizeof shift, "; moved the body by %+.4f m", result.ground.shift);
      err << "ground: " << result.ground.reason << shift << "\n";
    }
  }

  const auto& totals = result.report["totals"];
  char line[512];
  std::snprintf(line, sizeof line,
                "fitted %d frames (%d empty) of %s onto %s: mean link-direction error %.2f deg (median %.2f, max "
                "%.2f), %.0f frames/s\n",
                totals["frames"].get<int>(), static_cast<int>(result.empty_frames.size()), command.keypoints.c_str(),
                result.model.name().c_str(), totals["mean_link_angle_deg"].get<double>(),
                totals["median_link_angle_deg"].get<double>(), totals["max_link_angle_deg"].get<double>(),
                totals["frames_per_second"].get<double>());
  out << line;
  if (command.checks) {
    if (!command.quiet) {
      out << "physics checks (" << result.check_floor << "):\n";
      printCheckTable(result.checks, out);
    }
    printCheckFailures(result.checks, out);
    int failed = 0;
    for (const CheckSummary& s : result.checks) failed += s.pass ? 0 : 1;
    const int total = static_cast<int>(result.checks.size());
    out << "physics: "
        << (failed ? std::to_string(failed) + " of " + std::to_string(total) + " checks FAIL"
                   : "all " + std::to_string(total) + " checks pass")
        << " (fit.json \"physics\")\n";
  }
  out << "wrote " << (fs::path(command.out) / "qpos.csv").string() << ", qpos.npy, frames.csv, fit.json"
      << (result.scaled_mjcf.empty() ? "" : ", model_scaled.xml")
      << (done.chunks > 1 ? " (fitted in " + std::to_string(done.chunks) + " chunks)" : std::string()) << "\n";
  if (command.report) {
    ReportOptions report;
    report.quiet = command.quiet;
    out << "wrote " << writeFitReport(command.out, report, &err).path << "\n";
  }
  return 0;
}

}  // namespace kinefit::cli
