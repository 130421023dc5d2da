// The link-direction loss: known answers and analytic gradients against finite differences.
#include <random>

#include "model/layout.hpp"
#include "solve/link_loss.hpp"
#include "eval/synthetic.hpp"
#include "test_support.hpp"
#include "model/workspace.hpp"

namespace kinefit::internal {
namespace {

constexpr double kGradientTolerance = 1e-6;  // relative to the gradient's norm

class LinkLossTest : public test::MujocoFixture {
 protected:
  void SetUp() override {
    test::MujocoFixture::SetUp();
    model = test::loadH36m17Model("mjcf/kinepose_imvip22.xml");
  }
  std::shared_ptr<const Model> model;
};

Eigen::VectorXd randomPose(const Model& model, std::mt19937_64& rng) {
  const mjModel* m = model.mj.get();
  Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(m->qpos0, m->nq);
  std::uniform_real_distribution<double> u(0, 1);
  for (const ScalarJoint& sj : model.scalar_joints) q[sj.qpos] = sj.lower + (sj.upper - sj.lower) * (0.1 + 0.8 * u(rng));
  Eigen::Vector4d quat(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
  q.segment<4>(model.root_qpos + 3) = quat.normalized();
  return q;
}

KeypointSequence keypointsOf(const Model& model, Workspace& ws, const Eigen::VectorXd& q) {
  KeypointSequence kp;
  kp.frames = 1;
  kp.keypoints = static_cast<int>(model.layout.keypoints.size());
  kp.xyz.resize(3 * kp.keypoints);
  keypointsAt(model, ws, q, kp.xyz.data());
  return kp;
}

// Targets taken from the model's own link vectors at q (the layout may point a model link at
// another keypoint's site, so keypoints alone would not give exactly zero).
FrameTargets targetsOfPose(const Model& model, Workspace& ws, const Eigen::VectorXd& q) {
  ws.qpos = q;
  updateKinematics(model, ws);
  FrameTargets targets;
  auto fill = [&](const std::vector<SiteLink>& links, std::vector<Eigen::Vector3d>& dirs, std::vector<char>& present,
                  int& count) {
    for (const SiteLink& link : links) {
      const Eigen::Map<const Eigen::Vector3d> a(ws.data->site_xpos + 3 * link.site_from);
      const Eigen::Map<const Eigen::Vector3d> b(ws.data->site_xpos + 3 * link.site_to);
      dirs.push_back((b - a).normalized());
      present.push_back(1);
      ++count;
    }
  };
  fill(model.local_links, targets.local, targets.local_present, targets.local_count);
  fill(model.global_links, targets.global, targets.global_present, targets.global_count);
  return targets;
}

TEST_F(LinkLossTest, LossIsZeroWhenTheTargetsAreTheModelsOwnLinks) {
  Workspace ws(*model);
  std::mt19937_64 rng(5);
  const Eigen::VectorXd q = randomPose(*model, rng);
  const FrameTargets targets = targetsOfPose(*model, ws, q);
  EXPECT_NEAR(linkDirectionLoss(*model, ws, targets, 0, nullptr), 0, 1e-7);
  EXPECT_NEAR(linkDirectionLoss(*model, ws, targets, 1e-3, nullptr), 0, 1e-12);
}

TEST_F(LinkLossTest, KeypointsOfAPoseGiveOneTargetPerLink) {
  Workspace ws(*model);
  std::mt19937_64 rng(4);
  const KeypointSequence kp = keypointsOf(*model, ws, randomPose(*model, rng));
  FrameTargets targets;
  observedTargets(*model, kp, 0, &targets);
  // Every keypoint is there: every link of the layout, no bridge.
  EXPECT_EQ(targets.local_count, static_cast<int>(model->layout_local_links));
  EXPECT_EQ(targets.global_count, static_cast<int>(model->global_links.size()));
  for (size_t i = 0; i < model->local_links.size(); ++i) {
    EXPECT_EQ(targets.local_present[i], !model->local_links[i].bridge()) << i;
    if (targets.local_present[i]) EXPECT_NEAR(targets.local[i].norm(), 1.0, 1e-12);
  }
}

TEST_F(LinkLossTest, QuarterTurnOfEveryTargetCostsHalfPiPerTerm) {
  // Every observed link rotated 90 degrees about an axis perpendicular to it: each angle is
  // pi/2, so both means are pi/2 and L_frame = pi.
  Workspace ws(*model);
  updateKinematics(*model, ws);
  FrameTargets targets;
  KeypointSequence kp = keypointsOf(*model, ws, ws.qpos);
  observedTargets(*model, kp, 0, &targets);
  auto turn = [&](const std::vector<SiteLink>& links, std::vector<Eigen::Vector3d>& dirs) {
    for (size_t i = 0; i < links.size(); ++i) {
      const Eigen::Vector3d axis = dirs[i].unitOrthogonal();
      dirs[i] = axis.cross(dirs[i]).normalized();
    }
  };
  turn(model->local_links, targets.local);
  turn(model->global_links, targets.global);
  EXPECT_NEAR(linkDirectionLoss(*model, ws, targets, 0, nullptr), M_PI, 1e-9);
  EXPECT_NEAR(meanLinkAngle(*model, ws, targets), M_PI / 2, 1e-9);
}

// A bridge is a target only where every keypoint it spans is missing and its own two are there,
// pointing from one to the other as the keypoints do; the model then matches it like any link.
TEST_F(LinkLossTest, ABridgeCountsOnlyWhereEveryKeypointItSpansIsMissing) {
  Workspace ws(*model);
  std::mt19937_64 rng(8);
  const Eigen::VectorXd pose = randomPose(*model, rng);
  KeypointSequence kp = keypointsOf(*model, ws, pose);
  const int pelvis = model->layout.keypointIndex("pelvis"), hip = model->layout.keypointIndex("hip_r"),
            knee = model->layout.keypointIndex("knee_r"), ankle = model->layout.keypointIndex("ankle_r");
  auto bridge = [&](int from, int to) {
    for (size_t i = model->layout_local_links; i < model->local_links.size(); ++i) {
      if (model->local_links[i].keypoint_from == from && model->local_links[i].keypoint_to == to) return i;
    }
    ADD_FAILURE() << "no bridge";
    return size_t{0};
  };
  const size_t over_knee = bridge(hip, ankle), over_hip_and_knee = bridge(pelvis, ankle);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  FrameTargets targets;
  kp.point(0, knee).setConstant(nan);
  observedTargets(*model, kp, 0, &targets);
  ASSERT_TRUE(targets.local_present[over_knee]);
  EXPECT_FALSE(targets.local_present[over_hip_and_knee]);  // the hip is there
  EXPECT_NEAR((targets.local[over_knee] - (kp.point(0, ankle) - kp.point(0, hip)).normalized()).norm(), 0, 1e-12);
  // Two local links went, one bridge came; the pose the keypoints came from points it exactly.
  EXPECT_EQ(targets.local_count, static_cast<int>(model->layout_local_links) - 2 + 1);
  ws.qpos = pose;
  updateKinematics(*model, ws);
  Eigen::Vector3d unit;
  double length = 0;
  ASSERT_TRUE(modelLinkVector(ws, model->local_links[over_knee], &unit, &length));
  EXPECT_NEAR((unit - targets.local[over_knee]).norm(), 0, 1e-9);
  kp.point(0, hip).setConstant(nan);
  observedTargets(*model, kp, 0, &targets);
  EXPECT_FALSE(targets.local_present[over_knee]);  // its own start is missing
  EXPECT_TRUE(targets.local_present[over_hip_and_knee]);
}

// With BridgeUse::EveryFrame a bridge is a target wherever its own two keypoints are seen, and it
// adds to the frame's mean without sharing it: the count divides by the bones (and a bridge only
// where it stands in for them).
TEST_F(LinkLossTest, EveryFrameBridgesAddToTheMeanWithoutSharingIt) {
  Workspace ws(*model);
  std::mt19937_64 rng(9);
  const Eigen::VectorXd pose = randomPose(*model, rng);
  KeypointSequence kp = keypointsOf(*model, ws, pose);
  const size_t own = model->layout_local_links, all = model->local_links.size();
  ASSERT_GT(all, own);
  FrameTargets over_missing, every_frame;
  observedTargets(*model, kp, 0, &over_missing);
  observedTargets(*model, kp, 0, &every_frame, BridgeUse::EveryFrame);
  EXPECT_EQ(over_missing.local_count, static_cast<int>(own));
  EXPECT_EQ(every_frame.local_count, static_cast<int>(own));
  for (size_t i = own; i < all; ++i) {
    const SiteLink& link = model->local_links[i];
    EXPECT_FALSE(over_missing.local_present[i]);
    ASSERT_TRUE(every_frame.local_present[i]);
    const Eigen::Vector3d seen = (kp.point(0, link.keypoint_to) - kp.point(0, link.keypoint_from)).normalized();
    EXPECT_NEAR((every_frame.local[i] - seen).norm(), 0, 1e-12);
  }
  // The pose the keypoints came from fits every bridge: they add nothing to its loss (which is
  // not zero: the paper's chain points one pelvis-to-spine link at another site than the spine
  // keypoint's), and to another pose's they add.
  ws.qpos = pose;
  updateKinematics(*model, ws);
  EXPECT_NEAR(linkDirectionLoss(*model, ws, every_frame, 0, nullptr),
              linkDirectionLoss(*model, ws, over_missing, 0, nullptr), 1e-12);
  ws.qpos = randomPose(*model, rng);
  updateKinematics(*model, ws);
  EXPECT_GT(linkDirectionLoss(*model, ws, every_frame, 0, nullptr),
            linkDirectionLoss(*model, ws, over_missing, 0, nullptr));
  // Without the right knee: the bridge over it stands in for its two bones and counts; the one
  // from the pelvis, over the hip that is still there, only adds.
  const int knee = model->layout.keypointIndex("knee_r");
  kp.point(0, knee).setConstant(std::numeric_limits<double>::quiet_NaN());
  observedTargets(*model, kp, 0, &every_frame, BridgeUse::EveryFrame);
  EXPECT_EQ(every_frame.local_count, static_cast<int>(own) - 2 + 1);
}

TEST_F(LinkLossTest, MissingKeypointDropsItsLinksOutOfTheMeans) {
  Workspace ws(*model);
  std::mt19937_64 rng(6);
  KeypointSequence kp = keypointsOf(*model, ws, randomPose(*model, rng));
  const int wrist = model->layout.keypointIndex("wrist_l");
  kp.point(0, wrist).setConstant(std::numeric_limits<double>::quiet_NaN());
  FrameTargets targets;
  observedTargets(*model, kp, 0, &targets);
  EXPECT_EQ(targets.local_count, static_cast<int>(model->layout_local_links) - 1);
  EXPECT_EQ(targets.global_count, static_cast<int>(model->global_links.size()) - 1);
}

// Central differences of the loss in MuJoCo's tangent space (mj_integratePos) against the
// analytic gradient, at random poses with random targets (angles far from zero) and with
// smoothing on targets close to the pose.
void checkGradient(const Model& model, Workspace& ws, const FrameTargets& targets, const Eigen::VectorXd& q,
                   double smoothing) {
  const mjModel* m = model.mj.get();
  ws.qpos = q;
  updateKinematics(model, ws);
  updateLinkJacobians(model, ws);
  ws.grad_dof.setZero();
  linkDirectionLoss(model, ws, targets, smoothing, &ws.grad_dof);
  const Eigen::VectorXd analytic = ws.grad_dof;
  Eigen::VectorXd numeric(m->nv);
  const double h = 1e-6;
  for (int i = 0; i < m->nv; ++i) {
    Eigen::VectorXd dv = Eigen::VectorXd::Zero(m->nv);
    double f[2];
    for (int side = 0; side < 2; ++side) {
      dv[i] = side ? -h : h;
      Eigen::VectorXd qq = q;
      mj_integratePos(m, qq.data(), dv.data(), 1.0);
      ws.qpos = qq;
      updateKinematics(model, ws);
      f[side] = linkDirectionLoss(model, ws, targets, smoothing, nullptr);
    }
    numeric[i] = (f[0] - f[1]) / (2 * h);
  }
  EXPECT_LT((analytic - numeric).norm(), kGradientTolerance * std::max(1.0, numeric.norm()))
      << "analytic " << analytic.transpose() << "\nnumeric  " << numeric.transpose();
}

TEST_F(LinkLossTest, GradientMatchesFiniteDifferences) {
  Workspace ws(*model);
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 5; ++trial) {
    const KeypointSequence kp = keypointsOf(*model, ws, randomPose(*model, rng));
    FrameTargets targets;
    observedTargets(*model, kp, 0, &targets);
    checkGradient(*model, ws, targets, randomPose(*model, rng), 0.0);
  }
}

TEST_F(LinkLossTest, SmoothedGradientMatchesFiniteDifferencesNearTheSolution) {
  Workspace ws(*model);
  std::mt19937_64 rng(8);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = randomPose(*model, rng);
    Eigen::VectorXd nearby = q;
    for (const ScalarJoint& sj : model->scalar_joints) nearby[sj.qpos] += 2e-3 * ((trial + sj.dof) % 3 - 1);
    const KeypointSequence kp = keypointsOf(*model, ws, nearby);
    FrameTargets targets;
    observedTargets(*model, kp, 0, &targets);
    checkGradient(*model, ws, targets, q, 1e-3);
  }
}

}  // namespace
}  // namespace kinefit::internal
