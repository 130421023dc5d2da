// Virtual keypoints (declared in a layout with <virtual>): computing them for a sequence read
// from a file, and removing them again before a sequence is written out as estimator input.
#pragma once

#include "kinefit/keypoints.hpp"
#include "model/layout.hpp"

namespace kinefit::internal {

// Expands a sequence of frames x layout.input_keypoints (as read from a file) to frames x
// layout.keypoints.size() by appending each virtual keypoint: sum(w_i p_i) of its sources,
// missing (NaN) in a frame where any source is missing; its confidence, when the sequence has
// confidences, is the smallest of its sources' (0 when missing). A no-op for a layout without
// virtual keypoints. Throws kinefit::Error naming sequence.source when the sequence does not
// hold exactly input_keypoints keypoints per frame.
void addVirtualKeypoints(const Layout& layout, KeypointSequence& sequence);

// The inverse for writers: cuts a frames x layout.keypoints.size() sequence down to its first
// layout.input_keypoints keypoints, so that what is written reads back with the same layout.
// Throws kinefit::Error when the sequence has another keypoint count.
void dropVirtualKeypoints(const Layout& layout, KeypointSequence& sequence);

}  // namespace kinefit::internal
