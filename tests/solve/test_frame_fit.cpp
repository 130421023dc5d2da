// One-frame fits: the objective's gradient against finite differences, and recovery of a random
// in-range pose from the rest pose.
#include <random>
#include <sstream>

#include "solve/fit_variables.hpp"
#include "solve/frame_fit.hpp"
#include "model/layout.hpp"
#include "solve/root_alignment.hpp"
#include "model/so3.hpp"
#include "eval/synthetic.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

class FrameFitTest : public test::MujocoFixture {
 protected:
  void SetUp() override {
    test::MujocoFixture::SetUp();
    model = test::loadH36m17Model("mjcf/kinepose_imvip22.xml");
  }
  Eigen::VectorXd randomPose(std::mt19937_64& rng, double share) const {
    const mjModel* m = model->mj.get();
    Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(m->qpos0, m->nq);
    std::uniform_real_distribution<double> u(0, 1);
    for (const ScalarJoint& sj : model->scalar_joints) {
      const double mid = 0.5 * (sj.lower + sj.upper), half = 0.5 * (sj.upper - sj.lower) * share;
      q[sj.qpos] = mid + half * (2 * u(rng) - 1);
    }
    return q;
  }
  KeypointSequence keypointsOf(const Eigen::VectorXd& q) const {
    Workspace ws(*model);
    KeypointSequence kp;
    kp.frames = 1;
    kp.keypoints = static_cast<int>(model->layout.keypoints.size());
    kp.xyz.resize(3 * kp.keypoints);
    keypointsAt(*model, ws, q, kp.xyz.data());
    return kp;
  }
  std::shared_ptr<const Model> model;
};

TEST_F(FrameFitTest, ObjectiveGradientMatchesFiniteDifferencesInTheVariables) {
  std::mt19937_64 rng(11);
  Workspace ws(*model);
  FrameFitOptions options;
  options.neutral_weight = 0.05;  // large enough that a wrong prior gradient would show
  for (int trial = 0; trial < 4; ++trial) {
    const KeypointSequence kp = keypointsOf(randomPose(rng, 0.8));
    FrameTargets targets;
    observedTargets(*model, kp, 0, &targets);
    ws.qpos_start = randomPose(rng, 0.8);
    std::vector<double> x(model->variableCount());
    qposToVariables(*model, ws.qpos_start, x.data());
    x[0] = 0.3, x[1] = -0.2, x[2] = 0.6;
    std::vector<double> analytic(x.size());
    frameObjective(*model, ws, targets, options, x.data(), analytic.data());
    const double h = 1e-6;
    for (size_t i = 0; i < x.size(); ++i) {
      std::vector<double> xp = x, xm = x;
      xp[i] += h;
      xm[i] -= h;
      const double numeric = (frameObjective(*model, ws, targets, options, xp.data(), nullptr) -
                              frameObjective(*model, ws, targets, options, xm.data(), nullptr)) / (2 * h);
      EXPECT_NEAR(analytic[i], numeric, 1e-6) << "trial " << trial << " variable " << i;
    }
  }
}

TEST_F(FrameFitTest, RecoversABentPoseFromTheRestPoseWithinItsRanges) {
  std::mt19937_64 rng(12);
  Workspace ws(*model);
  const mjModel* m = model->mj.get();
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd truth = randomPose(rng, 0.5);
    for (const ScalarJoint& sj : model->scalar_joints) {
      // Bend one-sided joints (knees, elbows) so that every twist is visible.
      if (sj.lower >= 0 || sj.upper <= 0) truth[sj.qpos] = 0.5 * (sj.lower + sj.upper);
    }
    const Eigen::Quaterniond root(Eigen::AngleAxisd(0.3 * trial, Eigen::Vector3d::UnitZ()));
    quaternionToWxyz(root, truth.data() + model->root_qpos + 3);
    const KeypointSequence kp = keypointsOf(truth);
    FrameTargets targets;
    observedTargets(*model, kp, 0, &targets);
    Eigen::VectorXd start = Eigen::Map<const Eigen::VectorXd>(m->qpos0, m->nq);
    alignRootOrientation(*model, ws, kp, 0, &start);
    Eigen::VectorXd solved;
    const FrameFitResult result = fitFrame(*model, ws, targets, start, FrameFitOptions(), &solved);
    EXPECT_LT(result.mean_angle * 180 / M_PI, 0.1) << "trial " << trial << " status " << result.status;
    for (const ScalarJoint& sj : model->scalar_joints) {
      EXPECT_GE(solved[sj.qpos], sj.lower - 1e-12);
      EXPECT_LE(solved[sj.qpos], sj.upper + 1e-12);
    }
  }
}

TEST_F(FrameFitTest, EmptyFrameKeepsTheStartPose) {
  Workspace ws(*model);
  const mjModel* m = model->mj.get();
  std::mt19937_64 rng(13);
  const Eigen::VectorXd start = randomPose(rng, 0.5);
  FrameTargets empty;
  KeypointSequence kp = keypointsOf(start);
  std::fill(kp.xyz.begin(), kp.xyz.end(), std::numeric_limits<double>::quiet_NaN());
  observedTargets(*model, kp, 0, &empty);
  Eigen::VectorXd solved(m->nq);
  const FrameFitResult result = fitFrame(*model, ws, empty, start, FrameFitOptions(), &solved);
  EXPECT_EQ(result.status, "empty");
  EXPECT_EQ((solved - start).norm(), 0.0);
}

}  // namespace
}  // namespace kinefit::internal
