#include "eval/protocol.hpp"

#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>

#include "util/atomic_file.hpp"
#include "kinefit/error.hpp"
#include "kinefit/keypoints.hpp"
#include "util/npy.hpp"
#include "eval/score.hpp"
#include "model/so3.hpp"
#include "model/workspace.hpp"

namespace kinefit::internal {
namespace fs = std::filesystem;

namespace {

constexpr double kFps = 30;
constexpr char kSpeeds[3] = {'a', 'b', 'c'};

uint64_t splitmix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// One independent stream per (seed, kind, speed, index), so that adding sequences of one kind
// never changes the others.
uint64_t deriveSeed(uint64_t seed, int kind, int speed, int index) {
  return splitmix64(seed ^ splitmix64((static_cast<uint64_t>(kind) << 40) ^ (static_cast<uint64_t>(speed) << 20) ^
                                      static_cast<uint64_t>(index)));
}

// The synthetic joint trajectories are centre + sum of a sin(w t + p) with every w proportional
// to SyntheticOptions::max_step, so changing that nominal value re-times the same curves. The
// measured largest step is a continuous but not proportional function of it (the window covers
// other parts of each sinusoid, and the joint that sets the maximum can change): proportional
// updates until the target is bracketed, then bisection, which cannot stall.
SyntheticMotion retimedMotion(const Model& model, int frames, uint64_t seed, double max_step) {
  SyntheticOptions options;
  options.frames = frames;
  options.fps = kFps;
  options.seed = seed;
  double nominal = max_step;
  double below = 0, above = 0;  // nominal values known to give too small / too large a step
  SyntheticMotion best;
  double best_error = std::numeric_limits<double>::infinity();
  for (int iteration = 0; iteration < 100 && best_error > 1e-4; ++iteration) {
    options.max_step = nominal;
    SyntheticMotion motion = synthesizeMotion(model, options);
    const double achieved = largestJointStep(model, motion.qpos);
    if (!(achieved > 0)) {
      throw Error(model.mjcf_path + ": no joint the layout can see moves, so the protocol cannot be synthesised");
    }
    const double error = achieved / max_step - 1;
    if (std::abs(error) < best_error) {
      best_error = std::abs(error);
      best = std::move(motion);
    }
    if (error < 0) below = nominal;
    else above = nominal;
    nominal = below > 0 && above > 0 ? 0.5 * (below + above) : nominal * max_step / achieved;
  }
  if (best_error > 1e-3) {
    throw Error("protocol: could not re-time the motion of seed " + std::to_string(seed) + " to a largest step of " +
                std::to_string(max_step) + " rad (closest " + std::to_string(100 * best_error) + "% off)");
  }
  return best;
}

// Replaces the root orientation by a turn about the vertical plus a small sway, whose change per
// frame stays below 0.9 * max_step (yaw at most 0.6, sway at most 0.3 of it).
void turnRoot(const Model& model, uint64_t seed, double max_step, QposTrajectory* qpos) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double yaw0 = 2 * M_PI * unit(rng);
  const double yaw_rate = (unit(rng) < 0.5 ? -1 : 1) * (0.3 + 0.3 * unit(rng)) * max_step;
  const double sway = 0.1;
  // The sway rotation vector is sway * sin(.) * (1, 0.5, 0), whose rate is at most
  // sway * omega * |(1, 0.5, 0)|.
  const double omega = 0.3 * max_step / (sway * std::sqrt(1.25));
  const double phase = 2 * M_PI * unit(rng);
  for (Eigen::Index f = 0; f < qpos->rows(); ++f) {
    const double tilt = sway * std::sin(omega * f + phase);
    const Eigen::Quaterniond q =
        expQuaternion(Eigen::Vector3d(0, 0, yaw0 + yaw_rate * f)) * expQuaternion(Eigen::Vector3d(tilt, 0.5 * tilt, 0));
    quaternionToWxyz(q, qpos->row(f).data() + model.root_qpos + 3);
  }
}

void recomputeKeypoints(const Model& model, SyntheticMotion* motion) {
  Workspace ws(model);
  KeypointSequence& kp = motion->keypoints;
  for (int f = 0; f < kp.frames; ++f) {
    const Eigen::VectorXd qpos = motion->qpos.row(f).transpose();
    keypointsAt(model, ws, qpos, &kp.xyz[static_cast<size_t>(f) * kp.keypoints * 3]);
  }
}

SyntheticMotion baseMotion(const Model& model, int frames, uint64_t seed, double max_step) {
  SyntheticMotion motion = retimedMotion(model, frames, seed, max_step);
  turnRoot(model, splitmix64(seed), max_step, &motion.qpos);
  recomputeKeypoints(model, &motion);
  return motion;
}

// Multiplies every bend joint by factor[f] (0 extends the limb, 1 keeps the base motion).
void scaleBendJoints(const Model& model, const std::vector<double>& factor, SyntheticMotion* motion) {
  for (const ScalarJoint& sj : model.scalar_joints) {
    if (!sj.bend) continue;
    for (Eigen::Index f = 0; f < motion->qpos.rows(); ++f) motion->qpos(f, sj.qpos) *= factor[f];
  }
  recomputeKeypoints(model, motion);
}

// Boundary case 1: bent (frames 1-11 of 15), halfway (12), extended (13-15); case 2: extended
// (1-3), then bent (4-15). Other lengths scale the pattern. Returns the bend factor per frame.
std::vector<double> boundaryFactors(int boundary_case, int frames) {
  std::vector<double> factor(frames, 1.0);
  for (int f = 0; f < frames; ++f) {
    const double x = (f + 0.5) * 15.0 / frames;
    if (boundary_case == 1) factor[f] = x < 11 ? 1.0 : (x < 12 ? 0.5 : 0.0);
    else factor[f] = x < 3 ? 0.0 : 1.0;
  }
  return factor;
}

std::string extensionFor(const std::string& format) {
  if (format == "csv" || format == "npy" || format == "txt") return format;
  throw Error("protocol: unknown keypoint format '" + format + "'; expected csv, npy or txt");
}

void makeFolder(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec)) throw Error(dir.string() + ": cannot create the output folder");
}

}  // namespace

double protocolMaxStep(char speed) {
  switch (speed) {
    case 'a': return M_PI / 500;
    case 'b': return M_PI / 200;
    case 'c': return M_PI / 70;
    default: throw Error(std::string("protocol: unknown speed '") + speed + "'; expected a, b or c");
  }
}

std::vector<char> extendedPhasePattern(int frames, int opening) {
  std::vector<char> extended(std::max(frames, 0), 0);
  for (int f = 0; f < frames; ++f) {
    // Position of the frame's centre on the paper's 30-frame pattern.
    const double x = (f + 0.5) * 30.0 / frames;
    extended[f] = x < opening || (x >= 12 && x < 18) || x >= 27;
  }
  return extended;
}

double largestJointStep(const Model& model, const QposTrajectory& qpos) {
  double largest = 0;
  for (Eigen::Index f = 1; f < qpos.rows(); ++f) {
    for (const ScalarJoint& sj : model.scalar_joints) {
      largest = std::max(largest, std::abs(qpos(f, sj.qpos) - qpos(f - 1, sj.qpos)));
    }
  }
  return largest;
}

std::vector<ProtocolSequence> kineposeProtocol(const Model& model, const ProtocolOptions& options) {
  if (options.frames < 2 || options.boundary_frames < 2) {
    throw Error("protocol: sequences need at least 2 frames (frames " + std::to_string(options.frames) +
                ", boundary frames " + std::to_string(options.boundary_frames) + ")");
  }
  if (options.sequences_per_speed < 0) throw Error("protocol: sequences per speed must not be negative");
  if (options.opening_frames < 1 || options.opening_frames > 11) {
    throw Error("protocol: the opening extended phase must be 1-11 frames of 30, got " +
                std::to_string(options.opening_frames));
  }

  std::vector<ProtocolSequence> sequences;
  for (int s = 0; s < 3; ++s) {
    const char speed = kSpeeds[s];
    const double max_step = protocolMaxStep(speed);
    for (int i = 0; i < options.sequences_per_speed; ++i) {
      ProtocolSequence bent;
      bent.speed = speed;
      bent.max_step = max_step;
      bent.seed = options.seed;
      bent.motion_seed = deriveSeed(options.seed, 0, s, i);
      bent.name = std::string(1, speed) + "_bent_" + std::to_string(i + 1);
      bent.motion = baseMotion(model, options.frames, bent.motion_seed, max_step);
      bent.extended.assign(options.frames, 0);

      ProtocolSequence extbent = bent;
      extbent.name = std::string(1, speed) + "_extbent_" + std::to_string(i + 1);
      extbent.extended_phases = true;
      extbent.extended = extendedPhasePattern(options.frames, options.opening_frames);
      std::vector<double> factor(options.frames);
      for (int f = 0; f < options.frames; ++f) factor[f] = extbent.extended[f] ? 0.0 : 1.0;
      scaleBendJoints(model, factor, &extbent.motion);

      sequences.push_back(std::move(bent));
      sequences.push_back(std::move(extbent));
    }
  }
  for (int boundary_case = 1; boundary_case <= 2; ++boundary_case) {
    for (int s = 0; s < 3; ++s) {
      ProtocolSequence sequence;
      sequence.speed = kSpeeds[s];
      sequence.max_step = protocolMaxStep(sequence.speed);
      sequence.extended_phases = true;
      sequence.boundary_case = boundary_case;
      sequence.seed = options.seed;
      sequence.motion_seed = deriveSeed(options.seed, boundary_case, s, 0);
      sequence.name = "boundary" + std::to_string(boundary_case) + "_" + sequence.speed;
      sequence.motion = baseMotion(model, options.boundary_frames, sequence.motion_seed, sequence.max_step);
      const std::vector<double> factor = boundaryFactors(boundary_case, options.boundary_frames);
      sequence.extended.resize(factor.size());
      for (size_t f = 0; f < factor.size(); ++f) sequence.extended[f] = factor[f] == 0.0;
      scaleBendJoints(model, factor, &sequence.motion);
      sequences.push_back(std::move(sequence));
    }
  }
  return sequences;
}

void writeProtocol(const std::string& dir, const Model& model, const std::vector<ProtocolSequence>& sequences,
                   const std::string& format) {
  const std::string extension = extensionFor(format);
  const fs::path base(dir);
  makeFolder(base / "keypoints");
  makeFolder(base / "truth");
  const mjModel* m = model.mj.get();

  nlohmann::json bodies = nlohmann::json::array();
  for (int b = 1; b < m->nbody; ++b) bodies.push_back(model.bodyName(b));
  nlohmann::json entries = nlohmann::json::array();
  for (const ProtocolSequence& sequence : sequences) {
    const SyntheticMotion& motion = sequence.motion;
    const std::string keypoint_file = "keypoints/" + sequence.name + "." + extension;
    const std::string qpos_file = "truth/" + sequence.name + "_qpos.npy";
    const std::string rotation_file = "truth/" + sequence.name + "_rotations.npy";
    writeKeypoints((base / keypoint_file).string(), motion.keypoints, model.layout.keypoints);
    const size_t frames = static_cast<size_t>(motion.qpos.rows());
    writeNpy((base / qpos_file).string(), {frames, static_cast<size_t>(m->nq)},
             std::vector<double>(motion.qpos.data(), motion.qpos.data() + motion.qpos.size()));
    writeNpy((base / rotation_file).string(), {frames, static_cast<size_t>(m->nbody - 1), 3, 3},
             bodyRotations(model, motion.qpos).data);

    nlohmann::json extended_frames = nlohmann::json::array();
    for (size_t f = 0; f < sequence.extended.size(); ++f) {
      if (sequence.extended[f]) extended_frames.push_back(f);
    }
    entries.push_back({{"name", sequence.name},
                       {"speed", std::string(1, sequence.speed)},
                       {"max_step", sequence.max_step},
                       {"extended_phases", sequence.extended_phases},
                       {"boundary_case", sequence.boundary_case},
                       {"motion_seed", sequence.motion_seed},
                       {"frames", frames},
                       {"extended_frames", extended_frames},
                       {"keypoints", keypoint_file},
                       {"truth_qpos", qpos_file},
                       {"truth_rotations", rotation_file}});
  }
  const nlohmann::json manifest = {
      {"protocol", "kinepose"},
      {"model", model.name},
      {"mjcf", model.mjcf_path},
      {"layout", model.layout.name},
      {"seed", sequences.empty() ? 0 : sequences.front().seed},
      {"fps", kFps},
      {"keypoint_units", "m"},
      {"up", "z"},
      {"keypoint_format", extension},
      {"keypoint_names", model.layout.keypoints},
      {"qpos_names", model.qposNames()},
      {"bodies", bodies},
      {"rotations_layout", "frames x bodies x 3 x 3, row-major global rotation matrices, bodies in MuJoCo order "
                           "without the world"},
      {"sequences", entries}};
  writeFileAtomically((base / "manifest.json").string(), manifest.dump(2) + "\n");
}

}  // namespace kinefit::internal
