// kinefit::readKeypoints and prepareKeypoints: an array prepared in memory is the same sequence as
// the file read from disk, and a sequence already in kinefit's frame passes through unchanged.
#include <algorithm>
#include <fstream>

#include "io/keypoint_io.hpp"
#include "kinefit/error.hpp"
#include "kinefit/keypoints.hpp"
#include "kinefit/option_text.hpp"
#include "model/model.hpp"
#include "model/virtual_keypoints.hpp"
#include "test_support.hpp"

namespace kinefit {
namespace {

class PublicKeypointsTest : public internal::test::MujocoFixture {};

TEST_F(PublicKeypointsTest, AnArrayPreparedLikeTheFileGivesTheSameSequence) {
  KINEFIT_REQUIRE_SHARED("data/motionbert_baseball_277f_h36m17.npy");
  const std::string path = internal::test::sharedPath("data/motionbert_baseball_277f_h36m17.npy");
  const Model model = Model::load("mjcf/humanoid.xml", "h36m17");
  KeypointOptions options;
  options.up = parseUpAxis("-y");
  options.frames = parseFrameRange("10:-10");
  const KeypointInput from_file = readKeypoints(model, path, options);

  internal::KeypointReadOptions read = internal::keypointReadOptions(model.impl().layout);
  KeypointSequence raw = internal::readKeypoints(path, read);
  raw.source = "<array>";
  const KeypointInput from_array = prepareKeypoints(model, raw, options);
  EXPECT_EQ(from_array.keypoints.frames, 257);
  EXPECT_EQ(from_array.keypoints.first_frame, 10);
  EXPECT_EQ(from_array.keypoints.keypoints, from_file.keypoints.keypoints);
  EXPECT_EQ(from_array.keypoints.xyz, from_file.keypoints.xyz);  // bit for bit, virtual keypoints included
  EXPECT_EQ(from_array.units, from_file.units);
}

TEST_F(PublicKeypointsTest, ASequenceAlreadyInMetresWithZUpPassesThroughUnchanged) {
  KINEFIT_REQUIRE_SHARED("data/motionbert_cyclist_fall_15f_h36m17.txt");
  const Model model = Model::load("mjcf/humanoid.xml", "h36m17");
  const KeypointInput once =
      readKeypoints(model, internal::test::sharedPath("data/motionbert_cyclist_fall_15f_h36m17.txt"));
  KeypointSequence input_only = once.keypoints;
  internal::dropVirtualKeypoints(model.impl().layout, input_only);
  KeypointOptions metres;
  metres.metres_per_unit = 1;
  const KeypointInput twice = prepareKeypoints(model, input_only, metres);
  EXPECT_EQ(twice.keypoints.xyz, once.keypoints.xyz);
}

TEST_F(PublicKeypointsTest, AnArrayOfAnotherLayoutIsAClearError) {
  const Model model = Model::load("mjcf/humanoid.xml", "h36m17");
  KeypointSequence raw;
  raw.frames = 2;
  raw.keypoints = 25;
  raw.source = "<array>";
  raw.xyz.assign(2 * 25 * 3, 0.1);
  const std::string error = errorOf([&] { prepareKeypoints(model, raw); });
  EXPECT_TRUE(contains(error, "<array>: 25 keypoints per frame; layout h36m17 has 17")) << error;
  raw.keypoints = 17;
  EXPECT_TRUE(contains(errorOf([&] { prepareKeypoints(model, raw); }), "expected frames x keypoints x 3"));
}

TEST_F(PublicKeypointsTest, LayoutAutoPicksBody25ForPose2SimsMarkersAndDerivesThePelvis) {
  KINEFIT_REQUIRE_SHARED("data/pose2sim_demo_participant1_static_12f_body25b.trc");
  const std::string trc = internal::test::sharedPath("data/pose2sim_demo_participant1_static_12f_body25b.trc");
  const LayoutChoice choice = chooseLayout(trc, "mjcf/humanoid.xml");
  EXPECT_EQ(choice.layout, "body25") << choice.reason;
  EXPECT_TRUE(contains(choice.reason, "1 derived")) << choice.reason;
  EXPECT_TRUE(contains(choice.reason, "h36m17 lacks spine, thorax")) << choice.reason;
  const Model model = Model::load("mjcf/humanoid.xml", choice.layout);
  KeypointOptions options;
  options.up = parseUpAxis("y");
  const KeypointInput input = readKeypoints(model, trc, options);
  EXPECT_EQ(input.keypoints.derived, std::vector<std::string>{"pelvis = mean(hip_l, hip_r)"});
  const auto names = model.keypointNames();
  const int pelvis = static_cast<int>(std::find(names.begin(), names.end(), "pelvis") - names.begin());
  const int hip_l = static_cast<int>(std::find(names.begin(), names.end(), "hip_l") - names.begin());
  const int hip_r = static_cast<int>(std::find(names.begin(), names.end(), "hip_r") - names.begin());
  const Eigen::Vector3d mid = 0.5 * (input.keypoints.point(3, hip_l) + input.keypoints.point(3, hip_r));
  EXPECT_LT((input.keypoints.point(3, pelvis) - mid).norm(), 1e-15);
}

TEST_F(PublicKeypointsTest, LayoutAutoPicksByNamesAndRefusesFilesWithout) {
  const std::string dir = internal::test::makeTempDir();
  std::string header = "frame";
  for (const char* k : {"nose", "left_shoulder", "right_shoulder", "left_elbow", "right_elbow", "left_wrist",
                        "right_wrist", "left_hip", "right_hip", "left_knee", "right_knee", "left_ankle",
                        "right_ankle"}) {
    header += std::string(",") + k + "_x," + k + "_y," + k + "_z";
  }
  const std::string csv = dir + "/coco.csv";
  std::ofstream(csv) << header << "\n";
  EXPECT_EQ(chooseLayout(csv, "mjcf/humanoid.xml").layout, "coco17");
  const std::string npy = dir + "/k.npy";
  std::ofstream(npy) << "x";
  EXPECT_TRUE(contains(errorOf([&] { chooseLayout(npy, "mjcf/humanoid.xml"); }), "holds them by position"));
  const std::string few = dir + "/few.csv";
  std::ofstream(few) << "nose_x,nose_y,nose_z\n";
  const std::string error = errorOf([&] { chooseLayout(few, "mjcf/humanoid.xml"); });
  EXPECT_TRUE(contains(error, "no shipped layout fits")) << error;
  EXPECT_TRUE(contains(error, "coco17 lacks shoulder_l")) << error;
}

}  // namespace
}  // namespace kinefit
