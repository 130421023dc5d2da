// Option values as people type them, for the edges (the CLI, the Python module): each parser
// turns one text into the typed option the library takes and throws kinefit::Error naming what
// it expected. The library itself never parses option text.
#pragma once

#include <string>

#include "kinefit/fit.hpp"
#include "kinefit/keypoints.hpp"
#include "kinefit/outputs.hpp"
#include "kinefit/render.hpp"

namespace kinefit {

// "sequence", "frame", "1a", "1b" or "2_M" (M >= 2) into options->algorithm and patch_frames.
void parseAlgorithm(const std::string& text, FitOptions* options);

// "auto", "txt" (or "text"), "npy", "csv", "trc".
KeypointFormat parseKeypointFormat(const std::string& text);

// "x", "+x", "-x", "y", "-y", "z", "-z" (case-insensitive).
UpAxis parseUpAxis(const std::string& text);

// Metres per unit of "m", "cm", "mm"; "auto" gives 0 (decided from the file or the data).
double parseUnits(const std::string& text);

// "A:B", "A:", ":B", negative numbers counting from the end; "" = every frame.
FrameRange parseFrameRange(const std::string& text);

// "none", "auto", a FACTOR > 0, or BODY=FACTOR,... (case-insensitive keywords).
ScaleSpec parseScale(const std::string& text);

// "auto", "none" or a height in metres.
GroundSpec parseGround(const std::string& text);

// "auto" (kAutomaticJitterCap), 0 (off) or a positive ratio: FitOptions::jitter_cap.
double parseJitterCap(const std::string& text);

// A comma list of floor, self, stance.
ContactTerms parseContactTerms(const std::string& text);

// A comma list of mot, poses, velocities or all ("" = none); keyframe is ExportOptions::keyframe.
ExportOptions parseExports(const std::string& text, int keyframe);

// "WIDTHxHEIGHT" in pixels, e.g. "640x480".
void parseImageSize(const std::string& text, int* width, int* height);

// "track", "fixed" (case-insensitive), or the name of a <camera> of the model.
RenderCamera parseRenderCamera(const std::string& text);

}  // namespace kinefit
