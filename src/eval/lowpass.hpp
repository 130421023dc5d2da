// The zero-phase Butterworth low-pass that multi-camera pipelines (Pose2Sim, OpenSim's own
// tools) run over triangulated markers, for known-truth studies of filtered input
// (`kinefit synth --lowpass`).
#pragma once

#include <vector>

#include "kinefit/keypoints.hpp"

namespace kinefit::internal {

// Filters x forwards and backwards with a second-order Butterworth low-pass of cutoff_hz at
// fps (a fourth-order response without phase lag, as scipy's filtfilt of butter(2) gives),
// the ends padded with their odd extension so that they do not ring. cutoff_hz must lie in
// (0, fps / 2); a series shorter than 2 values is left as it is. Throws kinefit::Error otherwise.
void lowpassZeroPhase(std::vector<double>* x, double cutoff_hz, double fps);

// lowpassZeroPhase over every coordinate of every keypoint, each run of frames where the
// keypoint is present filtered on its own (missing frames stay missing).
void lowpassKeypoints(KeypointSequence* keypoints, double cutoff_hz);

}  // namespace kinefit::internal
