// kinefit's forward kinematics against mj_kinematics: body frames, joint anchors and axes, and
// site positions, for the shipped models and for a model with every joint type, at random poses.
#include <random>

#include "model/link_kinematics.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {


class LinkKinematicsTest : public test::MujocoFixture {
 protected:
  // Random poses of m (quaternions normalised, hinges and slides anywhere); every body frame,
  // joint anchor and axis and site position of linkKinematics against mj_kinematics.
  void expectMujocosKinematics(const mjModel* m, int poses) {
    mjData* ours = mj_makeData(m);
    mjData* theirs = mj_makeData(m);
    std::vector<int> sites(m->nsite);
    for (int s = 0; s < m->nsite; ++s) sites[s] = s;
    std::mt19937 rng(11);
    std::normal_distribution<double> normal(0.0, 0.8);
    for (int pose = 0; pose < poses; ++pose) {
      for (int i = 0; i < m->nq; ++i) ours->qpos[i] = m->qpos0[i] + normal(rng);
      for (int j = 0; j < m->njnt; ++j) {
        const int type = m->jnt_type[j];
        if (type == mjJNT_FREE) mju_normalize4(ours->qpos + m->jnt_qposadr[j] + 3);
        if (type == mjJNT_BALL) mju_normalize4(ours->qpos + m->jnt_qposadr[j]);
      }
      mju_copy(theirs->qpos, ours->qpos, m->nq);
      linkKinematics(m, ours, sites);
      mj_kinematics(m, theirs);
      auto expectNear = [&](const mjtNum* a, const mjtNum* b, int n, const char* what, int index) {
        for (int k = 0; k < n; ++k) EXPECT_NEAR(a[k], b[k], 1e-12) << what << " " << index << " pose " << pose;
      };
      for (int b = 0; b < m->nbody; ++b) {
        expectNear(ours->xpos + 3 * b, theirs->xpos + 3 * b, 3, "xpos of body", b);
        expectNear(ours->xmat + 9 * b, theirs->xmat + 9 * b, 9, "xmat of body", b);
      }
      for (int j = 0; j < m->njnt; ++j) {
        expectNear(ours->xanchor + 3 * j, theirs->xanchor + 3 * j, 3, "xanchor of joint", j);
        expectNear(ours->xaxis + 3 * j, theirs->xaxis + 3 * j, 3, "xaxis of joint", j);
      }
      for (int s = 0; s < m->nsite; ++s) expectNear(ours->site_xpos + 3 * s, theirs->site_xpos + 3 * s, 3, "site", s);
    }
    mj_deleteData(ours);
    mj_deleteData(theirs);
  }
};

TEST_F(LinkKinematicsTest, MatchesMujocoForEveryJointType) {
  mjModel* m = test::loadMjcfText(test::kEveryJointTypeMjcf);
  ASSERT_NE(m, nullptr);
  EXPECT_TRUE(supportsLinkKinematics(m));
  expectMujocosKinematics(m, 20);
  mj_deleteModel(m);
}

TEST_F(LinkKinematicsTest, MatchesMujocoOnTheShippedModels) {
  for (const char* mjcf : {"mjcf/humanoid.xml", "mjcf/kinepose_imvip22.xml", "mjcf/scene.xml"}) {
    SCOPED_TRACE(mjcf);
    char error[1000] = "";
    mjModel* m = mj_loadXML(test::repoPath(mjcf).c_str(), nullptr, error, sizeof(error));
    ASSERT_NE(m, nullptr) << error;
    EXPECT_TRUE(supportsLinkKinematics(m));
    expectMujocosKinematics(m, 10);
    mj_deleteModel(m);
  }
}

TEST_F(LinkKinematicsTest, MocapBodiesAreLeftToMujoco) {
  mjModel* m = test::loadMjcfText(R"(<mujoco><worldbody><body mocap="true"><geom size="0.1"/></body></worldbody></mujoco>)");
  ASSERT_NE(m, nullptr);
  EXPECT_FALSE(supportsLinkKinematics(m));
  mj_deleteModel(m);
}

}  // namespace
}  // namespace kinefit::internal
