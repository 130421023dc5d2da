// Observable joints: a joint is fitted only when some link vector of the layout moves with it.
#include <set>
#include <string>

#include "model/observable_joints.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

std::set<std::string> observableNames(const Model& model) {
  std::set<std::string> names;
  for (int j : observableJoints(model)) names.insert(model.jointName(model.scalar_joints[j].joint));
  return names;
}

class ObservableJointsTest : public test::MujocoFixture {};

TEST_F(ObservableJointsTest, EveryJointOfTheImvip22ChainIsObservableWithH36m) {
  // Every IMVIP22 joint has a keypoint beyond it, so all 28 hinges are seen.
  const auto model = test::loadH36m17Model("mjcf/kinepose_imvip22.xml");
  EXPECT_EQ(observableJoints(*model).size(), model->scalar_joints.size());
  EXPECT_EQ(model->observable_joints, observableJoints(*model));  // found once at load
}

TEST_F(ObservableJointsTest, JointsBeyondTheLastKeypointOfAChainAreNotSeen) {
  // h36m17 has no hand or toe keypoint: forearm twist, wrists and toes move no link vector.
  const auto model = test::loadH36m17Model("mjcf/humanoid.xml");
  const std::set<std::string> seen = observableNames(*model);
  for (const char* hidden : {"forearm_r_pronation", "wrist_l_flexion", "toes_r_flexion", "subtalar_l_inversion"}) {
    EXPECT_EQ(seen.count(hidden), 0u) << hidden;
  }
  for (const char* visible : {"knee_r_flexion", "elbow_l_flexion", "shoulder_r_rotation", "hip_l_adduction"}) {
    EXPECT_EQ(seen.count(visible), 1u) << visible;
  }
}

}  // namespace
}  // namespace kinefit::internal
