// kinefit::readKeypoints and prepareKeypoints: an array prepared in memory is the same sequence as
// the file read from disk, and a sequence already in kinefit's frame passes through unchanged.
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

}  // namespace
}  // namespace kinefit
