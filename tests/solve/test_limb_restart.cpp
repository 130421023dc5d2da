// Limbs stuck in a wrong basin: the limbs are found, a stuck one is restarted into the fit that
// matches the keypoints, and the frames before it, where the limb was extended, follow it.
#include <sstream>

#include "model/layout.hpp"
#include "solve/limb_restart.hpp"
#include "eval/metrics.hpp"
#include "eval/protocol.hpp"
#include "eval/score.hpp"
#include "solve/sequence_fit.hpp"
#include "options/algorithm_options.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

class LimbRestartTest : public test::MujocoFixture {
 protected:
  std::shared_ptr<const Model> load(const std::string& mjcf) {
    return test::loadH36m17Model(mjcf);
  }
  SequenceFit fit(const Model& model, const KeypointSequence& keypoints, const std::string& algorithm, bool restarts) {
    SequenceFitOptions options = algorithmOptions(algorithm);
    options.quiet = true;
    options.restart_stuck_limbs = restarts;
    std::ostringstream log;
    return fitSequence(model, keypoints, options, log);
  }
};

TEST_F(LimbRestartTest, FindsTheFourLimbsWithTheirJointsAndLinks) {
  const auto model = load("mjcf/kinepose_imvip22.xml");
  const std::vector<Limb> limbs = findLimbs(*model);
  ASSERT_EQ(limbs.size(), 4u);
  std::vector<std::string> names;
  for (const Limb& limb : limbs) names.push_back(limb.name);
  EXPECT_EQ(names, (std::vector<std::string>{"HipR", "HipL", "ShoulderL", "ShoulderR"}));
  const mjModel* m = model->mj.get();
  for (const Limb& limb : limbs) {
    // Hip or shoulder (three hinges) and the knee or elbow below: four joints, all in the limb.
    EXPECT_EQ(limb.joints.size(), 4u) << limb.name;
    for (int j : limb.joints) {
      const std::string joint = mj_id2name(m, mjOBJ_JOINT, model->scalar_joints[j].joint);
      EXPECT_TRUE(joint.rfind(limb.name, 0) == 0 || joint.rfind(limb.name[0] == 'H' ? "Knee" : "Elbow", 0) == 0)
          << limb.name << " has " << joint;
    }
    // The upper and the lower segment's links (and the trunk link ending at the limb's top).
    EXPECT_GE(limb.links.size(), 2u) << limb.name;
  }
  // The humanoid's limbs reach past the keypoints (pronation, wrists, ankles, toes): only the
  // joints the fit drives belong to them.
  const auto humanoid = load("mjcf/humanoid.xml");
  const std::vector<Limb> humanoid_limbs = findLimbs(*humanoid);
  EXPECT_EQ(humanoid_limbs.size(), 4u);
  const mjModel* hm = humanoid->mj.get();
  for (const Limb& limb : humanoid_limbs) {
    for (int j : limb.joints) {
      const std::string joint = mj_id2name(hm, mjOBJ_JOINT, humanoid->scalar_joints[j].joint);
      for (const char* unseen : {"pronation", "wrist", "ankle", "subtalar", "toes"}) {
        EXPECT_EQ(joint.find(unseen), std::string::npos) << limb.name << " has " << joint;
      }
    }
    EXPECT_GE(limb.joints.size(), 4u) << limb.name;  // hip or shoulder (3) and knee or elbow
  }
}

// The protocol's b_extbent_3 (seed 1): the right arm leaves its opening extended phase with a
// twist from which the first bent frame cannot be reached without crossing a shoulder limit.
ProtocolSequence stuckSequence(const Model& model) {
  for (ProtocolSequence& s : kineposeProtocol(model, ProtocolOptions())) {
    if (s.name == "b_extbent_3") return s;
  }
  throw std::runtime_error("no b_extbent_3");
}

TEST_F(LimbRestartTest, AStuckArmIsRestartedAndItsExtendedFramesFollow) {
  const auto model = load("mjcf/kinepose_imvip22.xml");
  const ProtocolSequence s = stuckSequence(*model);
  const SequenceFit without = fit(*model, s.motion.keypoints, "frame", false);
  const SequenceFit with = fit(*model, s.motion.keypoints, "frame", true);
  EXPECT_EQ(without.limb_restarts, 0);
  EXPECT_GE(with.limb_restarts, 1);
  std::vector<int> bent, opening;
  for (int f = 0; f < static_cast<int>(s.extended.size()); ++f) {
    if (!s.extended[f]) bent.push_back(f);
    if (s.extended[f] && f < 3) opening.push_back(f);
  }
  double stuck_worst = 0, fixed_worst = 0;
  for (int f : bent) {
    stuck_worst = std::max(stuck_worst, without.frames[f].fit.mean_angle);
    fixed_worst = std::max(fixed_worst, with.frames[f].fit.mean_angle);
  }
  // Stuck: some bent frame misses its keypoints by degrees; restarted: every one matches.
  EXPECT_GT(stuck_worst * 180 / M_PI, 1.0);
  EXPECT_LT(fixed_worst * 180 / M_PI, 0.05);
  // The opening extended frames were solved again backwards from the restarted frame: their
  // arm now has the twist of the bent frames, close to the truth.
  const RotationTrajectory truth = bodyRotations(*model, s.motion.qpos);
  const auto bodies = rotatingBodies(*model);
  const double opening_without = scoreAngles(bodyRotations(*model, without.qpos), truth, bodies, opening).mpjas;
  const double opening_with = scoreAngles(bodyRotations(*model, with.qpos), truth, bodies, opening).mpjas;
  EXPECT_LT(opening_with, 0.25 * opening_without) << opening_without << " -> " << opening_with;
}

TEST_F(LimbRestartTest, AFrameThatFitsIsLeftAlone) {
  // A limb with nothing to gain keeps its pose bit for bit: the restart needs half the cost.
  const auto model = load("mjcf/kinepose_imvip22.xml");
  const ProtocolSequence s = stuckSequence(*model);
  const FitColumns columns = fitColumns(*model);
  FastScratch scratch(*model, columns, 2);
  Workspace ws(*model);
  FrameTargets targets;
  observedTargets(*model, s.motion.keypoints, 5, &targets);
  Eigen::VectorXd qpos = s.motion.qpos.row(5).transpose();
  solveFrameFast(*model, ws, targets, columns, FastFitOptions(), scratch, &qpos);
  const Eigen::VectorXd solved = qpos;
  for (const Limb& limb : findLimbs(*model)) {
    EXPECT_FALSE(restartLimb(*model, ws, targets, columns, FastFitOptions(), scratch, limb, 7, &qpos)) << limb.name;
  }
  EXPECT_EQ(qpos, solved);
}

}  // namespace
}  // namespace kinefit::internal
