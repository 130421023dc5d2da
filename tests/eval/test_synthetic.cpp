// Synthetic motions: inside the ranges, no faster than asked, reproducible, keypoints at the sites;
// a one-leg stance keeps its foot flat and still.
#include "model/layout.hpp"
#include "model/workspace.hpp"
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

TEST_F(SyntheticTest, APlantedFootStaysFlatAndStillWithItsToesAtSpringref) {
  const auto humanoid =
      loadModel(test::repoPath("mjcf/humanoid.xml"), readLayout(test::repoPath("models/body25b.xml")));
  SyntheticOptions options;
  options.frames = 40;
  options.planted_foot = "foot_r";
  const SyntheticMotion motion = synthesizeMotion(*humanoid, options);
  const mjModel* m = humanoid->mj.get();
  const int foot = mj_name2id(m, mjOBJ_BODY, "foot_r");
  const int toes = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "toes_r_flexion")];
  const int ankle = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "ankle_r_dorsiflexion")];
  Workspace ws(*humanoid);
  Eigen::Vector3d first_position;
  Eigen::Matrix3d first_rotation;
  double ankle_low = 1e9, ankle_high = -1e9;
  for (int f = 0; f < options.frames; ++f) {
    ws.qpos = motion.qpos.row(f).transpose();
    updateKinematics(*humanoid, ws);
    const Eigen::Vector3d position = Eigen::Map<const Eigen::Vector3d>(ws.data->xpos + 3 * foot);
    const Eigen::Matrix3d rotation =
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(ws.data->xmat + 9 * foot);
    if (f == 0) {
      first_position = position;
      first_rotation = rotation;
      EXPECT_NEAR(position.z(), 0.110, 1e-9) << "the ankle above the sole at rest";
      EXPECT_NEAR(rotation(2, 2), 1.0, 1e-12) << "flat";
    }
    EXPECT_LT((position - first_position).norm(), 1e-9) << "frame " << f;
    EXPECT_LT((rotation - first_rotation).norm(), 1e-9) << "frame " << f;
    EXPECT_EQ(motion.qpos(f, toes), m->qpos_spring[toes]);
    ankle_low = std::min(ankle_low, motion.qpos(f, ankle));
    ankle_high = std::max(ankle_high, motion.qpos(f, ankle));
  }
  EXPECT_GT(ankle_high - ankle_low, 0.05) << "the ankle moves under the still foot";
  EXPECT_EQ(errorOf([&] {
              SyntheticOptions bad = options;
              bad.planted_foot = "hoof";
              synthesizeMotion(*humanoid, bad);
            }),
            "synth: the planted foot 'hoof' is not a body below the model's root");
}

}  // namespace
}  // namespace kinefit::internal
