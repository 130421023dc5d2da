// The least-squares link residuals: zero at the generating pose, Jacobian against finite
// differences, Huber cost continuous at its threshold, normal equations from the sparse assembly.
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "model/layout.hpp"
#include "solve/link_residuals.hpp"
#include "model/so3.hpp"
#include "eval/synthetic.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

class LinkResidualsTest : public test::MujocoFixture {
 protected:
  void SetUp() override {
    test::MujocoFixture::SetUp();
    model = test::loadH36m17Model("mjcf/humanoid.xml");
    motion = test::synthesize(*model, 2);
    observedTargets(*model, motion.keypoints, 1, &targets);
  }
  std::shared_ptr<const Model> model;
  SyntheticMotion motion;
  FrameTargets targets;
};

TEST_F(LinkResidualsTest, ColumnsAreTheRootRotationAndTheObservableJoints) {
  const FitColumns columns = fitColumns(*model);
  EXPECT_EQ(columns.size(), 3 + static_cast<int>(observableJoints(*model).size()));
  EXPECT_LT(columns.size(), 3 + static_cast<int>(model->scalar_joints.size()));  // wrists etc. are unseen
}

TEST_F(LinkResidualsTest, CostIsZeroAtThePoseThatMadeTheKeypoints) {
  Workspace ws(*model);
  ws.qpos = motion.qpos.row(1).transpose();
  updateKinematics(*model, ws);
  EXPECT_LT(linkResiduals(*model, ws, targets, fitColumns(*model), ResidualOptions(), nullptr), 1e-20);
}

TEST_F(LinkResidualsTest, JacobianMatchesFiniteDifferences) {
  const FitColumns columns = fitColumns(*model);
  Workspace ws(*model);
  ResidualBuffers buffers(*model, columns);
  ResidualOptions options;
  options.neutral_weight = 1e-2;
  const Eigen::VectorXd q0 = motion.qpos.row(0).transpose();  // away from frame 1's targets
  ws.qpos = q0;
  updateKinematics(*model, ws);
  updateLinkJacobians(*model, ws);
  linkResiduals(*model, ws, targets, columns, options, &buffers);
  const Eigen::MatrixXd analytic = buffers.J.topRows(buffers.rows);
  const Eigen::VectorXd r0 = buffers.r.head(buffers.rows);
  const double h = 1e-6;
  for (int c = 0; c < columns.size(); ++c) {
    Eigen::VectorXd q = q0;
    if (c < 3) {
      Eigen::Vector3d w = Eigen::Vector3d::Zero();
      w[c] = h;
      const Eigen::Quaterniond root = quaternionFromWxyz(q.data() + model->root_qpos + 3) * expQuaternion(w);
      quaternionToWxyz(root, q.data() + model->root_qpos + 3);
    } else {
      q[columns.qpos[c]] += h;
    }
    ws.qpos = q;
    updateKinematics(*model, ws);
    updateLinkJacobians(*model, ws);
    linkResiduals(*model, ws, targets, columns, options, &buffers);
    const Eigen::VectorXd numeric = (buffers.r.head(buffers.rows) - r0) / h;
    EXPECT_LT((numeric - analytic.col(c)).norm(), 1e-5 * std::max(1.0, numeric.norm())) << "column " << c;
  }
}

TEST_F(LinkResidualsTest, HuberCostGrowsLinearlyBeyondItsThreshold) {
  Workspace ws(*model);
  ws.qpos = Eigen::Map<const Eigen::VectorXd>(model->mj->qpos0, model->mj->nq);  // far from the targets
  updateKinematics(*model, ws);
  const FitColumns columns = fitColumns(*model);
  ResidualOptions plain, robust;
  robust.huber = 0.05;
  EXPECT_LT(linkResiduals(*model, ws, targets, columns, robust, nullptr),
            linkResiduals(*model, ws, targets, columns, plain, nullptr));
}

// Two routes to the Gauss-Newton system: J^T J and J^T r from the residual rows (MuJoCo's site
// Jacobians after mj_kinematics), and the link-by-link sparse assembly (motion axes, shared
// chains summed in one tree pass) on a workspace that only the fast solver's kinematics
// filled, at poses of the model's own motion. columns: fitColumns(model) when empty.
void expectNormalEquationsAgree(const Model& model, int frames, FitColumns columns = {}) {
  const SyntheticMotion motion = test::synthesize(model, frames);
  if (columns.dofs.empty()) columns = fitColumns(model);
  Workspace ws(model);
  ResidualBuffers buffers(model, columns);
  ResidualOptions options;
  options.neutral_weight = 1e-2;
  options.huber = 0.02;  // some links beyond it: the rows are reweighted the same way
  options.unsteady_link_weight = 0.3;
  setJointPrior(model, 0.3, &options);  // a strong pull on springs and narrow ranges
  std::mt19937 rng(5);
  std::normal_distribution<double> normal(0.0, 0.05);
  for (int f = 0; f < frames; ++f) {
    FrameTargets targets;
    observedTargets(model, motion.keypoints, std::min(f + 1, frames - 1), &targets);
    ws.qpos = motion.qpos.row(f).transpose();
    for (int c = 0; c < columns.size(); ++c) {
      if (columns.qpos[c] >= 0 && std::isfinite(columns.lower[c])) ws.qpos[columns.qpos[c]] += normal(rng);
    }
    updateKinematics(model, ws);
    updateLinkJacobians(model, ws);
    const double cost = linkResiduals(model, ws, targets, columns, options, &buffers);
    const Eigen::MatrixXd J = buffers.J.topRows(buffers.rows);
    const Eigen::VectorXd r = buffers.r.head(buffers.rows);
    Workspace fast(model);
    fast.qpos = ws.qpos;
    updateLinkSitePositions(model, fast);
    Eigen::MatrixXd hessian(columns.size(), columns.size());
    Eigen::VectorXd gradient(columns.size());
    EXPECT_NEAR(linkNormalEquations(model, fast, targets, columns, options, &buffers, &hessian, &gradient), cost, 1e-15);
    EXPECT_LT((hessian - J.transpose() * J).norm(), 1e-12 * (J.transpose() * J).norm()) << model.name << " frame " << f;
    EXPECT_LT((gradient - J.transpose() * r).norm(), 1e-12 * std::max(1.0, (J.transpose() * r).norm()))
        << model.name << " frame " << f;
    EXPECT_NEAR(linkNormalEquations(model, fast, targets, columns, options, &buffers, nullptr, nullptr), cost, 1e-15);
  }
}

// The joint prior as MAP: weight c sigma^2 k (c = 1 / local links) towards springref where a joint
// has a stiffness k (the toes), c sigma^2 / (half range)^2 towards qpos0 for the other limited
// joints, none for knees and elbows, and none at all for exact keypoints.
TEST_F(LinkResidualsTest, TheJointPriorWeighsSpringsAndRangesByTheKeypointNoise) {
  const auto feet = loadModel(test::repoPath("mjcf/humanoid.xml"), readLayout(test::repoPath("models/body25b.xml")));
  const mjModel* m = feet->mj.get();
  ResidualOptions options;
  setJointPrior(*feet, 0.05, &options);
  ASSERT_EQ(options.prior_weight.size(), m->nq);
  const double c = 1.0 / feet->layout_local_links;
  int springs = 0, ranges = 0, bends = 0;
  for (const ScalarJoint& joint : feet->scalar_joints) {
    const int j = joint.joint, a = joint.qpos;
    const std::string name = mj_id2name(m, mjOBJ_JOINT, j);
    const double half = 0.5 * (m->jnt_range[2 * j + 1] - m->jnt_range[2 * j]);
    if (m->jnt_stiffness[j] > 0) {
      ++springs;
      EXPECT_NEAR(options.prior_weight[a], c * 0.05 * 0.05 * m->jnt_stiffness[j], 1e-15) << name;
      EXPECT_EQ(options.prior_target[a], m->qpos_spring[a]) << name;
    } else if (joint.bend) {
      ++bends;
      EXPECT_EQ(options.prior_weight[a], 0.0) << name;
    } else {
      ASSERT_TRUE(m->jnt_limited[j]) << name;
      ++ranges;
      EXPECT_NEAR(options.prior_weight[a], c * 0.05 * 0.05 / (half * half), 1e-12) << name;
      EXPECT_EQ(options.prior_target[a], m->qpos0[a]) << name;
    }
  }
  EXPECT_EQ(springs, 2);  // the toes
  EXPECT_EQ(bends, 4);    // knees and elbows
  EXPECT_GT(ranges, 20);
  setJointPrior(*feet, 0.0, &options);
  EXPECT_EQ(options.prior_weight.maxCoeff(), 0.0);
  // The paper's model has no springs: its spine's +-2.9 deg joints weigh most.
  const auto paper = test::loadH36m17Model("mjcf/kinepose_imvip22.xml");
  setJointPrior(*paper, 0.05, &options);
  ASSERT_EQ(options.prior_weight.size(), paper->mj->nq);
  const int spine = paper->mj->jnt_qposadr[mj_name2id(paper->mj.get(), mjOBJ_JOINT, "SpineUp_z")];
  const int knee = paper->mj->jnt_qposadr[mj_name2id(paper->mj.get(), mjOBJ_JOINT, "KneeR_y")];
  EXPECT_EQ(options.prior_weight.maxCoeff(), options.prior_weight[spine]);
  EXPECT_EQ(options.prior_weight[knee], 0.0);
}

// The prior pulls a joint only in frames where a present local link turns it: without the elbow
// keypoint nothing shows the shoulder (the thorax-to-shoulder link passes through its hinges), and
// the shoulder is left to the frames around it.
TEST_F(LinkResidualsTest, TheJointPriorSkipsJointsThatNoPresentLinkShows) {
  const auto paper = test::loadH36m17Model("mjcf/kinepose_imvip22.xml");
  const mjModel* m = paper->mj.get();
  const FitColumns columns = fitColumns(*paper);
  ResidualOptions options;
  setJointPrior(*paper, 0.05, &options);
  SyntheticMotion motion = test::synthesize(*paper, 2);
  Workspace ws(*paper);
  ws.qpos = motion.qpos.row(1).transpose();
  const int shoulder_qpos = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "ShoulderL_y")];
  ws.qpos[shoulder_qpos] += 0.3;  // off the truth and off rest: the prior and the links both pull
  updateLinkSitePositions(*paper, ws);
  int shoulder = -1;
  for (int c = 0; c < columns.size(); ++c) shoulder = columns.qpos[c] == shoulder_qpos ? c : shoulder;
  ASSERT_GE(shoulder, 0);
  ResidualBuffers buffers(*paper, columns);
  Eigen::MatrixXd hessian(columns.size(), columns.size());
  Eigen::VectorXd gradient(columns.size());
  auto shoulderGradient = [&](const KeypointSequence& keypoints) {
    FrameTargets frame;
    observedTargets(*paper, keypoints, 1, &frame);
    linkNormalEquations(*paper, ws, frame, columns, options, &buffers, &hessian, &gradient);
    return gradient[shoulder];
  };
  EXPECT_GT(std::abs(shoulderGradient(motion.keypoints)), 1e-6);
  KeypointSequence without_elbow = motion.keypoints;
  without_elbow.point(1, paper->layout.keypointIndex("elbow_l")).setConstant(std::nan(""));
  without_elbow.point(1, paper->layout.keypointIndex("wrist_l")).setConstant(std::nan(""));
  EXPECT_EQ(shoulderGradient(without_elbow), 0.0) << "no link shows the shoulder, so neither may the prior";
  // The cost agrees with and without buffers.
  FrameTargets frame;
  observedTargets(*paper, without_elbow, 1, &frame);
  EXPECT_NEAR(linkResiduals(*paper, ws, frame, columns, options, nullptr),
              linkNormalEquations(*paper, ws, frame, columns, options, &buffers, nullptr, nullptr), 1e-15);
}

TEST_F(LinkResidualsTest, NormalEquationsAgreeWithTheResidualJacobian) {
  expectNormalEquationsAgree(*model, 5);
  expectNormalEquationsAgree(*test::loadH36m17Model("mjcf/kinepose_imvip22.xml"), 5);
}

TEST_F(LinkResidualsTest, NormalEquationsAgreeForColumnsInAnyOrder) {
  // Columns that are not parent-first (here: the joints reversed, then the root's translation
  // last, as the contact stage orders its own) leave no chain for the tree pass; every column
  // is then assembled with its link, including those that move both of its sites, and a
  // translation of both sites moves no link.
  FitColumns columns = fitColumns(*model);
  std::reverse(columns.dofs.begin() + 3, columns.dofs.end());
  std::reverse(columns.qpos.begin() + 3, columns.qpos.end());
  std::reverse(columns.lower.begin() + 3, columns.lower.end());
  std::reverse(columns.upper.begin() + 3, columns.upper.end());
  for (int k = 0; k < 3; ++k) {
    columns.dofs.push_back(model->root_dof + k);
    columns.qpos.push_back(model->root_qpos + k);
    columns.lower.push_back(-std::numeric_limits<double>::infinity());
    columns.upper.push_back(std::numeric_limits<double>::infinity());
  }
  const ResidualBuffers buffers(*model, columns);
  for (const auto* splits : {&buffers.local_split, &buffers.global_split}) {
    for (const ResidualBuffers::LinkSplit& split : *splits) EXPECT_EQ(split.shared_last, -1);
  }
  expectNormalEquationsAgree(*model, 3, columns);
}

TEST_F(LinkResidualsTest, SharedColumnsAreTheChainsAboveBothSites) {
  // Every link's columns that move both its sites form the chain above its deepest one, so
  // the tree pass takes them all; a local link along a limb moves both of its sites with every
  // column it touches.
  const FitColumns columns = fitColumns(*model);
  const ResidualBuffers buffers(*model, columns);
  for (size_t i = 0; i < model->local_links.size(); ++i) {
    const ResidualBuffers::LinkSplit& split = buffers.local_split[i];
    for (char moves : split.single_moves) EXPECT_NE(moves, ResidualBuffers::kMovesTo | ResidualBuffers::kMovesFrom);
    EXPECT_TRUE(!split.single.empty() || split.shared_last >= 0);
  }
  const int elbow_to_wrist = [&] {
    for (size_t i = 0; i < model->local_links.size(); ++i) {
      const SiteLink& link = model->local_links[i];
      if (model->layout.keypoints[link.keypoint_to] == "wrist_r") return static_cast<int>(i);
    }
    return -1;
  }();
  ASSERT_GE(elbow_to_wrist, 0);
  EXPECT_TRUE(buffers.local_split[elbow_to_wrist].single.empty());
  EXPECT_GE(buffers.local_split[elbow_to_wrist].shared_last, 0);
}

TEST_F(LinkResidualsTest, SplitKinematicsGiveTheSameJacobiansAsTheWholeUpdate) {
  Workspace whole(*model), split(*model);
  whole.qpos = split.qpos = motion.qpos.row(1).transpose();
  updateKinematics(*model, whole);
  updateLinkJacobians(*model, whole);
  updateSitePositions(*model, split);
  updateComPositions(*model, split);
  updateLinkJacobians(*model, split);
  for (int site : model->link_sites) EXPECT_EQ(whole.site_jac[site], split.site_jac[site]) << "site " << site;
}

}  // namespace
}  // namespace kinefit::internal
