// Virtual keypoints (src/virtual_keypoints.hpp): computed from their sources frame by frame, and
// the shipped coco17 / body25 layouts, whose pelvis, thorax or head centre are virtual, fit
// motions the models generated.
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <tuple>

#include "kinefit/error.hpp"
#include "model/layout.hpp"
#include "eval/metrics.hpp"
#include "solve/sequence_fit.hpp"
#include "eval/synthetic.hpp"
#include "test_support.hpp"
#include "model/virtual_keypoints.hpp"

namespace kinefit::internal {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Keypoints a, b, c read from files; m = mean(a, b), w = (3a + c) / 4, mm = mean(m, c).
Layout smallLayout() {
  const std::string path = test::makeTempDir() + "/virtual.xml";
  std::ofstream(path) << "<layout name=\"virtual\">\n"
                         "  <keypoint name=\"a\"/>\n"
                         "  <keypoint name=\"b\"/>\n"
                         "  <keypoint name=\"c\"/>\n"
                         "  <virtual name=\"m\" mean=\"a b\"/>\n"
                         "  <virtual name=\"w\" mean=\"a c\" weights=\"3 1\"/>\n"
                         "  <virtual name=\"mm\" mean=\"m c\"/>\n"
                         "  <mapping model=\"x\" root=\"m\">\n"
                         "    <site keypoint=\"m\" site=\"sm\"/>\n"
                         "    <site keypoint=\"c\" site=\"sc\"/>\n"
                         "    <local from=\"m\" to=\"c\"/>\n"
                         "  </mapping>\n"
                         "</layout>\n";
  return readLayout(path);
}

// Two frames of a, b, c: frame 0 at (1,0,0), (3,0,0), (0,4,0); frame 1 the same shifted by z=1.
KeypointSequence twoFrames() {
  KeypointSequence s;
  s.frames = 2;
  s.keypoints = 3;
  s.source = "test.npy";
  s.xyz = {1, 0, 0, 3, 0, 0, 0, 4, 0, 1, 0, 1, 3, 0, 1, 0, 4, 1};
  return s;
}

TEST(VirtualKeypointsTest, AreAppendedAsMeansAndWeightedMeansOfTheirSources) {
  const Layout layout = smallLayout();
  KeypointSequence s = twoFrames();
  addVirtualKeypoints(layout, s);
  ASSERT_EQ(s.keypoints, 6);
  ASSERT_EQ(s.xyz.size(), 2u * 6 * 3);
  EXPECT_TRUE(s.confidence.empty()) << "no confidences in, none out";
  EXPECT_EQ(s.point(0, 0), Eigen::Vector3d(1, 0, 0)) << "input keypoints keep their place";
  EXPECT_EQ(s.point(0, 2), Eigen::Vector3d(0, 4, 0));
  EXPECT_EQ(s.point(0, 3), Eigen::Vector3d(2, 0, 0)) << "m = (a + b) / 2";
  EXPECT_TRUE(s.point(0, 4).isApprox(Eigen::Vector3d(0.75, 1, 0))) << "w = (3a + c) / 4";
  EXPECT_TRUE(s.point(0, 5).isApprox(Eigen::Vector3d(1, 2, 0))) << "mm = (m + c) / 2, m computed first";
  EXPECT_TRUE(s.point(1, 3).isApprox(Eigen::Vector3d(2, 0, 1)));
}

TEST(VirtualKeypointsTest, AVirtualKeypointIsMissingWhenAnySourceIsMissing) {
  const Layout layout = smallLayout();
  KeypointSequence s = twoFrames();
  s.point(1, 1).x() = kNaN;  // b in frame 1
  addVirtualKeypoints(layout, s);
  EXPECT_TRUE(s.present(0, 3));
  EXPECT_FALSE(s.present(1, 3)) << "m needs b";
  EXPECT_TRUE(s.present(1, 4)) << "w does not use b";
  EXPECT_FALSE(s.present(1, 5)) << "mm needs m";
}

TEST(VirtualKeypointsTest, ConfidenceIsTheSmallestOfTheSources) {
  const Layout layout = smallLayout();
  KeypointSequence s = twoFrames();
  s.confidence = {0.9, 0.5, 0.7, 1.0, 0.2, 0.0};
  s.point(1, 2).setConstant(kNaN);  // c missing in frame 1, with confidence 0 as readers set it
  addVirtualKeypoints(layout, s);
  ASSERT_EQ(s.confidence.size(), 12u);
  EXPECT_DOUBLE_EQ(s.confidence[3], 0.5);  // m = min(a, b)
  EXPECT_DOUBLE_EQ(s.confidence[4], 0.7);  // w = min(a, c)
  EXPECT_DOUBLE_EQ(s.confidence[5], 0.5);  // mm = min(m, c)
  EXPECT_DOUBLE_EQ(s.confidence[6 + 3], 0.2);
  EXPECT_DOUBLE_EQ(s.confidence[6 + 4], 0.0) << "missing (c is missing in frame 1)";
  EXPECT_FALSE(s.present(1, 4));
}

TEST(VirtualKeypointsTest, ASequenceWithoutExactlyTheInputKeypointsIsAnErrorNamingItsFile) {
  const Layout layout = smallLayout();
  KeypointSequence s = twoFrames();
  addVirtualKeypoints(layout, s);
  const std::string message = errorOf([&] { addVirtualKeypoints(layout, s); });
  EXPECT_TRUE(contains(message, "test.npy")) << message;
  EXPECT_TRUE(contains(message, "holds 6 keypoints")) << message;
  EXPECT_TRUE(contains(message, "3 read from files, 3 virtual")) << message;
}

TEST(VirtualKeypointsTest, DropVirtualKeypointsUndoesAddVirtualKeypoints) {
  const Layout layout = smallLayout();
  KeypointSequence s = twoFrames();
  s.confidence = {0.9, 0.5, 0.7, 1.0, 1.0, 0.2};
  const KeypointSequence original = s;
  addVirtualKeypoints(layout, s);
  dropVirtualKeypoints(layout, s);
  EXPECT_EQ(s.keypoints, 3);
  EXPECT_EQ(s.xyz, original.xyz);
  EXPECT_EQ(s.confidence, original.confidence);
  EXPECT_THROW(dropVirtualKeypoints(layout, s), Error) << "already without virtual keypoints";
}

TEST(VirtualKeypointsTest, ALayoutWithoutVirtualKeypointsLeavesTheSequenceAsItIs) {
  const Layout layout = readLayout(test::repoPath("models/h36m17.xml"));
  KeypointSequence s;
  s.frames = 1;
  s.keypoints = 17;
  s.xyz.assign(17 * 3, 0.5);
  addVirtualKeypoints(layout, s);
  EXPECT_EQ(s.keypoints, 17);
  EXPECT_EQ(s.xyz.size(), 17u * 3);
}

// The estimator sees only the input keypoints; the virtual ones are computed from them, as
// they are for a real file (the synthetic thorax is the thorax site, the computed one the
// shoulders' midpoint, which differs once the clavicles move).
double recoveredError(const std::string& mjcf, const std::string& layout_name, double* link_error_deg) {
  const Layout layout = readLayout(test::repoPath("models/" + layout_name + ".xml"));
  const auto model = loadModel(test::repoPath(mjcf), layout);
  const SyntheticMotion motion = test::synthesize(*model, 20, 3);
  KeypointSequence keypoints = motion.keypoints;
  dropVirtualKeypoints(layout, keypoints);
  addVirtualKeypoints(layout, keypoints);
  SequenceFitOptions options;
  options.quiet = true;
  std::ostringstream log;
  const SequenceFit fit = fitSequence(*model, keypoints, options, log);
  double link = 0;
  for (const auto& r : fit.frames) link += r.fit.mean_angle;
  *link_error_deg = link / fit.frames.size() * 180 / M_PI;
  return mpjas(*model, fit.qpos, motion.qpos, rotatingBodies(*model)) * 180 / M_PI;
}

class VirtualKeypointsFitTest : public test::MujocoFixture,
                                public ::testing::WithParamInterface<std::tuple<std::string, std::string>> {};

TEST_P(VirtualKeypointsFitTest, ShippedLayoutRecoversTheModelsOwnMotion) {
  const auto& [mjcf, layout] = GetParam();
  double link_deg = 0;
  const double mpjas_deg = recoveredError(mjcf, layout, &link_deg);
  RecordProperty("mpjas_deg", std::to_string(mpjas_deg));
  RecordProperty("link_error_deg", std::to_string(link_deg));
  std::cout << layout << " on " << mjcf << ": MPJAS " << mpjas_deg << " deg, link error " << link_deg << " deg\n";
  // Every link joins points of the model, so the link directions are matched exactly; what is
  // left is how the pull to the rest pose shares the trunk's bend (no spine keypoint) and, on
  // imvip22, the neck (no head keypoint in a synthetic motion: its ears are not sites).
  EXPECT_LT(link_deg, 0.05);
  EXPECT_LT(mpjas_deg, 3.0);
}

INSTANTIATE_TEST_SUITE_P(Layouts, VirtualKeypointsFitTest,
                         ::testing::Combine(::testing::Values("mjcf/humanoid.xml", "mjcf/kinepose_imvip22.xml"),
                                            ::testing::Values("coco17", "body25")));

}  // namespace
}  // namespace kinefit::internal
