// Layer io/: files in and out: keypoint files, qpos trajectories, initial poses and motion
// exports. May include util/, model/ and include/kinefit/.
//
// Reading keypoint files (reference text layout, NPY, CSV, TRC) and bringing them into kinefit's
// world frame (metres, z up); choosing frames and dropping low-confidence keypoints.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "kinefit/keypoints.hpp"
#include "model/layout.hpp"

namespace kinefit::internal {


struct KeypointReadOptions {
  KeypointFormat format = KeypointFormat::Auto;  // Auto: by extension (.txt .npy .csv .trc), else text
  int keypoints = 0;  // J, the keypoints a file holds per frame: Layout::input_keypoints (required)
  std::vector<std::string> names;                 // their names, for CSV headers and TRC markers
  std::vector<std::vector<std::string>> aliases;  // per keypoint, other names accepted; may be empty
  std::vector<bool> optional;  // per keypoint: a CSV or TRC file may lack it; empty = none optional
  std::vector<std::vector<int>> fallback;  // per keypoint: Layout::fallback; empty = none
  double fps = 30.0;           // the sequence's fps unless the file gives its own (TRC DataRate)
};

// Options for reading the input keypoints of a layout: keypoints, names, aliases and optional
// filled from it (virtual keypoints excluded); format and fps left at their defaults.
KeypointReadOptions keypointReadOptions(const Layout& layout);

// Reads a keypoint file into frames x J x 3, unconverted (the file's own axes and units).
// Formats:
//  - text: F*J rows of "x y z" (whitespace or comma separated, '#' comments and blank lines
//    ignored), the reference tool's layout; a row count not divisible by J is an error.
//  - npy: float32/float64, shape F x J x 3 (or F x J x 4 with a confidence last column).
//  - csv: a header row, then one row per frame. Header either "<name>_x,<name>_y,<name>_z" per
//    keypoint (any order, matched case-insensitively to options.names, optional "<name>_c",
//    "_conf" or "_confidence" confidence columns; "frame"/"time" and other columns ignored), or,
//    when no column names a layout keypoint, optional leading "frame"/"time"/"index" columns and
//    then exactly 3*J value columns, x y z per keypoint in layout order (no confidence).
//    Aliases name keypoints too; an optional keypoint may have no columns at all.
//  - trc: OpenSim / Pose2Sim marker file, tab-separated: "PathFileType 4 (X/Y/Z) name", a row of
//    keys (DataRate CameraRate NumFrames NumMarkers Units OrigDataRate ...) and one of values,
//    "Frame# Time marker1 <tab><tab> marker2 ...", "X1 Y1 Z1 X2 ..." (optional), blank rows
//    ignored, then per frame: frame number, time, x y z per marker. Marker names are matched
//    case-insensitively to names and aliases; other markers are ignored, and every keypoint that
//    is not optional needs one, or its fallback's. The sequence gets units (m, cm, mm; others are an error) and fps
//    from the header; the marker count must equal NumMarkers and the row count NumFrames.
// Empty cells and "nan" are missing keypoints; a NaN confidence also makes its keypoint missing,
// a negative one is an error. Throws kinefit::Error naming file and line.
KeypointSequence readKeypoints(const std::string& path, const KeypointReadOptions& options);

// A keypoint file opened to be read a range of frames at a time, so that a file longer than
// memory allows can be fitted in chunks: opening it reads the header and finds where each frame's
// rows are (text formats: one pass over the file), read() parses only the frames asked for, with
// the same values and messages as readKeypoints. Throws kinefit::Error as readKeypoints does.
class KeypointFile {
 public:
  KeypointFile(const std::string& path, const KeypointReadOptions& options);
  ~KeypointFile();
  KeypointFile(const KeypointFile&) = delete;
  KeypointFile& operator=(const KeypointFile&) = delete;

  int frames() const;  // in the file
  // Frames [begin, end) of the file (0 <= begin < end <= frames()), first_frame = begin.
  KeypointSequence read(int begin, int end) const;

  class Source;

 private:
  std::string path_;
  KeypointReadOptions options_;
  std::unique_ptr<Source> source_;
};

// The keypoint names a named file holds: a TRC's markers, a CSV's <name>_x columns. Throws
// kinefit::Error for a file that holds keypoints by position (text, npy, a CSV without names).
std::vector<std::string> keypointNamesInFile(const std::string& path, KeypointFormat format);

// How much of a layout's input keypoints a file's names give: matched by name or alias,
// derived through a fallback, and the names of required ones neither gives.
struct LayoutMatch {
  int present = 0;
  int derived = 0;
  std::vector<std::string> missing;
};
LayoutMatch matchLayout(const Layout& layout, const std::vector<std::string>& names);

// Makes every present keypoint whose confidence is below threshold missing (NaN); returns how
// many it dropped. A sequence without confidences is left as it is (returns 0). Throws
// kinefit::Error for a negative or non-finite threshold.
int dropLowConfidence(KeypointSequence& sequence, double threshold);

// Keeps frames [begin, end) of the sequence (FrameRange: negative numbers count from the end; a
// missing end runs to the end). A range reaching outside the sequence or selecting no frame is an
// error ("frames 300:400 is outside the 277 frames of FILE"). Adds begin to sequence.first_frame.
void selectFrames(KeypointSequence& sequence, const FrameRange& range);

// The frames [first, second) that range selects from a sequence of `frames` frames read from
// source, by selectFrames's rules and with its messages.
std::pair<int, int> frameBounds(const FrameRange& range, int frames, const std::string& source);

// Metres per unit of a file's declared units (KeypointSequence::units: m, cm, mm).
double metresPerUnit(const std::string& units);

// Rotates the sequence so that the given input axis becomes +z (a proper rotation, det +1: for +a
// the cyclic permutation, e.g. +y maps (x, y, z) to (z, x, y); -x, -y, -z map it to (z, y, -x),
// (x, z, -y), (x, -y, -z)) and multiplies by metres_per_unit (> 0). NaNs stay NaN.
void toWorldFrame(KeypointSequence& sequence, int up_axis, int up_sign, double metres_per_unit);

}  // namespace kinefit::internal
