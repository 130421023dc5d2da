#include "eval/bench_agreement.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "eval/bench_text.hpp"
#include "eval/corruption.hpp"
#include "eval/lowpass.hpp"
#include "eval/synthetic.hpp"
#include "io/coordinate_map.hpp"
#include "kinefit/error.hpp"
#include "model/model.hpp"
#include "model/virtual_keypoints.hpp"
#include "options/algorithm_options.hpp"
#include "solve/jitter_cap.hpp"
#include "solve/sequence_fit.hpp"
#include "util/angles.hpp"
#include "util/parallel.hpp"

namespace kinefit::internal {

namespace {

// Issue 15 item 4's joints and criteria.
const char* const kJoints[] = {"hip_r_flexion",    "hip_l_flexion",        "hip_r_adduction",     "hip_l_adduction",
                               "knee_r_flexion",   "knee_l_flexion",       "ankle_r_dorsiflexion", "ankle_l_dorsiflexion",
                               "elbow_r_flexion",  "elbow_l_flexion"};
constexpr double kMinCorrelation = 0.9;
constexpr double kMaxSdDeg = 6;
constexpr int kSequences = 4;

std::string conditionLabel(const AgreementCondition& c) {
  std::string label = c.noise == 0 ? "exact"
                                   : (c.noise < 0.01 ? fixedText(c.noise * 1000, 0) + " mm" : fixedText(c.noise * 100, 0) + " cm");
  if (c.lowpass_hz > 0) label += " + " + fixedText(c.lowpass_hz, 0) + " Hz";
  return label;
}

}  // namespace

AgreementResult runAgreementBench(const BenchCommand& command, std::ostream& err) {
  const auto started = std::chrono::steady_clock::now();
  const auto model = loadModelAndLayout("mjcf/humanoid.xml", "body25b");
  AgreementResult result;
  result.seed = command.seed;
  result.threads = command.threads;
  result.frames = std::max(30, static_cast<int>(std::lround(300 * command.batch_scale)));
  result.conditions = {{0.0, 0}, {0.005, 0}, {0.01, 0}, {0.01, 6}};
  std::vector<int> addresses;
  for (const char* joint : kJoints) {
    result.joints.push_back(joint);
    addresses.push_back(hingeQpos(*model, joint, "bench agreement: "));
  }

  std::vector<SyntheticMotion> motions(kSequences);
  for (int i = 0; i < kSequences; ++i) {
    SyntheticOptions options;
    options.frames = result.frames;
    options.seed = command.seed * 1000 + static_cast<uint64_t>(i);
    options.planted_foot = i % 2 == 0 ? "foot_r" : "foot_l";
    result.stances.push_back(options.planted_foot);
    motions[i] = synthesizeMotion(*model, options);
  }

  const int nconditions = static_cast<int>(result.conditions.size());
  result.curves.assign(nconditions, std::vector<std::vector<CurveAgreement>>(kSequences));
  result.errors.assign(nconditions, std::vector<std::string>(kSequences));
  result.jitter_ratios.assign(nconditions, std::vector<double>(kSequences, std::nan("")));
  if (!command.quiet) {
    err << "bench agreement: " << nconditions * kSequences << " fits of " << result.frames << " frames on "
        << command.threads << " thread(s)\n";
  }
  SequenceFitOptions fit_options = algorithmOptions("sequence");
  fit_options.quiet = true;
  // Conditions with the same noise share its draw (index of the first condition with that noise).
  auto noiseDraw = [&](int c) {
    int first = c;
    while (first > 0 && result.conditions[first - 1].noise == result.conditions[c].noise) --first;
    return first;
  };
  parallelFor(nconditions * kSequences, command.threads, [&](int job) {
    const int c = job / kSequences, i = job % kSequences;
    KeypointSequence keypoints = motions[i].keypoints;
    dropVirtualKeypoints(model->layout, keypoints);  // noise on the markers, as a file holds them
    const AgreementCondition& condition = result.conditions[c];
    // The same noise draw with and without the low-pass.
    if (condition.noise > 0) addKeypointNoise(keypoints, condition.noise, command.seed * 7919 + i * 31 + noiseDraw(c));
    if (condition.lowpass_hz > 0) lowpassKeypoints(&keypoints, condition.lowpass_hz);
    addVirtualKeypoints(model->layout, keypoints);
    try {
      std::ostringstream log;
      const SequenceFit fit = fitSequence(*model, keypoints, fit_options, log);
      for (int address : addresses) {
        result.curves[c][i].push_back(curveAgreement(fit.qpos.col(address), motions[i].qpos.col(address)));
      }
      Workspace ws(*model);
      const double floor = jitterFloor(fit_options, keypoints);
      result.jitter_ratios[c][i] = measureRoughness(*model, ws, keypoints, fit.qpos, fit.scale).ratio(floor);
    } catch (const Error& e) {
      result.errors[c][i] = e.what();
    }
  });
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

std::string agreementBenchMarkdown(const BenchCommand& command, const AgreementResult& result) {
  std::ostringstream md;
  md << "# kinefit IK-agreement benchmark (known truth)\n\n";
  md << "`kinefit bench --suite agreement --seed " << result.seed << " --threads " << result.threads
     << (command.batch_scale != 1 ? " --batch-scale " + fixedText(command.batch_scale, 2) : "") << "`\n\n";
  md << "The humanoid (`mjcf/humanoid.xml`) seen through Pose2Sim's BODY_25B markers (`models/body25b.xml`: heels "
        "and toes on the shoe surface), " << result.stances.size() << " synthetic one-leg stances of " << result.frames
     << " frames at 30 fps (`kinefit synth --stance`: sequences 1 and 3 on the right foot, 2 and 4 on the left; "
        "seeds from "
     << result.seed << "), each with the markers exact and with Gaussian noise on every coordinate, fitted with "
        "the default `sequence` mode and compared with the hidden truth as `kinefit compare` compares two tools: "
        "Pearson's r and the offset-free SD of each joint-angle curve. The last condition low-passes the noisy "
        "markers as Pose2Sim does (zero-phase Butterworth, order 4). The jitter ratio is `validate --keypoints`': "
        "the fitted sites' mean acceleration over the markers' (issue 15 item 2 asks <= 1). Issue 15 asks r >= "
     << fixedText(kMinCorrelation, 1) << " and SD <= " << fixedText(kMaxSdDeg, 0)
     << " deg of each joint against OpenSim's IK. Suite time " << fixedText(result.seconds, 0) << " s.\n\n";

  md << "## Per joint: r (median / lowest) and offset-free SD [deg] (median / highest) over the sequences\n\n";
  md << "| joint |";
  for (const AgreementCondition& c : result.conditions) md << " " << conditionLabel(c) << ": r | " << conditionLabel(c) << ": SD |";
  md << "\n|---|";
  for (size_t c = 0; c < result.conditions.size(); ++c) md << "---|---|";
  md << "\n";
  for (size_t j = 0; j < result.joints.size(); ++j) {
    md << "| " << result.joints[j] << " |";
    for (size_t c = 0; c < result.conditions.size(); ++c) {
      std::vector<double> r, sd;
      for (const std::vector<CurveAgreement>& sequence : result.curves[c]) {
        if (sequence.empty()) continue;  // the fit failed
        if (std::isfinite(sequence[j].correlation)) r.push_back(sequence[j].correlation);
        sd.push_back(degrees(sequence[j].offset_free_sd));
      }
      const double lowest = r.empty() ? std::nan("") : *std::min_element(r.begin(), r.end());
      const double highest = sd.empty() ? std::nan("") : *std::max_element(sd.begin(), sd.end());
      md << " " << fixedText(median(r), 3) << " / " << fixedText(lowest, 3) << " | " << fixedText(median(sd), 2)
         << " / " << fixedText(highest, 2) << " |";
    }
    md << "\n";
  }
  md << "| **curves that pass** |";
  for (size_t c = 0; c < result.conditions.size(); ++c) {
    int passed = 0, total = 0, failed = 0;
    for (size_t i = 0; i < result.curves[c].size(); ++i) {
      if (!result.errors[c][i].empty()) ++failed;
      for (const CurveAgreement& a : result.curves[c][i]) {
        ++total;
        passed += curvesAgree(a, kMinCorrelation, radians(kMaxSdDeg));
      }
    }
    md << " " << passed << " of " << total << (failed ? " (" + std::to_string(failed) + " fits failed)" : "")
       << " | |";
  }
  md << "\n| **jitter ratio** (median / highest) |";
  for (size_t c = 0; c < result.conditions.size(); ++c) {
    std::vector<double> ratios;
    for (double ratio : result.jitter_ratios[c]) {
      if (std::isfinite(ratio)) ratios.push_back(ratio);
    }
    const double highest = ratios.empty() ? std::nan("") : *std::max_element(ratios.begin(), ratios.end());
    md << " " << fixedText(median(ratios), 3) << " / " << fixedText(highest, 3) << " | |";
  }
  md << "\n\n";
  for (size_t c = 0; c < result.conditions.size(); ++c) {
    for (size_t i = 0; i < result.errors[c].size(); ++i) {
      if (!result.errors[c][i].empty()) {
        md << "- " << conditionLabel(result.conditions[c]) << ", sequence " << i + 1 << ": " << result.errors[c][i] << "\n";
      }
    }
  }
  return md.str();
}

}  // namespace kinefit::internal
