#include "report/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "kinefit/report.hpp"

namespace kinefit::internal {

std::string xmlEscape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string shortNumber(double value, int digits) {
  if (!std::isfinite(value)) return "n/a";
  if (std::abs(value) < 1e-12) return "0";
  char text[48];
  std::snprintf(text, sizeof text, "%.*g", digits, value);
  return text;
}

std::vector<double> niceTicks(double low, double high, int count) {
  if (!(high > low)) return {low};
  const double raw = (high - low) / std::max(1, count);
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  // The step of 1, 2, 5 or 10 times the power nearest the raw step (on a log scale).
  double step = power;
  for (double factor : {2.0, 5.0, 10.0}) {
    if (std::abs(std::log(factor * power / raw)) < std::abs(std::log(step / raw))) step = factor * power;
  }
  std::vector<double> ticks;
  for (long i = static_cast<long>(std::ceil(low / step - 1e-9)); i * step <= high + 1e-9 * step; ++i) ticks.push_back(i * step);
  return ticks;
}

namespace {

// The frame of every chart: margins, the plotting area and the mapping from data to pixels.
struct Frame {
  double left = 56, right = 12, top = 26, bottom = 34;
  int width = 640, height = 220;
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  double px(double x) const { return left + (x - x0) / (x1 - x0) * (width - left - right); }
  double py(double y) const { return height - bottom - (y - y0) / (y1 - y0) * (height - top - bottom); }
};

std::string fmt(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f", v);
  return text;
}

std::string svgOpen(int width, int height, const std::string& title) {
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" width=\"" << width << "\" height=\"" << height
    << "\" viewBox=\"0 0 " << width << " " << height << "\" font-family=\"sans-serif\" font-size=\"11\">"
    << "<title>" << xmlEscape(title) << "</title><rect width=\"" << width << "\" height=\"" << height
    << "\" fill=\"#ffffff\"/><text x=\"8\" y=\"16\" font-size=\"13\" font-weight=\"bold\">" << xmlEscape(title)
    << "</text>";
  return s.str();
}

void axes(const Frame& f, const std::string& x_label, const std::string& unit, std::ostringstream& s) {
  for (double t : niceTicks(f.y0, f.y1, 4)) {
    s << "<line x1=\"" << fmt(f.left) << "\" x2=\"" << fmt(f.width - f.right) << "\" y1=\"" << fmt(f.py(t))
      << "\" y2=\"" << fmt(f.py(t)) << "\" stroke=\"#e4e4e4\"/><text x=\"" << fmt(f.left - 4) << "\" y=\""
      << fmt(f.py(t) + 4) << "\" text-anchor=\"end\">" << shortNumber(t) << "</text>";
  }
  for (double t : niceTicks(f.x0, f.x1, 6)) {
    s << "<line x1=\"" << fmt(f.px(t)) << "\" x2=\"" << fmt(f.px(t)) << "\" y1=\"" << fmt(f.height - f.bottom)
      << "\" y2=\"" << fmt(f.height - f.bottom + 4) << "\" stroke=\"#555\"/><text x=\"" << fmt(f.px(t)) << "\" y=\""
      << fmt(f.height - f.bottom + 15) << "\" text-anchor=\"middle\">" << shortNumber(t) << "</text>";
  }
  s << "<rect x=\"" << fmt(f.left) << "\" y=\"" << fmt(f.top) << "\" width=\"" << fmt(f.width - f.left - f.right)
    << "\" height=\"" << fmt(f.height - f.top - f.bottom) << "\" fill=\"none\" stroke=\"#555\"/>";
  s << "<text x=\"" << fmt(f.width - f.right) << "\" y=\"" << f.height - 4 << "\" text-anchor=\"end\">"
    << xmlEscape(x_label) << "</text>";
  if (!unit.empty()) {
    s << "<text x=\"" << fmt(f.left) << "\" y=\"" << fmt(f.top - 4) << "\" text-anchor=\"start\" fill=\"#555\">["
      << xmlEscape(unit) << "]</text>";
  }
}

}  // namespace
}  // namespace kinefit::internal

namespace kinefit {

std::string svgLinePlot(const LinePlot& plot) {
  using namespace internal;
  Frame f;
  f.width = plot.width;
  f.height = plot.height;
  size_t samples = 0;
  double low = INFINITY, high = -INFINITY;
  for (const PlotSeries& series : plot.series) {
    samples = std::max(samples, series.values.size());
    for (double v : series.values) {
      if (std::isfinite(v)) low = std::min(low, v), high = std::max(high, v);
    }
  }
  for (const PlotBand& band : plot.bands) low = std::min(low, band.low), high = std::max(high, band.high);
  for (const PlotLine& line : plot.lines) low = std::min(low, line.value), high = std::max(high, line.value);
  if (!std::isfinite(low)) low = 0, high = 1;
  if (high - low < 1e-12) low -= 0.5, high += 0.5;
  const double pad = 0.05 * (high - low);
  f.y0 = low - pad;
  f.y1 = high + pad;
  f.x0 = 0;
  f.x1 = std::max(1.0, static_cast<double>(samples > 1 ? samples - 1 : 1)) * plot.x_step;

  std::ostringstream s;
  s << svgOpen(f.width, f.height, plot.title);
  for (const PlotBand& band : plot.bands) {
    s << "<rect class=\"band\" x=\"" << fmt(f.left) << "\" y=\"" << fmt(f.py(band.high)) << "\" width=\""
      << fmt(f.width - f.left - f.right) << "\" height=\"" << fmt(f.py(band.low) - f.py(band.high))
      << "\" fill=\"#cfe3f5\" fill-opacity=\"0.6\"><title>" << xmlEscape(band.label) << "</title></rect>";
  }
  axes(f, plot.x_label, plot.unit, s);
  for (const PlotLine& line : plot.lines) {
    s << "<line x1=\"" << fmt(f.left) << "\" x2=\"" << fmt(f.width - f.right) << "\" y1=\"" << fmt(f.py(line.value))
      << "\" y2=\"" << fmt(f.py(line.value)) << "\" stroke=\"#d62728\" stroke-dasharray=\"5,4\"/><text x=\""
      << fmt(f.width - f.right - 4) << "\" y=\"" << fmt(f.py(line.value) - 3) << "\" text-anchor=\"end\" fill=\"#d62728\">"
      << xmlEscape(line.label) << "</text>";
  }
  double legend_x = std::max(f.left + 120, 24 + 7.5 * plot.title.size());  // right of the title
  for (const PlotSeries& series : plot.series) {
    // One polyline per run of finite values; a single isolated value is a dot.
    std::string points;
    int run = 0;
    auto flush = [&] {
      if (run > 1) {
        s << "<polyline class=\"series\" fill=\"none\" stroke=\"" << series.colour << "\" stroke-width=\"1.5\" points=\""
          << points << "\"/>";
      } else if (run == 1) {
        const size_t comma = points.find(',');
        s << "<circle cx=\"" << points.substr(0, comma) << "\" cy=\"" << points.substr(comma + 1, points.size() - comma - 2)
          << "\" r=\"2\" fill=\"" << series.colour << "\"/>";
      }
      points.clear();
      run = 0;
    };
    for (size_t i = 0; i < series.values.size(); ++i) {
      if (!std::isfinite(series.values[i])) {
        flush();
        continue;
      }
      points += fmt(f.px(i * plot.x_step)) + "," + fmt(f.py(series.values[i])) + " ";
      ++run;
    }
    flush();
    if (plot.series.size() > 1 || !series.label.empty()) {
      s << "<rect x=\"" << fmt(legend_x) << "\" y=\"8\" width=\"10\" height=\"10\" fill=\"" << series.colour
        << "\"/><text x=\"" << fmt(legend_x + 14) << "\" y=\"17\">" << xmlEscape(series.label) << "</text>";
      legend_x += 24 + 6.5 * series.label.size();
    }
  }
  s << "</svg>";
  return s.str();
}

std::string svgBarChart(const BarChart& chart) {
  using namespace internal;
  const double row = 18, label_width = 150;
  Frame f;
  f.left = label_width;
  f.right = 60;
  f.top = 26;
  f.bottom = 30;
  f.width = chart.width;
  f.height = static_cast<int>(f.top + f.bottom + row * chart.labels.size());
  double high = 0;
  for (double v : chart.values) {
    if (std::isfinite(v)) high = std::max(high, v);
  }
  f.x0 = 0;
  f.x1 = high > 0 ? high * 1.05 : 1;
  f.y0 = 0;
  f.y1 = 1;
  std::ostringstream s;
  s << svgOpen(f.width, f.height, chart.title);
  for (double t : niceTicks(f.x0, f.x1, 5)) {
    s << "<line x1=\"" << fmt(f.px(t)) << "\" x2=\"" << fmt(f.px(t)) << "\" y1=\"" << fmt(f.top) << "\" y2=\""
      << fmt(f.height - f.bottom) << "\" stroke=\"#e4e4e4\"/><text x=\"" << fmt(f.px(t)) << "\" y=\""
      << fmt(f.height - f.bottom + 14) << "\" text-anchor=\"middle\">" << shortNumber(t) << "</text>";
  }
  for (size_t i = 0; i < chart.labels.size(); ++i) {
    const double y = f.top + row * i;
    const double v = i < chart.values.size() ? chart.values[i] : NAN;
    s << "<text x=\"" << fmt(label_width - 6) << "\" y=\"" << fmt(y + 13) << "\" text-anchor=\"end\">"
      << xmlEscape(chart.labels[i]) << "</text>";
    if (std::isfinite(v)) {
      s << "<rect class=\"bar\" x=\"" << fmt(f.px(0)) << "\" y=\"" << fmt(y + 3) << "\" width=\""
        << fmt(f.px(v) - f.px(0)) << "\" height=\"" << fmt(row - 6) << "\" fill=\"" << chart.colour
        << "\"/><text x=\"" << fmt(f.px(v) + 4) << "\" y=\"" << fmt(y + 13) << "\">" << shortNumber(v) << "</text>";
    }
  }
  s << "<text x=\"" << fmt(f.width - 4) << "\" y=\"" << f.height - 4 << "\" text-anchor=\"end\">"
    << xmlEscape(chart.unit) << "</text></svg>";
  return s.str();
}

std::string svgTimeline(const Timeline& timeline) {
  using namespace internal;
  const double row = 16;
  Frame f;
  f.left = 110;
  f.width = timeline.width;
  f.height = static_cast<int>(f.top + f.bottom + row * timeline.rows.size());
  size_t samples = 0;
  for (const auto& on : timeline.on) samples = std::max(samples, on.size());
  f.x0 = 0;
  f.x1 = std::max<size_t>(samples, 1) * timeline.x_step;
  std::ostringstream s;
  s << svgOpen(f.width, f.height, timeline.title);
  for (double t : niceTicks(f.x0, f.x1, 6)) {
    s << "<line x1=\"" << fmt(f.px(t)) << "\" x2=\"" << fmt(f.px(t)) << "\" y1=\"" << fmt(f.top) << "\" y2=\""
      << fmt(f.height - f.bottom + 4) << "\" stroke=\"#e4e4e4\"/><text x=\"" << fmt(f.px(t)) << "\" y=\""
      << fmt(f.height - f.bottom + 15) << "\" text-anchor=\"middle\">" << shortNumber(t) << "</text>";
  }
  for (size_t r = 0; r < timeline.rows.size(); ++r) {
    const double y = f.top + row * r;
    s << "<text x=\"" << fmt(f.left - 6) << "\" y=\"" << fmt(y + 12) << "\" text-anchor=\"end\">"
      << xmlEscape(timeline.rows[r]) << "</text>";
    const std::vector<char>& on = r < timeline.on.size() ? timeline.on[r] : std::vector<char>();
    // One rectangle per run of "on" samples; sample i covers [i, i + 1) steps.
    for (size_t i = 0; i < on.size();) {
      if (!on[i]) {
        ++i;
        continue;
      }
      size_t j = i;
      while (j < on.size() && on[j]) ++j;
      s << "<rect class=\"on\" x=\"" << fmt(f.px(i * timeline.x_step)) << "\" y=\"" << fmt(y + 2) << "\" width=\""
        << fmt(std::max(1.0, f.px(j * timeline.x_step) - f.px(i * timeline.x_step))) << "\" height=\""
        << fmt(row - 4) << "\" fill=\"" << timeline.colour << "\"/>";
      i = j;
    }
  }
  s << "<rect x=\"" << fmt(f.left) << "\" y=\"" << fmt(f.top) << "\" width=\"" << fmt(f.width - f.left - f.right)
    << "\" height=\"" << fmt(f.height - f.top - f.bottom) << "\" fill=\"none\" stroke=\"#555\"/><text x=\""
    << fmt(f.width - f.right) << "\" y=\"" << f.height - 4 << "\" text-anchor=\"end\">" << xmlEscape(timeline.x_label)
    << "</text></svg>";
  return s.str();
}

}  // namespace kinefit
