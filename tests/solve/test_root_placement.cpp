// Where the fitted body goes: the root site on the scaled root keypoint, then one shift of the
// whole trajectory that places every keypoint's site best (known answers on the model's own
// motion with keypoints moved).
#include <cmath>

#include "eval/synthetic.hpp"
#include "solve/root_placement.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

class RootPlacementTest : public test::MujocoFixture {};

int mappedInputKeypoints(const Model& model) {
  int count = 0;
  for (int k = 0; k < model.layout.input_keypoints; ++k) count += model.keypoint_site[k] >= 0;
  return count;
}

TEST_F(RootPlacementTest, PlaceRootPutsTheRootSiteOnTheTarget) {
  const auto model = test::loadH36m17Model("mjcf/humanoid.xml");
  Workspace ws(*model);
  Eigen::VectorXd qpos = Eigen::Map<const Eigen::VectorXd>(model->mj->qpos0, model->mj->nq);
  const Eigen::Vector3d target(0.3, -1.2, 2.5);
  placeRoot(*model, ws, target, &qpos);
  ws.qpos = qpos;
  updateKinematics(*model, ws);
  EXPECT_LT((Eigen::Map<const Eigen::Vector3d>(ws.data->site_xpos + 3 * model->root_site) - target).norm(), 1e-12);
}

TEST_F(RootPlacementTest, TheShiftIsTheMedianOfEachFramesMeanKeypointOffset) {
  const auto model = test::loadH36m17Model("mjcf/humanoid.xml");
  const SyntheticMotion motion = test::synthesize(*model, 9, 3);
  Workspace ws(*model);
  // The model's own keypoints: every site is on its keypoint.
  EXPECT_LT(keypointShift(*model, ws, motion.keypoints, motion.qpos, 1.0).norm(), 1e-12);

  // One keypoint 0.17 m higher in every frame: the mean offset, and so the shift, is 0.17 m over
  // the number of keypoints with a site. At scale 2 the keypoints count twice as far.
  const int ankle = model->layout.keypointIndex("ankle_r");
  const int n = mappedInputKeypoints(*model);
  KeypointSequence moved = motion.keypoints;
  for (int f = 0; f < moved.frames; ++f) moved.xyz[(static_cast<size_t>(f) * moved.keypoints + ankle) * 3 + 2] += 0.17;
  const Eigen::Vector3d shift = keypointShift(*model, ws, moved, motion.qpos, 1.0);
  EXPECT_LT((shift - Eigen::Vector3d(0, 0, 0.17 / n)).norm(), 1e-12);
  KeypointSequence half = moved;
  for (double& v : half.xyz) v *= 0.5;
  EXPECT_LT((keypointShift(*model, ws, half, motion.qpos, 2.0) - shift).norm(), 1e-12);

  // A median over frames: two frames thrown a metre sideways do not move it; a missing keypoint
  // drops out of its frame's mean.
  KeypointSequence thrown = moved;
  for (int f : {2, 6}) {
    for (int k = 0; k < thrown.keypoints; ++k) thrown.xyz[(static_cast<size_t>(f) * thrown.keypoints + k) * 3] += 1.0;
  }
  EXPECT_LT((keypointShift(*model, ws, thrown, motion.qpos, 1.0) - shift).norm(), 1e-12);
  KeypointSequence missing = moved;
  for (int f = 0; f < missing.frames; ++f) {
    for (int i = 0; i < 3; ++i) missing.xyz[(static_cast<size_t>(f) * missing.keypoints + ankle) * 3 + i] = std::nan("");
  }
  EXPECT_LT(keypointShift(*model, ws, missing, motion.qpos, 1.0).norm(), 1e-12);

  // No keypoint at all: no shift.
  KeypointSequence none = moved;
  for (double& v : none.xyz) v = std::nan("");
  EXPECT_EQ(keypointShift(*model, ws, none, motion.qpos, 1.0), Eigen::Vector3d::Zero());
}

}  // namespace
}  // namespace kinefit::internal
