// `kinefit bench --suite agreement`: issue 15 item 4's measure of an inverse-kinematics tool,
// the correlation and offset-free SD of joint-angle curves, on motion whose truth is known: the
// humanoid's own one-leg stances seen through Pose2Sim's BODY_25B markers (heels and toes on the
// shoe), exact, with marker noise, and noisy then low-passed as Pose2Sim filters its markers,
// fitted by kinefit's default mode and compared with the hidden truth as `kinefit compare`
// compares two tools; with the jitter ratio of issue 15 item 2 for each.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "eval/bench.hpp"
#include "eval/curve_agreement.hpp"

namespace kinefit::internal {

struct AgreementCondition {
  double noise = 0;       // Gaussian marker noise [m]
  double lowpass_hz = 0;  // then Pose2Sim's zero-phase Butterworth low-pass (lowpass.hpp); 0: none
};

struct AgreementResult {
  std::vector<std::string> joints;      // the compared hinge joints
  std::vector<AgreementCondition> conditions;
  std::vector<std::string> stances;     // per sequence: the planted foot
  int frames = 0;
  uint64_t seed = 1;
  int threads = 1;
  // [condition][sequence][joint]
  std::vector<std::vector<std::vector<CurveAgreement>>> curves;
  std::vector<std::vector<std::string>> errors;  // [condition][sequence]: a failed fit's message
  // [condition][sequence]: validate's jitter ratio, the fitted sites' acceleration over the markers'
  std::vector<std::vector<double>> jitter_ratios;
  double seconds = 0;
};

// Synthesises the sequences (seeds from command.seed), adds each condition's noise, fits and
// compares. frames per sequence: 300 x command.batch_scale (at least 30). The result does not
// depend on the thread count. Throws kinefit::Error for a bad command.
AgreementResult runAgreementBench(const BenchCommand& command, std::ostream& err);

// Per joint and condition: the median and worst r and offset-free SD over the sequences, and the
// number of (sequence, joint) curves that meet r >= 0.9 and SD <= 6 deg; the jitter ratios.
std::string agreementBenchMarkdown(const BenchCommand& command, const AgreementResult& result);

}  // namespace kinefit::internal
