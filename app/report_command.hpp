// `kinefit report FIT_DIR`: one self-contained report.html for a fit folder (kinefit/report.hpp).
#pragma once

#include <ostream>
#include <string>

namespace kinefit::cli {

struct ReportCommand {
  std::string fit_dir;     // a `kinefit fit --out` folder
  std::string out;         // empty: FIT_DIR/report.html
  bool video = false;      // render FIT_DIR/render.mp4 first and inline it
  bool no_frames = false;  // no contact sheet (no OpenGL needed)
  bool quiet = false;
};

// Writes the report and prints where it is (and what was left out). Throws kinefit::Error.
int runReport(const ReportCommand& command, std::ostream& out, std::ostream& err);

}  // namespace kinefit::cli
