// Looking at a fit: SVG plots that kinefit writes itself (no Python, no network) and one
// self-contained report.html per fit folder (summary, check table, plots, a contact sheet of
// rendered frames and, when rendered, the video; every image and style inline, no external URL).
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace kinefit {

// One line of a plot: a value per sample, NaN for a gap.
struct PlotSeries {
  std::string label;
  std::vector<double> values;
  std::string colour = "#1f77b4";  // any SVG colour
};

// A shaded horizontal band, e.g. a joint's range.
struct PlotBand {
  double low = 0, high = 0;
  std::string label;
};

// A horizontal dashed line, e.g. a check's threshold.
struct PlotLine {
  double value = 0;
  std::string label;
};

struct LinePlot {
  std::string title;
  std::string unit;            // of the y axis
  double x_step = 1;           // x units per sample (seconds per frame)
  std::string x_label = "time [s]";
  std::vector<PlotSeries> series;
  std::vector<PlotBand> bands;
  std::vector<PlotLine> lines;
  int width = 640, height = 220;  // [px]
};

// The plot as an <svg> element (no XML prolog, so that it can be inlined in HTML); the y axis
// holds every series value, band and line. Deterministic text.
std::string svgLinePlot(const LinePlot& plot);

// Horizontal bars, one per label, e.g. per-joint MPJAS (the paper's Figure 6).
struct BarChart {
  std::string title;
  std::string unit;
  std::vector<std::string> labels;
  std::vector<double> values;
  std::string colour = "#1f77b4";
  int width = 640;  // [px]; the height follows the bar count
};

std::string svgBarChart(const BarChart& chart);

// Rows of on/off per sample, e.g. which foot geoms touch the floor at each frame.
struct Timeline {
  std::string title;
  double x_step = 1;
  std::string x_label = "time [s]";
  std::vector<std::string> rows;
  std::vector<std::vector<char>> on;  // rows x samples, non-zero = on
  std::string colour = "#2ca02c";
  int width = 640;
};

std::string svgTimeline(const Timeline& timeline);

struct ReportOptions {
  std::string out;       // empty: FIT_DIR/report.html
  bool frames = true;    // the contact sheet (rendered frames); false: no OpenGL needed
  bool video = false;    // render FIT_DIR/render.mp4 first (ffmpeg), then inline it
  int sheet_frames = 6;  // evenly spaced frames on the contact sheet, besides the worst ones
  bool quiet = false;    // no progress
};

struct ReportSummary {
  std::string path;        // the report written
  int frames = 0;          // of the trajectory
  int sheet_images = 0;    // frames on the contact sheet
  bool video = false;      // a video is inlined
  std::vector<std::string> notes;  // what was left out and why (no keypoints found, a stale video)
};

// Writes report.html for a `kinefit fit` folder (fit.json, qpos.npy, model_scaled.xml when
// scaled). Per-frame values are re-derived from qpos.npy and the model with kinefit::validate,
// with the keypoints that fit.json names when that file is still there; fit.json gives the
// summary, the options and the check table. A render.mp4 in the folder newer than qpos.npy is
// inlined. Written through a temporary name. Throws kinefit::Error for a folder without fit.json
// or qpos.npy, an unwritable output, and what rendering throws (no OSMesa, no ffmpeg with video).
ReportSummary writeFitReport(const std::string& fit_dir, const ReportOptions& options = {},
                             std::ostream* progress = nullptr);

}  // namespace kinefit
