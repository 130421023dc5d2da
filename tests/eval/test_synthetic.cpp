// Synthetic motions: inside the ranges, no faster than asked, reproducible, keypoints at the sites.
#include "model/layout.hpp"
#include "eval/synthetic.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

class SyntheticTest : public test::MujocoFixture {
 protected:
  void SetUp() override {
    test::MujocoFixture::SetUp();
    model = test::loadH36m17Model("mjcf/kinepose_imvip22.xml");
  }
  std::shared_ptr<const Model> model;
};

TEST_F(SyntheticTest, MotionStaysInsideEveryRangeAndBendsOneSidedJoints) {
  SyntheticOptions options;
  options.frames = 200;
  const SyntheticMotion motion = synthesizeMotion(*model, options);
  for (Eigen::Index f = 0; f < motion.qpos.rows(); ++f) {
    for (const ScalarJoint& sj : model->scalar_joints) {
      const double q = motion.qpos(f, sj.qpos);
      EXPECT_GE(q, sj.lower);
      EXPECT_LE(q, sj.upper);
      if (sj.bend && sj.upper > -sj.lower) EXPECT_GE(q, options.min_bend - 1e-12);
      if (sj.bend && sj.upper < -sj.lower) EXPECT_LE(q, -options.min_bend + 1e-12);
    }
  }
}

TEST_F(SyntheticTest, NoJointChangesFasterThanMaxStepPerFrame) {
  SyntheticOptions options;
  options.frames = 100;
  options.max_step = M_PI / 200;
  const SyntheticMotion motion = synthesizeMotion(*model, options);
  double largest = 0;
  for (Eigen::Index f = 1; f < motion.qpos.rows(); ++f) {
    for (const ScalarJoint& sj : model->scalar_joints) {
      largest = std::max(largest, std::abs(motion.qpos(f, sj.qpos) - motion.qpos(f - 1, sj.qpos)));
    }
  }
  EXPECT_LE(largest, options.max_step);
  EXPECT_GT(largest, 0.3 * options.max_step);  // and it does move
}

TEST_F(SyntheticTest, SameSeedSameMotionOtherSeedOtherMotion) {
  SyntheticOptions options;
  options.frames = 10;
  const SyntheticMotion a = synthesizeMotion(*model, options);
  const SyntheticMotion b = synthesizeMotion(*model, options);
  options.seed = 2;
  const SyntheticMotion c = synthesizeMotion(*model, options);
  EXPECT_EQ((a.qpos - b.qpos).norm(), 0.0);
  EXPECT_GT((a.qpos - c.qpos).norm(), 0.1);
}

TEST_F(SyntheticTest, KeypointsAreTheMappedSitesAndUnmappedOnesAreMissing) {
  SyntheticOptions options;
  options.frames = 3;
  const SyntheticMotion motion = synthesizeMotion(*model, options);
  mjData* d = mj_makeData(model->mj.get());
  for (int f = 0; f < 3; ++f) {
    mju_copy(d->qpos, motion.qpos.row(f).data(), model->mj->nq);
    mj_kinematics(model->mj.get(), d);
    for (int k = 0; k < motion.keypoints.keypoints; ++k) {
      const int site = model->keypoint_site[k];
      if (site < 0) {
        EXPECT_FALSE(motion.keypoints.present(f, k));
        continue;
      }
      const Eigen::Map<const Eigen::Vector3d> p(d->site_xpos + 3 * site);
      EXPECT_LT((motion.keypoints.point(f, k) - p).norm(), 1e-12);
    }
  }
  mj_deleteData(d);
  EXPECT_FALSE(motion.keypoints.present(0, model->layout.keypointIndex("nose")));
}

TEST_F(SyntheticTest, BendJointsAreKneesAndElbows) {
  std::vector<std::string> bend;
  for (const ScalarJoint& sj : model->scalar_joints) {
    if (sj.bend) bend.push_back(model->jointName(sj.joint));
  }
  EXPECT_EQ(bend, (std::vector<std::string>{"KneeR_y", "KneeL_y", "ElbowL_z", "ElbowR_z"}));
  const auto humanoid = loadModel(test::repoPath("mjcf/humanoid.xml"), model->layout);
  bend.clear();
  for (const ScalarJoint& sj : humanoid->scalar_joints) {
    if (sj.bend) bend.push_back(humanoid->jointName(sj.joint));
  }
  EXPECT_EQ(bend.size(), 4u);
  for (const std::string& name : bend) {
    EXPECT_TRUE(name.find("knee") != std::string::npos || name.find("elbow") != std::string::npos) << name;
  }
}

}  // namespace
}  // namespace kinefit::internal
