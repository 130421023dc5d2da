#include "report/report_page.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>

#include "kinefit/error.hpp"
#include "kinefit/render.hpp"
#include "kinefit/report.hpp"
#include "report/base64.hpp"
#include "report/fit_folder.hpp"
#include "report/fit_plots.hpp"
#include "report/svg_plot.hpp"
#include "util/atomic_file.hpp"
#include "util/progress.hpp"

namespace kinefit::internal {
namespace fs = std::filesystem;

double displayValue(const CheckSummary& check, double value, std::string* unit) {
  if (check.unit == "m") return *unit = "mm", 1000 * value;
  if (check.unit == "m/frame") return *unit = "mm/frame", 1000 * value;
  if (check.unit == "rad") return *unit = "deg", value * 180 / M_PI;
  *unit = check.unit;
  return value;
}

std::vector<SheetFrame> sheetFrames(const std::vector<CheckSummary>& checks, int frames, int count) {
  std::vector<SheetFrame> sheet;
  std::set<int> taken;
  const int n = std::min(std::max(count, 0), frames);
  for (int i = 0; i < n; ++i) {
    const int f = n == 1 ? 0 : static_cast<int>(std::lround(static_cast<double>(i) * (frames - 1) / (n - 1)));
    if (taken.insert(f).second) sheet.push_back({f, "frame " + std::to_string(f)});
  }
  static const std::set<std::string> worth = {"floor_penetration", "self_penetration", "skating", "link_angle",
                                              "jitter", "float"};
  for (const CheckSummary& check : checks) {
    if (check.worst_frame < 0 || check.worst_frame >= frames || !(worth.count(check.name) || !check.pass)) continue;
    if (!std::isfinite(check.worst) || (check.worst == 0 && check.pass)) continue;
    std::string unit;
    const double value = displayValue(check, check.worst, &unit);
    char caption[160];
    std::snprintf(caption, sizeof caption, "worst %s: %s %s (frame %d)%s", check.name.c_str(),
                  shortNumber(value).c_str(), unit.c_str(), check.worst_frame, check.pass ? "" : " FAIL");
    if (taken.insert(check.worst_frame).second) {
      sheet.push_back({check.worst_frame, caption});
    } else {
      for (SheetFrame& s : sheet) {
        if (s.frame == check.worst_frame) s.caption += "; " + std::string(caption);
      }
    }
  }
  return sheet;
}

namespace {

const char* const kStyle = R"(body{font-family:sans-serif;margin:24px;color:#222;max-width:1320px}
h1{font-size:22px;margin:0 0 4px}h2{font-size:17px;margin:28px 0 8px;border-bottom:1px solid #ccc}
table{border-collapse:collapse;font-size:13px}td,th{border:1px solid #ccc;padding:3px 8px;text-align:left}
th{background:#f0f0f0}td.num{text-align:right;font-variant-numeric:tabular-nums}
.pass{color:#1a7f37;font-weight:bold}.fail{color:#c62828;font-weight:bold}
.grid{display:flex;flex-wrap:wrap;gap:8px}.sheet figure{margin:0;width:320px}
.sheet figcaption{font-size:12px;margin-top:2px}.note{color:#8a5300}svg.plot{border:1px solid #ddd}
.verdict{font-size:16px;margin:8px 0})";

// Records on the video element whether the browser decoded the inlined MP4.
const char* const kVideoScript = R"(<script>
for (const v of document.querySelectorAll('video')) {
  const loaded = () => { v.dataset.state = 'loaded'; };
  if (v.readyState >= 2) loaded(); else v.addEventListener('loadeddata', loaded);
  v.addEventListener('error', () => { v.dataset.state = 'error'; });
}
</script>)";

std::string escape(const nlohmann::json& value) {
  if (value.is_string()) return xmlEscape(value.get<std::string>());
  if (value.is_null()) return "-";
  return xmlEscape(value.dump());
}

std::string numberText(double value, int decimals) {
  if (!std::isfinite(value)) return "-";
  char text[48];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}

void summarySection(const FitFolder& folder, std::ostringstream& html) {
  const nlohmann::json& fit = folder.fit;
  const nlohmann::json totals = fit.value("totals", nlohmann::json::object());
  const nlohmann::json ground = fit.value("ground", nlohmann::json::object());
  auto row = [&](const std::string& key, const std::string& value) {
    html << "<tr><th>" << key << "</th><td>" << value << "</td></tr>";
  };
  html << "<h2>Summary</h2><table class=\"summary\">";
  row("input", escape(fit.value("input", nlohmann::json())));
  row("model", escape(fit.value("model_name", nlohmann::json())) + " (" + xmlEscape(folder.model_path) + ")");
  row("layout", escape(fit.value("layout", nlohmann::json())));
  row("algorithm", escape(fit.value("algorithm", nlohmann::json())));
  row("frames", std::to_string(folder.qpos.rows()) + " at " + numberText(folder.fps, 3) + " frames/s (" +
                    numberText(folder.qpos.rows() / folder.fps, 2) + " s)");
  row("link-direction error", "mean " + numberText(totals.value("mean_link_angle_deg", NAN), 2) + " deg, median " +
                                  numberText(totals.value("median_link_angle_deg", NAN), 2) + " deg, max " +
                                  numberText(totals.value("max_link_angle_deg", NAN), 2) + " deg");
  row("fit speed", numberText(totals.value("frames_per_second", NAN), 0) + " frames/s");
  row("root scale", numberText(folder.keypoint_scale, 4) + " model m per keypoint m");
  row("floor", escape(ground.value("reason", nlohmann::json())));
  html << "</table>";
}

// fit.json's own check table (the fit's checks with its fitted keypoints); validate's when the
// fit ran with --no-checks.
std::vector<CheckSummary> fitChecks(const FitFolder& folder, bool* from_fit) {
  const nlohmann::json& physics = folder.fit.value("physics", nlohmann::json());
  *from_fit = physics.is_object() && physics.contains("checks");
  if (!*from_fit) return folder.validation.checks;
  std::vector<CheckSummary> checks;
  for (const nlohmann::json& c : physics["checks"]) {
    CheckSummary s;
    s.name = c.value("name", "");
    s.unit = c.value("unit", "");
    s.worst = c["worst"].is_number() ? c["worst"].get<double>() : NAN;
    s.worst_frame = c.value("worst_frame", -1);
    s.mean = c["mean"].is_number() ? c["mean"].get<double>() : NAN;
    s.tested = c.value("tested", "");
    s.value = c["value"].is_number() ? c["value"].get<double>() : NAN;
    s.threshold = c.value("threshold", 0.0);
    s.at_most = c.value("comparison", "<=") == "<=";
    s.pass = c.value("pass", true);
    s.detail = c.value("detail", "");
    checks.push_back(s);
  }
  return checks;
}

void checkSection(const std::vector<CheckSummary>& checks, bool from_fit, std::ostringstream& html) {
  int failed = 0;
  for (const CheckSummary& s : checks) failed += s.pass ? 0 : 1;
  html << "<h2>Physical checks</h2><p class=\"verdict\">"
       << (failed ? "<span class=\"fail\">" + std::to_string(failed) + " of " + std::to_string(checks.size()) +
                        " checks FAIL</span>"
                  : "<span class=\"pass\">all " + std::to_string(checks.size()) + " checks pass</span>")
       << (from_fit ? " (fit.json &quot;physics&quot;)" : " (kinefit validate on qpos.npy)") << "</p>";
  html << "<table class=\"checks\"><tr><th>check</th><th>unit</th><th>worst</th><th>frame</th><th>mean</th>"
          "<th>tested</th><th>threshold</th><th>result</th><th>detail</th></tr>";
  for (const CheckSummary& s : checks) {
    std::string unit;
    const double worst = displayValue(s, s.worst, &unit);
    const double mean = displayValue(s, s.mean, &unit);
    std::string tested_unit;
    const double value = s.tested == "ratio" ? s.value : displayValue(s, s.value, &tested_unit);
    const double threshold = s.tested == "ratio" ? s.threshold : displayValue(s, s.threshold, &tested_unit);
    html << "<tr><td>" << xmlEscape(s.name) << "</td><td>" << unit << "</td><td class=\"num\">" << numberText(worst, 3)
         << "</td><td class=\"num\">" << (s.worst_frame >= 0 ? std::to_string(s.worst_frame) : "-")
         << "</td><td class=\"num\">" << numberText(mean, 3) << "</td><td>" << xmlEscape(s.tested) << " "
         << numberText(value, 3) << "</td><td>" << (s.at_most ? "&lt;= " : "&gt;= ") << shortNumber(threshold, 4)
         << "</td><td class=\"" << (s.pass ? "pass\">pass" : "fail\">FAIL") << "</td><td>" << xmlEscape(s.detail)
         << "</td></tr>";
  }
  html << "</table>";
}

RenderOptions renderOptionsFor(const FitFolder& folder, int width, int height) {
  RenderOptions options;
  options.width = width;
  options.height = height;
  options.fps = folder.fps;
  options.keypoint_scale = folder.keypoint_scale;
  options.keypoint_offset_given = true;
  options.keypoint_offset = folder.root_shift + Eigen::Vector3d(0, 0, folder.ground_shift);
  return options;
}

const KeypointSequence* keypointsOf(const FitFolder& folder) {
  return folder.keypoints ? &folder.keypoints->keypoints : nullptr;
}

void sheetSection(const FitFolder& folder, const std::vector<SheetFrame>& sheet, bool quiet, std::ostream* progress,
                  std::ostringstream& html) {
  html << "<h2>Contact sheet</h2><p>Evenly spaced frames and each check's worst frame. Red: a geom in the floor or in "
          "another body; green: a foot on the floor; blue spheres and yellow lines: the keypoints and their links, "
          "placed as the fit placed them.</p><div class=\"grid sheet\">";
  Renderer renderer(*folder.model, folder.qpos, keypointsOf(folder), renderOptionsFor(folder, 320, 240));
  Progress bar("report frames", static_cast<int>(sheet.size()), quiet || !progress, progress ? *progress : std::cerr);
  Image image;
  for (size_t i = 0; i < sheet.size(); ++i) {
    renderer.draw(sheet[i].frame, &image);
    html << "<figure><img width=\"320\" height=\"240\" alt=\"frame " << sheet[i].frame
         << "\" src=\"data:image/png;base64," << base64Encode(encodePng(image)) << "\"><figcaption>"
         << xmlEscape(sheet[i].caption) << "</figcaption></figure>";
    bar.update(static_cast<int>(i + 1));
  }
  bar.finish();
  html << "</div>";
}

void plotSection(const FitFolder& folder, std::ostringstream& html) {
  html << "<h2>Link directions and contacts</h2><div class=\"grid\">";
  for (const std::string& svg : {linkErrorPlot(folder), penetrationPlot(folder), footHeightPlot(folder),
                                 skatingPlot(folder), footContactTimeline(folder)}) {
    if (!svg.empty()) html << svg;
  }
  html << "</div><h2>Joint angles</h2><p>Each joint over time; the shaded band is its range in the model.</p>"
          "<div class=\"grid\">";
  for (const std::string& svg : jointAnglePlots(folder)) html << svg;
  html << "</div>";
}

// The folder's render.mp4 when it is newer than qpos.npy (a video of this fit, not an earlier one).
bool freshVideo(const fs::path& video, const fs::path& qpos) {
  std::error_code error;
  return fs::exists(video) && fs::last_write_time(video, error) >= fs::last_write_time(qpos, error);
}

}  // namespace
}  // namespace kinefit::internal

namespace kinefit {

ReportSummary writeFitReport(const std::string& fit_dir, const ReportOptions& options, std::ostream* progress) {
  using namespace internal;
  const fs::path root(fit_dir);
  ReportSummary summary;
  summary.path = options.out.empty() ? (root / "report.html").string() : options.out;
  const fs::path parent = fs::path(summary.path).parent_path().empty() ? fs::path(".") : fs::path(summary.path).parent_path();
  const FitFolder folder = readFitFolder(fit_dir);
  if (!fs::is_directory(parent)) throw Error("report: " + summary.path + ": the folder " + parent.string() + " does not exist");
  summary.frames = static_cast<int>(folder.qpos.rows());
  summary.notes = folder.notes;
  const fs::path video = root / "render.mp4";
  if (options.video) {
    RenderOutput output;
    output.out = video.string();
    output.quiet = options.quiet;
    renderTrajectory(*folder.model, folder.qpos, keypointsOf(folder), renderOptionsFor(folder, 640, 480), output,
                     progress);
  }
  bool from_fit = false;
  const std::vector<CheckSummary> checks = fitChecks(folder, &from_fit);

  std::ostringstream html;
  html << "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>kinefit report: "
       << xmlEscape(folder.fit.value("input", fit_dir)) << "</title><style>" << kStyle << "</style></head><body>";
  html << "<h1>kinefit report</h1><p>" << xmlEscape(fs::absolute(root).lexically_normal().string()) << " &middot; kinefit "
       << escape(folder.fit.value("kinefit_version", nlohmann::json())) << "</p>";
  summarySection(folder, html);
  checkSection(checks, from_fit, html);
  if (freshVideo(video, root / "qpos.npy")) {
    std::ifstream in(video, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    html << "<h2>Video</h2><video controls loop muted autoplay playsinline width=\"640\" height=\"480\" "
            "src=\"data:video/mp4;base64,"
         << base64Encode(bytes) << "\"></video>";
    summary.video = true;
  } else if (fs::exists(video)) {
    summary.notes.push_back("render.mp4 is older than qpos.npy: not inlined (kinefit report --video renders it again)");
  }
  if (options.frames) {
    const std::vector<SheetFrame> sheet = sheetFrames(checks, summary.frames, options.sheet_frames);
    sheetSection(folder, sheet, options.quiet, progress, html);
    summary.sheet_images = static_cast<int>(sheet.size());
  }
  plotSection(folder, html);
  if (!summary.notes.empty()) {
    html << "<h2>Notes</h2><ul>";
    for (const std::string& note : summary.notes) html << "<li class=\"note\">" << xmlEscape(note) << "</li>";
    html << "</ul>";
  }
  if (summary.video) html << kVideoScript;
  html << "</body></html>\n";
  writeFileAtomically(summary.path, html.str());
  return summary;
}

}  // namespace kinefit
