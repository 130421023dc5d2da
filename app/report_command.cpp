#include "report_command.hpp"

#include "kinefit/error.hpp"
#include "kinefit/report.hpp"

namespace kinefit::cli {

int runReport(const ReportCommand& command, std::ostream& out, std::ostream& err) {
  if (command.fit_dir.empty()) throw Error("report: FIT_DIR (a kinefit fit --out folder) is required");
  ReportOptions options;
  options.out = command.out;
  options.video = command.video;
  options.frames = !command.no_frames;
  options.quiet = command.quiet;
  const ReportSummary summary = writeFitReport(command.fit_dir, options, &err);
  if (!command.quiet) {
    for (const std::string& note : summary.notes) err << "report: " << note << "\n";
  }
  out << "report: " << summary.frames << " frames, " << summary.sheet_images << " frames on the contact sheet"
      << (summary.video ? ", the video inlined" : "") << "; wrote " << summary.path << "\n";
  return 0;
}

}  // namespace kinefit::cli
