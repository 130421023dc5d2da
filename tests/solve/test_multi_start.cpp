// Frames fitted without an estimate of their own pose: the starts, and 1a, which starts every
// frame from rest, out of the wrong basin that a rest start can end in.
#include <sstream>

#include "eval/metrics.hpp"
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

}  // namespace
}  // namespace kinefit::internal
