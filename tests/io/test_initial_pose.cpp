// Initial poses: keyframes of the model, qpos files and keyframe files, with clear errors.
#include <cmath>
#include <fstream>

#include "kinefit/error.hpp"
#include "io/qpos_file.hpp"
#include "io/initial_pose.hpp"
#include "model/layout.hpp"
#include "util/npy.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

void writeText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

class InitialPoseTest : public test::MujocoFixture {
 protected:
  void SetUp() override {
    test::MujocoFixture::SetUp();
    layout_ = readLayout(test::repoPath("models/h36m17.xml"));
    humanoid_ = loadModel(test::repoPath("mjcf/humanoid.xml"), layout_);
    imvip_ = loadModel(test::repoPath("mjcf/kinepose_imvip22.xml"), layout_);
  }
  int qposOf(const Model& model, const char* joint) const {
    return model.mj->jnt_qposadr[mj_name2id(model.mj.get(), mjOBJ_JOINT, joint)];
  }
  // An in-range pose of the IMVIP22 model with an unnormalised root quaternion.
  Eigen::VectorXd samplePose() const {
    Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(imvip_->mj->qpos0, imvip_->mj->nq);
    q.segment<4>(imvip_->root_qpos + 3) << 2, 0, 0, 2;
    q[qposOf(*imvip_, "KneeR_y")] = 1.25;
    q[qposOf(*imvip_, "ElbowL_z")] = -0.5;
    return q;
  }

  Layout layout_;
  std::shared_ptr<const Model> humanoid_, imvip_;
};

TEST_F(InitialPoseTest, ModelKeyframesAreFoundByName) {
  const Eigen::VectorXd tpose = readInitialPose(*humanoid_, "tpose");
  const int key = mj_name2id(humanoid_->mj.get(), mjOBJ_KEY, "tpose");
  ASSERT_GE(key, 0);
  EXPECT_EQ((tpose - Eigen::Map<const Eigen::VectorXd>(humanoid_->mj->key_qpos + key * humanoid_->mj->nq,
                                                       humanoid_->mj->nq)).norm(), 0.0);
  EXPECT_NEAR(tpose[qposOf(*humanoid_, "shoulder_r_abduction")], M_PI / 2, 1e-12);
  EXPECT_EQ(readInitialPose(*humanoid_, "rest")[qposOf(*humanoid_, "shoulder_r_abduction")], 0.0);
  const Eigen::VectorXd rest = readInitialPose(*imvip_, "rest");
  EXPECT_EQ(rest.size(), 35);
  EXPECT_EQ(rest[imvip_->root_qpos + 3], 1.0);
}

TEST_F(InitialPoseTest, UnknownNameListsTheKeyframesAndSaysNoFileWasFound) {
  const std::string error = errorOf([&] { readInitialPose(*humanoid_, "t-pose"); });
  EXPECT_TRUE(contains(error, "'t-pose': no such file")) << error;
  EXPECT_TRUE(contains(error, "keyframes are: rest, tpose")) << error;
  EXPECT_TRUE(contains(errorOf([&] { readInitialPose(*imvip_, "tpose"); }), "keyframes are: rest"));
}

TEST_F(InitialPoseTest, NpyRowOrFirstFrameIsReadAndTheQuaternionNormalised) {
  const std::string dir = test::makeTempDir();
  const Eigen::VectorXd pose = samplePose();
  const size_t nq = pose.size();
  writeNpy(dir + "/row.npy", {nq}, std::vector<double>(pose.data(), pose.data() + nq));
  const Eigen::VectorXd row = readInitialPose(*imvip_, dir + "/row.npy");
  EXPECT_NEAR(row.segment<4>(imvip_->root_qpos + 3).norm(), 1.0, 1e-15);
  EXPECT_NEAR(row[imvip_->root_qpos + 3], std::sqrt(0.5), 1e-15);
  EXPECT_EQ(row[qposOf(*imvip_, "KneeR_y")], 1.25);

  std::vector<double> two(pose.data(), pose.data() + nq);
  two.insert(two.end(), imvip_->mj->qpos0, imvip_->mj->qpos0 + nq);
  writeNpy(dir + "/frames.npy", {2, nq}, two);
  EXPECT_EQ((readInitialPose(*imvip_, dir + "/frames.npy") - row).norm(), 0.0);
}

TEST_F(InitialPoseTest, CsvFirstDataRowIsRead) {
  const std::string dir = test::makeTempDir();
  QposTrajectory q(2, imvip_->mj->nq);
  q.row(0) = samplePose().transpose();
  q.row(1) = Eigen::Map<const Eigen::RowVectorXd>(imvip_->mj->qpos0, imvip_->mj->nq);
  writeText(dir + "/qpos.csv", qposCsv(*imvip_, q, 30));
  const Eigen::VectorXd pose = readInitialPose(*imvip_, dir + "/qpos.csv");
  EXPECT_EQ(pose[qposOf(*imvip_, "ElbowL_z")], -0.5);
}

TEST_F(InitialPoseTest, KeyframeFilesGiveTheFirstOrTheNamedKey) {
  const std::string dir = test::makeTempDir();
  std::string zeros;
  for (int i = 0; i < 28; ++i) zeros += " 0";
  writeText(dir + "/keys.xml",
            "<mujoco>\n  <keyframe>\n    <key name=\"first\" qpos=\"0 0 1 1 0 0 0" + zeros +
                "\"/>\n    <key name=\"crouch\" qpos=\"0 0 0.5 0 0 0 1" + zeros + "\"/>\n  </keyframe>\n</mujoco>\n");
  EXPECT_EQ(readInitialPose(*imvip_, dir + "/keys.xml")[2], 1.0);
  const Eigen::VectorXd crouch = readInitialPose(*imvip_, dir + "/keys.xml#crouch");
  EXPECT_EQ(crouch[2], 0.5);
  EXPECT_EQ(crouch[imvip_->root_qpos + 6], 1.0);
  const std::string error = errorOf([&] { readInitialPose(*imvip_, dir + "/keys.xml#sit"); });
  EXPECT_TRUE(contains(error, "no key named 'sit'; its keys are: first, crouch")) << error;
}

TEST_F(InitialPoseTest, KeyOfAnotherLengthIsAnErrorNamingTheLine) {
  const std::string dir = test::makeTempDir();
  writeText(dir + "/short.xml", "<mujoco>\n<keyframe>\n<key qpos=\"0 0 1 1 0 0 0 0.5\"/>\n</keyframe>\n</mujoco>\n");
  const std::string error = errorOf([&] { readInitialPose(*imvip_, dir + "/short.xml"); });
  EXPECT_TRUE(contains(error, "short.xml:3: key qpos has 8 values, model kinepose_imvip22 has nq 35")) << error;
  writeText(dir + "/none.xml", "<mujoco/>");
  EXPECT_TRUE(contains(errorOf([&] { readInitialPose(*imvip_, dir + "/none.xml"); }), "has no <keyframe>"));
}

TEST_F(InitialPoseTest, JointOutsideItsRangeIsAnErrorInDegreesAndRadians) {
  const std::string dir = test::makeTempDir();
  Eigen::VectorXd pose = samplePose();
  pose[qposOf(*imvip_, "KneeR_y")] = -0.2;  // the knee's range is 0 .. 2.4 rad
  writeNpy(dir + "/bent_back.npy", {static_cast<size_t>(pose.size())},
           std::vector<double>(pose.data(), pose.data() + pose.size()));
  const std::string error = errorOf([&] { readInitialPose(*imvip_, dir + "/bent_back.npy"); });
  EXPECT_TRUE(contains(error, "joint KneeR_y at -0.2 rad (-11.46 deg) is outside its range [0, 2.4] rad "
                              "([0.00, 137.51] deg)")) << error;
}

TEST_F(InitialPoseTest, AnotherModelsPoseIsRejected) {
  const std::string dir = test::makeTempDir();
  const size_t nq = humanoid_->mj->nq;
  writeNpy(dir + "/humanoid.npy", {nq}, std::vector<double>(humanoid_->mj->qpos0, humanoid_->mj->qpos0 + nq));
  const std::string error = errorOf([&] { readInitialPose(*imvip_, dir + "/humanoid.npy"); });
  EXPECT_TRUE(contains(error, "has " + std::to_string(nq) + " values, model kinepose_imvip22 has nq 35")) << error;
}

TEST_F(InitialPoseTest, ZeroQuaternionAndUnknownFileTypesAreErrors) {
  Eigen::VectorXd pose = samplePose();
  pose.segment<4>(imvip_->root_qpos + 3).setZero();
  EXPECT_TRUE(contains(errorOf([&] { checkedPose(*imvip_, pose, "row"); }), "root quaternion"));
  const std::string dir = test::makeTempDir();
  writeText(dir + "/pose.json", "{}");
  EXPECT_TRUE(contains(errorOf([&] { readInitialPose(*imvip_, dir + "/pose.json"); }), "expected .npy, .csv"));
}

}  // namespace
}  // namespace kinefit::internal
