// report.html: one self-contained page per fit folder. Styles, plots (inline SVG), the contact
// sheet (PNG data: URIs) and the video (an MP4 data: URI) are all inside the file; a few lines of
// script only note on the video element whether it decoded (data-state), for a test to read.
#pragma once

#include <string>
#include <vector>

#include "kinefit/validate.hpp"

namespace kinefit::internal {

// A frame on the contact sheet and why it is there.
struct SheetFrame {
  int frame = 0;
  std::string caption;  // "frame 12" or "worst floor_penetration: 14.2 mm"
};

// count evenly spaced frames of `frames` (first and last included), then the worst frame of each
// check that failed or has a worst frame of its own (floor and self penetration, skating, link
// angle, jitter, float), each frame once; captions say why.
std::vector<SheetFrame> sheetFrames(const std::vector<CheckSummary>& checks, int frames, int count);

// A check's value as the tables show it: mm, mm/frame, deg; the unit shown.
double displayValue(const CheckSummary& check, double value, std::string* unit);

}  // namespace kinefit::internal
