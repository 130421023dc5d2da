// report.html (src/report/report_page.cpp): the contact sheet's frames, and a whole report of a
// fit folder that holds its plots, images and video inline and names no external resource.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "kinefit/kinefit.hpp"
#include "kinefit/report.hpp"
#include "report/report_page.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace fs = std::filesystem;
namespace {

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

int count(const std::string& text, const std::string& part) {
  int n = 0;
  for (size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

TEST(ReportPage, TheSheetHasEvenlySpacedFramesThenEachWorstFrameOnce) {
  CheckSummary floor;
  floor.name = "floor_penetration";
  floor.unit = "m";
  floor.worst = 0.0123;
  floor.worst_frame = 7;
  floor.pass = false;
  CheckSummary self = floor;
  self.name = "self_penetration";
  self.worst_frame = 0;  // already on the sheet: its caption grows
  CheckSummary range = floor;
  range.name = "joint_range";
  range.pass = true;  // passing and not one of the contact checks: not shown
  range.worst_frame = 3;
  const std::vector<SheetFrame> sheet = sheetFrames({floor, self, range}, 11, 3);
  ASSERT_EQ(sheet.size(), 4u);
  EXPECT_EQ(sheet[0].frame, 0);
  EXPECT_EQ(sheet[1].frame, 5);
  EXPECT_EQ(sheet[2].frame, 10);
  EXPECT_EQ(sheet[3].frame, 7);
  EXPECT_TRUE(contains(sheet[3].caption, "worst floor_penetration: 12.3 mm (frame 7) FAIL")) << sheet[3].caption;
  EXPECT_TRUE(contains(sheet[0].caption, "self_penetration")) << sheet[0].caption;
}

class ReportTest : public test::MujocoFixture {};

TEST_F(ReportTest, AFitFolderGivesOneSelfContainedPage) {
  const std::string dir = test::makeTempDir();
  SynthCommand synth;
  synth.out = dir + "/synth";
  synth.model = test::repoPath("mjcf/scene.xml");
  synth.frames = 20;
  synth.quiet = true;
  std::ostringstream ignored;
  ASSERT_EQ(runSynth(synth, ignored, ignored), 0);
  const kinefit::Model model = kinefit::Model::load(test::repoPath("mjcf/scene.xml"), "h36m17");
  const KeypointInput input = readKeypoints(model, dir + "/synth/keypoints.csv");
  FitOptions options;
  options.record = {{"keypoints", dir + "/synth/keypoints.csv"}};
  writeFitOutputs(dir + "/fit", fit(model, input.keypoints, options));

  ReportOptions report;
  report.quiet = true;
  report.sheet_frames = 2;
  const ReportSummary summary = writeFitReport(dir + "/fit", report);
  EXPECT_EQ(summary.path, dir + "/fit/report.html");
  EXPECT_EQ(summary.frames, 20);
  EXPECT_GE(summary.sheet_images, 2);
  EXPECT_FALSE(summary.video);
  const std::string html = readText(summary.path);
  EXPECT_EQ(count(html, "<img "), summary.sheet_images);
  EXPECT_EQ(count(html, "src=\"data:image/png;base64,"), summary.sheet_images);
  // The contact plots plus one per hinge of the humanoid.
  EXPECT_GT(count(html, "<svg"), 5 + 20);
  EXPECT_TRUE(contains(html, "Link-direction error per frame"));
  EXPECT_TRUE(contains(html, "lumbar_flexion"));
  EXPECT_TRUE(contains(html, "floor_penetration"));
  for (const char* external : {"src=\"http", "href=\"http", "url(http", "src=\"//", "<link"}) {
    EXPECT_FALSE(contains(html, external)) << external;
  }
  // Without its keypoints the page says so and still has the rest.
  fs::remove(dir + "/synth/keypoints.csv");
  report.frames = false;
  const ReportSummary bare = writeFitReport(dir + "/fit", report);
  ASSERT_EQ(bare.notes.size(), 1u);
  EXPECT_TRUE(contains(bare.notes[0], "not found from here")) << bare.notes[0];
  EXPECT_FALSE(contains(readText(bare.path), "Link-direction error per frame"));
}

TEST_F(ReportTest, AFolderThatIsNotAFitIsOneClearError) {
  const std::string dir = test::makeTempDir();
  EXPECT_TRUE(contains(errorOf([&] { writeFitReport(dir); }), "has no fit.json"));
  std::ofstream(dir + "/fit.json") << "{";
  std::ofstream(dir + "/qpos.npy") << "x";
  EXPECT_TRUE(contains(errorOf([&] { writeFitReport(dir); }), "is not JSON"));
  EXPECT_FALSE(fs::exists(dir + "/report.html"));
}

}  // namespace
}  // namespace kinefit::internal
