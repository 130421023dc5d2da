// Orientation metrics (src/metrics.hpp) on the IMVIP22 chain.
#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "kinefit/error.hpp"
#include "eval/metrics.hpp"
#include "model/model.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

class MetricsTest : public test::MujocoFixture {
 protected:
  void SetUp() override {
    test::MujocoFixture::SetUp();
    model_ = loadModel(test::repoPath("mjcf/kinepose_imvip22.xml"),
                       readLayout(test::repoPath("models/h36m17.xml")));
  }

  const mjModel* mj() const { return model_->mj.get(); }

  // frames rows of qpos0, with a different root translation per frame.
  QposTrajectory restTrajectory(int frames) const {
    QposTrajectory q(frames, mj()->nq);
    for (int f = 0; f < frames; ++f) {
      for (int i = 0; i < mj()->nq; ++i) q(f, i) = mj()->qpos0[i];
      q(f, 0) = 0.1 * f;
    }
    return q;
  }

  // A trajectory with random in-range hinge angles and a random root orientation.
  QposTrajectory randomTrajectory(int frames, unsigned seed) const {
    std::mt19937 rng(seed);
    QposTrajectory q = restTrajectory(frames);
    for (int f = 0; f < frames; ++f) {
      const Eigen::Quaterniond root = Eigen::Quaterniond::UnitRandom();
      q(f, 3) = root.w();
      q(f, 4) = root.x();
      q(f, 5) = root.y();
      q(f, 6) = root.z();
      for (const ScalarJoint& joint : model_->scalar_joints) {
        std::uniform_real_distribution<double> in_range(joint.lower, joint.upper);
        q(f, joint.qpos) = in_range(rng);
      }
    }
    return q;
  }

  int body(const char* name) const { return mj_name2id(mj(), mjOBJ_BODY, name); }
  int jointQpos(const char* name) const { return mj()->jnt_qposadr[mj_name2id(mj(), mjOBJ_JOINT, name)]; }

  // Whether body b is ancestor or one of its descendants.
  bool inSubtree(int b, int ancestor) const {
    for (; b > 0; b = mj()->body_parentid[b])
      if (b == ancestor) return true;
    return false;
  }

  std::shared_ptr<const Model> model_;
};

TEST_F(MetricsTest, RotatingBodiesOfImvip22AreTheFourteenJointedBodies) {
  const std::vector<int> bodies = rotatingBodies(*model_);
  std::vector<std::string> names;
  for (int b : bodies) names.push_back(model_->bodyName(b));
  EXPECT_EQ(names, (std::vector<std::string>{"Pelvis", "HipR", "KneeR", "HipL", "KneeL", "SpineLow", "SpineUp",
                                             "Neck", "ClavicleL", "ShoulderL", "ElbowL", "ClavicleR", "ShoulderR",
                                             "ElbowR"}));
  EXPECT_EQ(bodies.size(), 14u);
}

TEST_F(MetricsTest, MpjasOfATrajectoryAgainstItselfIsZero) {
  const QposTrajectory q = randomTrajectory(5, 1);
  const std::vector<int> bodies = rotatingBodies(*model_);
  EXPECT_NEAR(mpjas(*model_, q, q, bodies), 0.0, 1e-12);
  for (double e : meanBodyAngleErrors(*model_, q, q, bodies)) EXPECT_NEAR(e, 0.0, 1e-12);
}

TEST_F(MetricsTest, MpjasOfDifferentPosesIsPositive) {
  const std::vector<int> bodies = rotatingBodies(*model_);
  EXPECT_GT(mpjas(*model_, randomTrajectory(3, 1), randomTrajectory(3, 2), bodies), 0.05);
}

TEST_F(MetricsTest, RotatingOneHingeChangesExactlyTheBodiesBelowItByTheAngle) {
  const int frames = 3;
  const QposTrajectory truth = restTrajectory(frames);
  QposTrajectory predicted = truth;
  for (int f = 0; f < frames; ++f) predicted(f, jointQpos("ShoulderL_y")) += 0.2;

  std::vector<int> all_bodies;
  for (int b = 1; b < mj()->nbody; ++b) all_bodies.push_back(b);
  const std::vector<double> errors = meanBodyAngleErrors(*model_, predicted, truth, all_bodies);
  ASSERT_EQ(errors.size(), all_bodies.size());
  int changed = 0;
  for (size_t i = 0; i < all_bodies.size(); ++i) {
    const bool below = inSubtree(all_bodies[i], body("ShoulderL"));
    EXPECT_NEAR(errors[i], below ? 0.2 : 0.0, 1e-12) << model_->bodyName(all_bodies[i]);
    changed += below;
  }
  EXPECT_EQ(changed, 3) << "ShoulderL, ElbowL, WristL";

  // Over the 14 rotating bodies, ShoulderL and ElbowL move by 0.2 rad: MPJAS = 2 * 0.2 / 14.
  EXPECT_NEAR(mpjas(*model_, predicted, truth, rotatingBodies(*model_)), 2 * 0.2 / 14, 1e-12);
}

TEST_F(MetricsTest, AnErrorInOneFrameIsAveragedOverAllFrames) {
  const QposTrajectory truth = restTrajectory(4);
  QposTrajectory predicted = truth;
  predicted(2, jointQpos("KneeR_y")) += 0.2;
  const std::vector<double> errors = meanBodyAngleErrors(*model_, predicted, truth, {body("KneeR"), body("HipR")});
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_NEAR(errors[0], 0.2 / 4, 1e-12);
  EXPECT_NEAR(errors[1], 0.0, 1e-12);
}

TEST_F(MetricsTest, AShapeMismatchIsAnError) {
  const std::vector<int> bodies = rotatingBodies(*model_);
  const QposTrajectory truth = restTrajectory(3);
  const QposTrajectory fewer_frames = restTrajectory(2);
  EXPECT_THROW(mpjas(*model_, fewer_frames, truth, bodies), Error);
  EXPECT_THROW(meanBodyAngleErrors(*model_, truth, fewer_frames, bodies), Error);
  const QposTrajectory wrong_nq = QposTrajectory::Zero(3, mj()->nq - 1);
  EXPECT_THROW(mpjas(*model_, wrong_nq, wrong_nq, bodies), Error);
  const std::string message = errorOf([&] { mpjas(*model_, truth, wrong_nq, bodies); });
  EXPECT_NE(message.find("35"), std::string::npos) << message;
}

}  // namespace
}  // namespace kinefit::internal
