// Single-frame outliers in keypoint tracks: a keypoint that leaps away from its track for one
// frame and comes back (a pose estimator's glitch, a left/right mix-up of one frame). The link
// terms are least squares, so the fit would bend the limb to reach it; dropped, the keypoint is
// missing in that frame and the temporal terms carry its joints across.
//
// A spike shows in the keypoint's offset from the midpoint of its two neighbours,
// e_f = p_f - (p_{f-1} + p_{f+1}) / 2: a leap of D in one frame gives e = D there and -D/2 in
// both neighbouring frames (their midpoints move by D/2), while smooth motion, however fast,
// keeps e small and gradual, a kink (a sudden change of velocity) gives one large e with
// neighbours near zero, and a step gives -D/2, +D/2. A frame is a spike when |e_f| exceeds
// `scale_multiple` robust deviations of that keypoint's |e| (1.4826 x its median over the
// sequence) and `min_body_fraction` of the body's size (the median over frames of the largest
// distance between two of a frame's keypoints), and both neighbours' e lie within
// `echo_tolerance` |e_f| of -e_f / 2.
#pragma once

#include <utility>
#include <vector>

#include <Eigen/Core>

#include "kinefit/fit.hpp"
#include "kinefit/keypoints.hpp"
#include "model/layout.hpp"

namespace kinefit::internal {

struct SpikeOptions {
  double scale_multiple = 8;
  double min_body_fraction = 0.04;  // about 7 cm on a 1.7 m body
  double echo_tolerance = 0.25;
};

// The spikes of the tracks of the first `tracks` keypoints (all when negative), by frame then
// keypoint. A frame's offset needs the keypoint in it and in both neighbouring frames; a frame
// is judged as a spike only when its neighbours' offsets exist too, i.e. when the keypoint is
// present from two frames before it to two frames after.
std::vector<Spike> findSingleFrameSpikes(const KeypointSequence& keypoints, const SpikeOptions& options,
                                         int tracks = -1);

// Marks each spike's keypoint missing (NaN; confidence 0 where the input has confidences).
void dropSpikes(const std::vector<Spike>& spikes, KeypointSequence* keypoints);

// A copy of keypoints without the spikes (found among the estimator's keypoints, the first
// layout.input_keypoints) and with the layout's virtual keypoints computed again, so that a
// midpoint of a dropped keypoint is missing too rather than keeping half its leap.
KeypointSequence withoutSpikes(const Layout& layout, const KeypointSequence& keypoints,
                               const std::vector<Spike>& spikes);

}  // namespace kinefit::internal
