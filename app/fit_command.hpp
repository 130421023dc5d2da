// `kinefit fit` with one input: the flags as typed, turned into the library's options and run.
// Throws kinefit::Error for bad input (main prints it as one line and exits non-zero).
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "kinefit/keypoints.hpp"

namespace kinefit::cli {

struct FitCommand {
  std::string keypoints;                  // input file
  std::string out;                        // output folder
  std::string model = "mjcf/humanoid.xml";
  std::string layout = "h36m17";
  std::string format = "auto";            // auto | txt | npy | csv | trc
  std::string up = "z";                   // the input's up axis, e.g. -y for camera coordinates
  std::string units = "auto";             // m | cm | mm | auto (the file's, else guessed from link lengths)
  double fps = 0;                         // 0: the file's rate (TRC), else 30
  double min_confidence = 0;              // keypoints below this confidence are missing
  std::string frames;                     // "A:B" to fit part of the sequence
  std::string algorithm = "sequence";     // sequence | frame | 1a | 1b | 2_M (M >= 2)
  double lambda = 0.5;                    // temporal weight of 2_M
  std::string init;                       // initial pose: qpos file, keyframe XML or keyframe name
  std::string scale = "none";             // none | auto | FACTOR | body=factor,...
  int smooth_window = 0;                  // Savitzky-Golay window of the output (0 = off)
  int smooth_order = 2;
  std::string jitter_cap = "auto";       // auto | 0 (off) | R: refit a result rougher than R x the keypoints
  std::string exports;                    // comma list of mot, poses, velocities (or all)
  int keyframe = -1;                      // also write keyframe_K.xml of this frame
  // auto (estimated from the foot keypoints, applied when reliable) | none | HEIGHT: the floor's
  // z in the keypoints' frame (after --up and --units) [m]; the floor is moved to the model's
  // floor (z = 0 without one).
  std::string ground = "auto";
  bool checks = true;                     // run validate's physical checks into fit.json
  bool contacts = false;                  // refine with floor, self-penetration and stance terms
  std::string contact_terms = "floor,self,stance";  // which terms --contacts uses
  int contact_sweeps = 16;                // the contact stage's sweeps at most
  double neutral_weight = 1e-3;
  int max_evaluations = 400;
  bool keep_spikes = false;               // frame and sequence: fit single-frame spikes, not drop them
  int chunk_frames = 20000;               // a longer sequence is fitted a chunk at a time (0: whole)
  bool report = false;                    // also write OUT/report.html (kinefit report)
  bool quiet = false;
};

// Turns the flags into the library's options (kinefit/option_text.hpp), reads the keypoints, fits,
// prints the messages, the summary line and the check table, and writes the outputs. Returns 0
// when the fit succeeded, whether or not the checks pass.
int runFit(const FitCommand& command, std::ostream& out, std::ostream& err);

// The layout to load: layout itself, or for "auto" the one chooseLayout picks for the file
// (saying which on err unless quiet).
std::string layoutFor(const std::string& keypoints, const std::string& model, const std::string& layout,
                      KeypointFormat format, bool quiet, std::ostream& err);

// One line per keypoint the file lacks and the layout derived ("keypoints: F has no pelvis; ...").
void printDerived(const KeypointSequence& keypoints, std::ostream& err);
void printDerived(const std::string& source, const std::vector<std::string>& derived, std::ostream& err);

}  // namespace kinefit::cli
