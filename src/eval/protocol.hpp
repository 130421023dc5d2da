// The KinePose paper's synthetic evaluation protocol (section 3.3.4 and supplementary C): smooth
// motions at three speeds, each once with bent limbs only and once with elbows and knees going
// through extended phases, plus the two boundary cases; written as keypoint files with the
// ground truth (qpos and every body's global rotation) kept apart.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "model/model.hpp"
#include "eval/synthetic.hpp"

namespace kinefit::internal {

// One sequence of the protocol with its hidden truth and what the benchmark needs to split it.
struct ProtocolSequence {
  std::string name;            // "<speed>_bent_<i>", "<speed>_extbent_<i>" (i from 1), "boundary<case>_<speed>"
  char speed = 'a';            // 'a' (pi/500 per frame), 'b' (pi/200), 'c' (pi/70)
  double max_step = 0;         // the largest change of any scalar joint between frames of the base motion [rad]
  bool extended_phases = false;  // knees and elbows go through extended phases
  int boundary_case = 0;       // 0 for the main protocol, 1 or 2 for supplementary C
  uint64_t seed = 0;           // the protocol's seed (ProtocolOptions::seed)
  uint64_t motion_seed = 0;    // the seed the base motion was synthesised from
  std::vector<char> extended;  // per frame: 1 where every bend joint is exactly 0
  SyntheticMotion motion;      // keypoints (z up, metres) and the hidden truth qpos
};

// Sizes and seed of the protocol; the defaults are the paper's (24 + 6 sequences).
struct ProtocolOptions {
  uint64_t seed = 1;
  int frames = 30;               // frames of each main-protocol sequence
  int boundary_frames = 15;      // frames of each boundary-case sequence
  int sequences_per_speed = 4;   // bent/extbent pairs per speed
  // Extended frames that open each extended-and-bent sequence, on the paper's 30-frame scale
  // (extendedPhasePattern): 3 is the paper's; 1-11 (12 reaches the middle extended phase). A
  // longer opening leaves a straight limb's twist unseen for longer.
  int opening_frames = 3;
};

// Largest change per frame of any scalar joint angle at each speed [rad]: pi/500, pi/200, pi/70.
// Throws kinefit::Error for a speed other than 'a', 'b', 'c'.
double protocolMaxStep(char speed);

// Frames of the paper's phase pattern 3 extended / 9 bent / 6 extended / 9 bent / 3 extended,
// scaled to the given length: 1 where the limbs are extended (frames 0-2, 12-17, 27-29 of 30).
// opening replaces the first 3 (on the 30-frame scale): 9 gives 9 / 3 / 6 / 9 / 3.
std::vector<char> extendedPhasePattern(int frames, int opening = 3);

// Largest absolute change of any scalar joint's qpos between consecutive frames [rad]
// (qpos is frames x nq; 0 for fewer than two frames).
double largestJointStep(const Model& model, const QposTrajectory& qpos);

// Every sequence of the protocol, in the order a bent, a extbent, ... per speed a, b, c, then the
// boundary cases 1 and 2 per speed: 2 * 3 * sequences_per_speed + 6 sequences. Each base motion
// is synthesizeMotion's, re-timed so that its largest joint step is max_step (within 0.1%,
// typically 0.01%), with a root that turns by at most max_step per frame. Deterministic in
// options.seed. Throws kinefit::Error for frame counts below 2.
std::vector<ProtocolSequence> kineposeProtocol(const Model& model, const ProtocolOptions& options);

// Writes dir/keypoints/<name>.<format> (format csv, npy or txt), dir/truth/<name>_qpos.npy
// (F x nq), dir/truth/<name>_rotations.npy (F x (nbody-1) x 3 x 3) and dir/manifest.json, each
// atomically. Throws kinefit::Error for an unknown format or an unwritable folder.
void writeProtocol(const std::string& dir, const Model& model, const std::vector<ProtocolSequence>& sequences,
                   const std::string& format);

}  // namespace kinefit::internal
