// Patches of frames (algorithm 2_M): the patch objective's gradient against finite differences,
// and a jointly fitted patch that stays on the keypoints and moves less than frame by frame.
#include <random>
#include <sstream>

#include "solve/fit_variables.hpp"
#include "model/layout.hpp"
#include "solve/patch_fit.hpp"
#include "eval/synthetic.hpp"
#include "solve/temporal_term.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

class PatchFitTest : public test::MujocoFixture {
 protected:
  void SetUp() override {
    test::MujocoFixture::SetUp();
    model = test::loadH36m17Model("mjcf/kinepose_imvip22.xml");
    SyntheticOptions synth;
    synth.frames = 4;
    synth.max_step = 0.05;
    motion = synthesizeMotion(*model, synth);
    targets.resize(4);
    for (int f = 0; f < 4; ++f) observedTargets(*model, motion.keypoints, f, &targets[f]);
  }
  std::shared_ptr<const Model> model;
  SyntheticMotion motion;
  std::vector<FrameTargets> targets;
};

TEST_F(PatchFitTest, PatchObjectiveGradientMatchesFiniteDifferences) {
  Workspace ws(*model);
  const int n = model->variableCount();
  const Eigen::VectorXd reference = motion.qpos.row(0).transpose();
  std::vector<double> x(4 * n), previous(n);
  std::mt19937_64 rng(2);
  std::normal_distribution<double> noise(0, 0.05);
  for (int f = 0; f < 4; ++f) qposToVariablesAround(*model, motion.qpos.row(f).transpose(), reference, x.data() + f * n);
  qposToVariablesAround(*model, motion.qpos.row(0).transpose(), reference, previous.data());
  for (double& v : x) v += noise(rng);  // away from the solution and from every kink
  PatchFitOptions options;
  options.lambda = 0.5;
  options.temporal_smoothing = 1e-2;
  std::vector<double> grad(x.size(), 0.0);
  patchObjective(*model, ws, targets, reference, options, x.data(), previous.data(), previous.data(), grad.data());
  const double h = 1e-6;
  for (size_t i = 0; i < x.size(); ++i) {
    std::vector<double> xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    const double numeric = (patchObjective(*model, ws, targets, reference, options, xp.data(), previous.data(), previous.data(), nullptr) -
                            patchObjective(*model, ws, targets, reference, options, xm.data(), previous.data(), previous.data(), nullptr)) /
                           (2 * h);
    EXPECT_NEAR(grad[i], numeric, 1e-6) << "variable " << i;
  }
}

TEST_F(PatchFitTest, LargerLambdaTradesLinkErrorForLessMotion) {
  Workspace ws(*model);
  const int n = model->variableCount();
  auto motionAndError = [&](double lambda, double* mean_angle) {
    PatchFitOptions options;
    options.lambda = lambda;
    QposTrajectory solved;
    fitPatch(*model, ws, targets, motion.qpos, nullptr, nullptr, options, &solved);
    std::vector<double> x(4 * n);
    for (int f = 0; f < 4; ++f) qposToVariablesAround(*model, solved.row(f).transpose(), solved.row(0).transpose(), x.data() + f * n);
    *mean_angle = 0;
    for (int f = 0; f < 4; ++f) {
      ws.qpos = solved.row(f).transpose();
      updateKinematics(*model, ws);
      *mean_angle += meanLinkAngle(*model, ws, targets[f]) / 4;
    }
    return temporalTerm(x.data(), 4, n, nullptr, nullptr, 0.0, 0.0, nullptr);
  };
  double error_small = 0, error_large = 0;
  const double motion_small = motionAndError(0.001, &error_small);
  const double motion_large = motionAndError(2.0, &error_large);
  EXPECT_LT(error_small, 0.1 * M_PI / 180);  // nearly on the keypoints
  EXPECT_LT(motion_large, motion_small);
  EXPECT_GT(error_large, error_small);
}

TEST_F(PatchFitTest, VariableBlocksPartitionTheVariablesAndDoNotInteract) {
  const int n = model->variableCount();
  const std::vector<std::vector<int>> blocks = patchVariableBlocks(*model);
  ASSERT_GE(blocks.size(), 3u);  // trunk, legs, arms at least
  std::vector<int> owner(n, -1);
  for (size_t b = 0; b < blocks.size(); ++b) {
    for (int i : blocks[b]) {
      ASSERT_GE(i, 0);
      ASSERT_LT(i, n);
      EXPECT_EQ(owner[i], -1) << "variable " << i << " in two blocks";
      owner[i] = static_cast<int>(b);
    }
  }
  for (int i = 0; i < n; ++i) EXPECT_NE(owner[i], -1) << "variable " << i << " in no block";
  for (int i = 0; i < 3; ++i) EXPECT_EQ(owner[i], 0) << "the root rotation belongs to the trunk";
  // Moving a variable of one non-trunk block leaves the gradient of every other non-trunk block
  // unchanged: given the trunk, the blocks' terms are independent.
  Workspace ws(*model);
  ws.qpos_start = motion.qpos.row(1).transpose();
  std::vector<double> x(n), g0(n), g1(n);
  qposToVariables(*model, ws.qpos_start, x.data());
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0, 0.2);
  for (double& v : x) v += noise(rng);
  FrameFitOptions options;
  frameObjective(*model, ws, targets[1], options, x.data(), g0.data());
  for (int i = 0; i < n; ++i) {
    if (owner[i] == 0) continue;
    std::vector<double> xp = x;
    xp[i] += 0.3;
    frameObjective(*model, ws, targets[1], options, xp.data(), g1.data());
    for (int j = 0; j < n; ++j) {
      if (owner[j] == 0 || owner[j] == owner[i]) continue;
      EXPECT_NEAR(g1[j], g0[j], 1e-12) << "variable " << i << " moves the gradient of variable " << j;
    }
  }
}

TEST_F(PatchFitTest, BlockSweepsReachTheObjectiveOfTheJointSolveAlone) {
  Workspace ws(*model);
  QposTrajectory start = motion.qpos, solved;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0, 0.03);
  for (int f = 0; f < start.rows(); ++f) {
    for (const ScalarJoint& sj : model->scalar_joints) start(f, sj.qpos) += noise(rng);
  }
  PatchFitOptions joint_only;
  joint_only.block_sweeps = 0;
  joint_only.ftol_abs = 1e-9;
  const double f_joint = fitPatch(*model, ws, targets, start, nullptr, nullptr, joint_only, &solved).objective;
  const double f_blocks = fitPatch(*model, ws, targets, start, nullptr, nullptr, PatchFitOptions(), &solved).objective;
  EXPECT_LT(f_blocks, f_joint + 1e-4);
}

}  // namespace
}  // namespace kinefit::internal
