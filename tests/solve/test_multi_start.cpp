// Frames fitted without an estimate of their own pose: the starts, and 1a, which starts every
// frame from rest, out of the wrong basin that a rest start can end in.
#include <sstream>

#include "eval/metrics.hpp"
#include "kinefit/evaluation.hpp"
#include "kinefit/fit.hpp"
#include "kinefit/option_text.hpp"
#include "util/npy.hpp"
#include "eval/protocol.hpp"
#include "options/algorithm_options.hpp"
#include "solve/multi_start.hpp"
#include "solve/sequence_fit.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

class MultiStartTest : public test::MujocoFixture {};

TEST_F(MultiStartTest, StartsBeginAtRestAndStayInsideTheRanges) {
  const auto model = test::loadH36m17Model("mjcf/kinepose_imvip22.xml");
  const std::vector<Eigen::VectorXd> starts = frameStarts(*model);
  ASSERT_GE(starts.size(), 7u);
  const mjModel* m = model->mj.get();
  EXPECT_EQ(starts.front(), Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(m->qpos0, m->nq)));
  for (const Eigen::VectorXd& q : starts) {
    for (const ScalarJoint& sj : model->scalar_joints) {
      EXPECT_GE(q[sj.qpos], sj.lower);
      EXPECT_LE(q[sj.qpos], sj.upper);
    }
  }
}

// Protocol seed 11's a_bent_2 raises the left arm overhead (shoulder 2.1 rad): from rest, SLSQP
// stopped on the shoulder's bounds in every frame, 0.30 rad MPJAS over the sequence.
TEST_F(MultiStartTest, OneARecoversABentOnlySequenceWhoseRestStartEndsInAWrongBasin) {
  const auto model = test::loadH36m17Model("mjcf/kinepose_imvip22.xml");
  ProtocolOptions protocol;
  protocol.seed = 11;
  protocol.frames = 8;
  protocol.sequences_per_speed = 2;
  for (const ProtocolSequence& s : kineposeProtocol(*model, protocol)) {
    if (s.name != "a_bent_2") continue;
    SequenceFitOptions options = algorithmOptions("1a");
    options.quiet = true;
    std::ostringstream log;
    const SequenceFit fit = fitSequence(*model, s.motion.keypoints, options, log);
    const double error = mpjas(*model, fit.qpos, s.motion.qpos, rotatingBodies(*model));
    RecordProperty("mpjas_rad", std::to_string(error));
    EXPECT_LT(error, 0.03);
    for (const FrameReport& r : fit.frames) EXPECT_LT(r.fit.mean_angle, 0.2 * M_PI / 180);
    return;
  }
  FAIL() << "no a_bent_2 in the protocol";
}

// BODY_25B markers on the humanoid with 1 cm of noise (`kinefit synth --layout body25b --stance
// foot_r --frames 300 --seed 3 --noise 0.01`): the first frame's left arm is abducted 81 deg,
// near the gimbal lock of the shoulder's flexion-abduction-rotation chain. A later start reaches
// a twin with the shoulder at two of its limits (flexion -60, rotation -89 deg against the
// truth's 44 and 5) that fits the noisy markers 1.9% better; the near-tie margin keeps the rest
// start's pose, and the whole sequence then follows the truth.
TEST_F(MultiStartTest, NoiseDoesNotTipAShoulderNearGimbalLockIntoItsTwin) {
  const std::string dir = test::makeTempDir();
  SynthCommand synth;
  synth.out = dir;
  synth.model = test::repoPath("mjcf/humanoid.xml");
  synth.layout = "body25b";
  synth.frames = 300;
  synth.seed = 3;
  synth.stance = "foot_r";
  synth.noise = 0.01;
  synth.quiet = true;
  std::ostringstream out, err;
  ASSERT_EQ(runSynth(synth, out, err), 0);
  const kinefit::Model model = kinefit::Model::load(test::repoPath("mjcf/humanoid.xml"), "body25b");
  KeypointOptions read;
  read.frames = kinefit::parseFrameRange("0:1");
  const KeypointInput input = readKeypoints(model, dir + "/keypoints.csv", read);
  FitOptions options;
  options.algorithm = Algorithm::FastFrames;
  options.checks = false;
  const FitResult fit = kinefit::fit(model, input.keypoints, options);
  const NpyArray truth = readNpy(dir + "/truth_qpos.npy");
  const size_t nq = truth.shape[1];
  const mjModel* m = model.mujoco();
  for (const char* joint : {"shoulder_l_flexion", "shoulder_l_abduction", "shoulder_l_rotation"}) {
    const int address = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, joint)];
    EXPECT_NEAR(fit.qpos(0, address), truth.data[address], 20 * M_PI / 180) << joint;
  }
  EXPECT_EQ(nq, static_cast<size_t>(m->nq));
}

}  // namespace
}  // namespace kinefit::internal
