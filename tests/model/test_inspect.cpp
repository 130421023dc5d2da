// The `kinefit inspect` report (src/inspect.hpp).
#include <fstream>
#include <string>

#include "model/inspect.hpp"
#include "model/layout.hpp"
#include "model/model.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

// The report line that contains part, or "" if none does.
std::string lineWith(const std::string& text, const std::string& part) {
  const size_t at = text.find(part);
  if (at == std::string::npos) return "";
  const size_t begin = text.rfind('\n', at);
  const size_t end = text.find('\n', at);
  return text.substr(begin == std::string::npos ? 0 : begin + 1,
                     (end == std::string::npos ? text.size() : end) - (begin == std::string::npos ? 0 : begin + 1));
}

class InspectTest : public test::MujocoFixture {
 protected:
  void SetUp() override {
    test::MujocoFixture::SetUp();
    path_ = test::repoPath("mjcf/kinepose_imvip22.xml");
    mj_ = loadMjcf(path_);
  }
  std::string path_;
  std::shared_ptr<const mjModel> mj_;
};

TEST_F(InspectTest, ReportNamesTheModelAndItsSizes) {
  const std::string report = describeModel(mj_.get(), path_, nullptr);
  EXPECT_TRUE(contains(report, "kinepose_imvip22")) << report;
  EXPECT_TRUE(contains(report, path_)) << report;
  EXPECT_TRUE(contains(report, "nq 35")) << report;
  EXPECT_TRUE(contains(report, "nv 34")) << report;
  EXPECT_FALSE(contains(report, "layout ")) << "no layout section without a layout:\n" << report;
}

TEST_F(InspectTest, ReportListsJointsWithRangesInDegrees) {
  const std::string report = describeModel(mj_.get(), path_, nullptr);
  // KneeR_y: range 0 .. 2.4 rad = 0 .. 137.51 deg.
  const std::string knee = lineWith(report, "KneeR_y");
  EXPECT_TRUE(contains(knee, "hinge")) << knee;
  EXPECT_TRUE(contains(knee, "KneeR ")) << "its body: " << knee;
  EXPECT_TRUE(contains(knee, "137.5")) << knee;
  EXPECT_TRUE(contains(knee, "0.0")) << knee;
  // HipR_x: -2.16 .. 0.59 rad = -123.8 .. 33.8 deg.
  const std::string hip = lineWith(report, "HipR_x");
  EXPECT_TRUE(contains(hip, "-123.8")) << hip;
  EXPECT_TRUE(contains(hip, "33.8")) << hip;
  const std::string root = lineWith(report, "root ");
  EXPECT_TRUE(contains(root, "free")) << root;
  for (const char* joint : {"HipR_z", "ShoulderL_x", "ElbowR_z", "Neck_y"})
    EXPECT_TRUE(contains(report, joint)) << joint << " missing from\n" << report;
}

TEST_F(InspectTest, ReportListsSitesWithTheirBodies) {
  const std::string report = describeModel(mj_.get(), path_, nullptr);
  EXPECT_TRUE(contains(report, "sites (body):")) << report;
  for (const char* site : {"Pelvis (Pelvis)", "HipR (HipR)", "WristR (WristR)", "Head (Head)"})
    EXPECT_TRUE(contains(report, site)) << site << " missing from\n" << report;
}

TEST_F(InspectTest, ReportWithTheH36m17LayoutShowsTheMapping) {
  const Layout layout = readLayout(test::repoPath("models/h36m17.xml"));
  const std::string report = describeModel(mj_.get(), path_, &layout);
  EXPECT_TRUE(contains(report, "layout h36m17")) << report;
  EXPECT_TRUE(contains(report, "17 keypoints")) << report;
  EXPECT_TRUE(contains(report, "mapping 'kinepose_imvip22'")) << report;
  EXPECT_FALSE(contains(report, "mapping 'kinefit_humanoid'")) << "only the model's own mapping:\n" << report;
  EXPECT_TRUE(contains(report, "nose -> not mapped")) << report;
  EXPECT_TRUE(contains(report, "thorax -> site Neck")) << report;
  EXPECT_TRUE(contains(report, "pelvis -> spine  (sites Pelvis -> SpineLow)")) << report;
  EXPECT_TRUE(contains(report, "all names resolve")) << report;
  EXPECT_FALSE(contains(report, "MISSING")) << report;
}

TEST_F(InspectTest, ReportWithALayoutNamingAMissingSiteSaysMissing) {
  const std::string dir = test::makeTempDir();
  const std::string layout_path = dir + "/missing_site.xml";
  std::ofstream(layout_path) << "<layout name=\"bad_sites\">\n"
                                "  <keypoint name=\"pelvis\"/>\n"
                                "  <keypoint name=\"hip_r\"/>\n"
                                "  <mapping model=\"kinepose_imvip22\" root=\"pelvis\">\n"
                                "    <site keypoint=\"pelvis\" site=\"Pelvis\"/>\n"
                                "    <site keypoint=\"hip_r\" site=\"NoSuchSite\"/>\n"
                                "    <local from=\"pelvis\" to=\"hip_r\"/>\n"
                                "  </mapping>\n"
                                "</layout>\n";
  const Layout layout = readLayout(layout_path);
  const std::string report = describeModel(mj_.get(), path_, &layout);
  EXPECT_TRUE(contains(lineWith(report, "hip_r -> site NoSuchSite"), "MISSING")) << report;
  EXPECT_TRUE(contains(lineWith(report, "(sites Pelvis -> NoSuchSite)"), "MISSING")) << report;
  EXPECT_FALSE(contains(lineWith(report, "pelvis -> site Pelvis"), "MISSING")) << report;
  EXPECT_TRUE(contains(report, "names missing")) << report;
  EXPECT_FALSE(contains(report, "all names resolve")) << report;
}

TEST_F(InspectTest, ReportForAModelNoMappingNamesListsEveryMapping) {
  const std::string scene = test::repoPath("mjcf/scene.xml");
  const auto scene_mj = loadMjcf(scene);
  const Layout layout = readLayout(test::repoPath("models/h36m17.xml"));
  const std::string report = describeModel(scene_mj.get(), scene, &layout);
  EXPECT_TRUE(contains(report, "no mapping is written for model 'kinefit_scene'")) << report;
  EXPECT_TRUE(contains(report, "mapping 'kinefit_humanoid'")) << report;
  EXPECT_TRUE(contains(report, "mapping 'kinepose_imvip22'")) << report;
}

}  // namespace
}  // namespace kinefit::internal
