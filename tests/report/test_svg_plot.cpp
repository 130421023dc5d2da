// The SVG plots (src/report/svg_plot.cpp): well-formed elements that hold every value, gaps at
// NaN, bands, threshold lines, bars and timelines; round axis ticks.
#include <gtest/gtest.h>

#include <cmath>

#include "kinefit/report.hpp"
#include "report/svg_plot.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

int count(const std::string& text, const std::string& part) {
  int n = 0;
  for (size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

TEST(SvgPlot, TicksAreRoundAndCoverTheRange) {
  EXPECT_EQ(niceTicks(0, 10, 5), std::vector<double>({0, 2, 4, 6, 8, 10}));
  const std::vector<double> ticks = niceTicks(-0.3, 0.7, 4), expected = {-0.2, 0, 0.2, 0.4, 0.6};
  ASSERT_EQ(ticks.size(), expected.size());
  for (size_t i = 0; i < ticks.size(); ++i) EXPECT_NEAR(ticks[i], expected[i], 1e-12);
  EXPECT_EQ(shortNumber(0.25), "0.25");
  EXPECT_EQ(xmlEscape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
}

TEST(SvgPlot, ALinePlotBreaksAtGapsAndDrawsItsBandAndThreshold) {
  LinePlot plot;
  plot.title = "knee <r>";
  plot.unit = "deg";
  plot.x_step = 0.5;
  plot.series.push_back({"angle", {1, 2, 3, NAN, 5, 6}, "#123456"});
  plot.bands.push_back({-5, 135, "range"});
  plot.lines.push_back({10, "limit"});
  const std::string svg = svgLinePlot(plot);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_EQ(svg.substr(svg.size() - 6), "</svg>");
  EXPECT_EQ(count(svg, "<polyline"), 2) << "one line either side of the gap";
  EXPECT_EQ(count(svg, "class=\"band\""), 1);
  EXPECT_EQ(count(svg, "stroke-dasharray"), 1);
  EXPECT_TRUE(contains(svg, "knee &lt;r&gt;"));
  EXPECT_TRUE(contains(svg, ">100<")) << "the axis reaches up to the band's top";
  EXPECT_EQ(svg, svgLinePlot(plot));
}

TEST(SvgPlot, BarsAndTimelinesHaveOneShapePerValueOrRun) {
  BarChart chart;
  chart.labels = {"pelvis", "femur_r", "tibia_r"};
  chart.values = {1.5, 3.0, NAN};
  const std::string bars = svgBarChart(chart);
  EXPECT_EQ(count(bars, "class=\"bar\""), 2);
  EXPECT_TRUE(contains(bars, "femur_r"));
  Timeline timeline;
  timeline.rows = {"heel_l", "heel_r"};
  timeline.on = {{1, 1, 0, 1}, {0, 0, 0, 0}};
  EXPECT_EQ(count(svgTimeline(timeline), "class=\"on\""), 2);
}

}  // namespace
}  // namespace kinefit::internal
