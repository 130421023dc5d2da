// Fitting a keypoint file straight into an output folder, as `kinefit fit` does. A sequence
// longer than one chunk is read, fitted, checked and written a chunk at a time, so that neither
// memory nor fit.json grows with its length (README "Long sequences"); a shorter one is fitted
// whole, exactly as readKeypoints + fit + writeFitOutputs do.
#pragma once

#include <nlohmann/json.hpp>

#include <ostream>
#include <string>
#include <vector>

#include "kinefit/fit.hpp"
#include "kinefit/keypoints.hpp"
#include "kinefit/model.hpp"
#include "kinefit/outputs.hpp"

namespace kinefit {

struct FileFitOptions {
  KeypointOptions input;
  FitOptions fit;
  ExportOptions exports;
  // A sequence of more frames than this is fitted in chunks of at most this many (and at least
  // half as many); 0 fits every sequence whole. The contact stage, smoothing and the motion
  // exports need the whole sequence: with them a sequence is fitted whole whatever its length.
  int chunk_frames = 20000;
  // Frames fitted again on either side of a seam between chunks (at most a quarter of a chunk);
  // the trajectory takes each chunk's own frames, so each seam frame was fitted with this many
  // frames of context on both sides.
  int overlap_frames = 200;
  // Top-level fields added to fit.json (the CLI's "request", which --resume compares).
  nlohmann::json sections = nlohmann::json::object();
};

// What fitFile did. The outputs are in the folder; a chunked fit's result has no qpos and no
// frame_table in memory (read qpos.npy and frames.csv).
struct FileFit {
  explicit FileFit(FitResult fitted) : result(std::move(fitted)) {}
  FitResult result;
  int frames = 0;                  // fitted
  int chunks = 1;                  // 1: fitted whole
  int dropped_low_confidence = 0;  // keypoints below --min-confidence
  std::string units;               // the input's units as used ("m", "cm", "mm")
  std::vector<std::string> derived;  // keypoints the file lacks, made from their fallbacks (KeypointSequence::derived)
};

// Reads keypoints (a file of any length) for model with options.input, fits it with options.fit
// and writes qpos.csv, qpos.npy, frames.csv, fit.json and the other outputs into dir (every file
// under a temporary name until all are done; fit.json last). Progress goes to progress unless
// null. Throws kinefit::Error for bad input or options before anything is written, and
// kinefit::Interrupted after a stop (kinefit/interrupt.hpp) with nothing written.
FileFit fitFile(const Model& model, const std::string& keypoints, const std::string& dir,
                const FileFitOptions& options, std::ostream* progress = nullptr);

}  // namespace kinefit
