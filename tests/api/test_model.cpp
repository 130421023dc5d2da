// kinefit::Model: what a user of the public API sees of a loaded model, and the errors of a bad one.
#include <algorithm>
#include <cmath>

#include "kinefit/error.hpp"
#include "kinefit/model.hpp"
#include "test_support.hpp"

namespace kinefit {
namespace {

class PublicModelTest : public internal::test::MujocoFixture {};

TEST_F(PublicModelTest, AShippedModelComesWithItsLayoutJointsAndQposColumns) {
  const Model model = Model::load("mjcf/humanoid.xml", "h36m17");
  EXPECT_EQ(model.name(), "kinefit_humanoid");
  EXPECT_TRUE(model.hasLayout());
  EXPECT_EQ(model.layoutName(), "h36m17");
  EXPECT_EQ(model.keypointNames().size(), 17u);  // the file's keypoints, not the virtual ones
  EXPECT_EQ(model.nq(), model.mujoco()->nq);
  const std::vector<std::string> columns = model.qposNames();
  ASSERT_EQ(static_cast<int>(columns.size()), model.nq());
  EXPECT_EQ(columns[0], "root_x");
  EXPECT_EQ(columns[6], "root_qz");

  const std::vector<JointInfo> joints = model.joints();
  ASSERT_FALSE(joints.empty());
  EXPECT_EQ(joints[0].type, "free");
  EXPECT_EQ(joints[0].qpos_size, 7);
  EXPECT_FALSE(joints[0].limited);
  int qpos = 0;
  for (const JointInfo& joint : joints) {
    EXPECT_EQ(joint.qpos, qpos) << joint.name;  // qpos order, no gaps
    qpos += joint.qpos_size;
    if (joint.type == "hinge") {
      EXPECT_EQ(columns[joint.qpos], joint.name);
      EXPECT_TRUE(joint.limited) << joint.name;  // every humanoid hinge has an anatomical range
      EXPECT_LT(joint.lower, joint.upper) << joint.name;
    }
  }
  EXPECT_EQ(qpos, model.nq());
  const auto knee = std::find_if(joints.begin(), joints.end(), [](const JointInfo& j) { return j.name == "knee_r_flexion"; });
  ASSERT_NE(knee, joints.end());
  EXPECT_NEAR(knee->upper, 135 * M_PI / 180, 1e-4);  // the range in the MJCF: -5 .. 135 deg
  EXPECT_NEAR(knee->lower, -5 * M_PI / 180, 1e-4);
}

TEST_F(PublicModelTest, WithoutALayoutOnlyTheMjcfIsLoaded) {
  const Model scene = Model::load("mjcf/scene.xml", "");
  EXPECT_FALSE(scene.hasLayout());
  EXPECT_TRUE(scene.keypointNames().empty());
  EXPECT_EQ(scene.nq(), Model::load("mjcf/humanoid.xml").nq());
}

TEST_F(PublicModelTest, CopiesShareTheLoadedModel) {
  const Model model = Model::load("mjcf/kinepose_imvip22.xml");
  const Model copy = model;
  EXPECT_EQ(copy.mujoco(), model.mujoco());
}

TEST_F(PublicModelTest, AMissingFileOrLayoutIsAOneLineError) {
  const std::string missing = errorOf([] { Model::load("mjcf/no_such_model.xml"); });
  EXPECT_TRUE(contains(missing, "no_such_model.xml: MJCF file not found")) << missing;
  const std::string layout = errorOf([] { Model::load("mjcf/humanoid.xml", "h99"); });
  EXPECT_TRUE(contains(layout, "h99")) << layout;
  EXPECT_TRUE(contains(layout, "h36m17")) << layout;  // lists the shipped layouts
  EXPECT_EQ(missing.find('\n'), std::string::npos);
}

TEST_F(PublicModelTest, DescribeModelReportsTheLayoutCheck) {
  const std::string text = describeModel("mjcf/humanoid.xml", "coco17");
  EXPECT_TRUE(contains(text, "knee_r_flexion")) << text;
  EXPECT_TRUE(contains(text, "coco17")) << text;
}

TEST_F(PublicModelTest, InitialPosesComeFromKeyframesAndAreCheckedAgainstTheRanges) {
  const Model model = Model::load("mjcf/humanoid.xml");
  const Eigen::VectorXd tpose = readInitialPose(model, "tpose");
  EXPECT_EQ(tpose.size(), model.nq());
  EXPECT_TRUE(contains(errorOf([&] { readInitialPose(model, "sitting"); }), "rest"));  // lists the keyframes
}

}  // namespace
}  // namespace kinefit
