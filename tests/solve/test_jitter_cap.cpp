// The jitter cap: the roughness ratio (the physics checks' jitter ratio) on known answers, and
// the sequence fit's cap on keypoints whose elbows wander while the hands stay, as a monocular
// lifter's do: met, by a stronger acceleration prior, and nothing done where it is met.
#include <Eigen/Core>
#include <cmath>

#include "eval/synthetic.hpp"
#include "solve/jitter_cap.hpp"
#include "solve/jitter_search.hpp"
#include "solve/sequence_fit.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

class JitterCapTest : public test::MujocoFixture {};

SyntheticMotion smoothMotion(const Model& model) {
  return test::synthesize(model, 60, 5);
}

// The keypoints with each elbow thrown out of its arm's plane by +-share of the forearm on
// alternate frames while shoulder and wrist stay, as a lifter's elbow wanders in depth: both
// bones of the arm change direction and length, the hand does not move.
KeypointSequence withWanderingElbows(const Model& model, const KeypointSequence& keypoints, double share) {
  KeypointSequence wandering = keypoints;
  for (const char* side : {"_l", "_r"}) {
    const int shoulder = model.layout.keypointIndex(std::string("shoulder") + side);
    const int elbow = model.layout.keypointIndex(std::string("elbow") + side);
    const int wrist = model.layout.keypointIndex(std::string("wrist") + side);
    for (int f = 0; f < keypoints.frames; ++f) {
      const Eigen::Vector3d s = keypoints.point(f, shoulder), e = keypoints.point(f, elbow), w = keypoints.point(f, wrist);
      const Eigen::Vector3d out = (e - s).cross(w - e).normalized();
      const Eigen::Vector3d moved = e + (f % 2 ? share : -share) * (w - e).norm() * out;
      for (int i = 0; i < 3; ++i) wandering.xyz[(static_cast<size_t>(f) * keypoints.keypoints + elbow) * 3 + i] = moved[i];
    }
  }
  return wandering;
}

TEST_F(JitterCapTest, TheModelsOwnMotionIsExactlyAsRoughAsItsKeypoints) {
  const auto model = test::loadH36m17Model("mjcf/humanoid.xml");
  const SyntheticMotion motion = smoothMotion(*model);
  Workspace ws(*model);
  const Roughness own = measureRoughness(*model, ws, motion.keypoints, motion.qpos, 1.0);
  EXPECT_EQ(own.frames, motion.keypoints.frames - 2);
  EXPECT_GT(own.points, 0);
  EXPECT_NEAR(own.ratio(), 1.0, 1e-9);
  // At scale 2 the keypoints count twice: half the keypoints, the same ratio.
  KeypointSequence half = motion.keypoints;
  for (double& v : half.xyz) v *= 0.5;
  EXPECT_NEAR(measureRoughness(*model, ws, half, motion.qpos, 2.0).ratio(), 1.0, 1e-9);
  // A floor above the keypoints' own mean takes their place.
  const double floor = 10 * own.points / own.frames;
  EXPECT_NEAR(own.ratio(floor), own.sites / (floor * own.frames), 1e-12);
  // Wandering elbows make the keypoints rougher than the motion.
  EXPECT_LT(measureRoughness(*model, ws, withWanderingElbows(*model, motion.keypoints, 0.1), motion.qpos, 1.0).ratio(),
            0.9);
}

TEST_F(JitterCapTest, TheCapMeetsTheRatioWithAStrongerAccelerationPrior) {
  const auto model = test::loadH36m17Model("mjcf/humanoid.xml");
  const SyntheticMotion motion = smoothMotion(*model);
  // Elbows that wander while the hands stay: a rigid fit that follows the bone directions
  // swings the hands with them. The cap asks for a tenth less roughness than the fit has.
  const KeypointSequence keypoints = withWanderingElbows(*model, motion.keypoints, 0.05);
  SequenceFitOptions options;
  options.algorithm = Algorithm::FastSequence;
  options.quiet = true;
  options.scale = 1;
  std::ostringstream log;
  const SequenceFit plain = fitSequence(*model, keypoints, options, log);
  Workspace ws(*model);
  const double plain_ratio = measureRoughness(*model, ws, keypoints, plain.qpos, 1.0).ratio();
  EXPECT_EQ(plain.jitter_cap.acceleration, 0);

  options.jitter_cap = 0.9 * plain_ratio;
  const SequenceFit capped = fitSequence(*model, keypoints, options, log);
  EXPECT_NEAR(capped.jitter_cap.before, plain_ratio, 1e-9);
  EXPECT_LE(capped.jitter_cap.after, options.jitter_cap);
  EXPECT_NEAR(measureRoughness(*model, ws, keypoints, capped.qpos, 1.0).ratio(), capped.jitter_cap.after, 1e-9);
  EXPECT_GT(capped.jitter_cap.acceleration, plain.temporal_acceleration);
  EXPECT_EQ(capped.temporal_acceleration, capped.jitter_cap.acceleration);

  // A cap out of reach stops at the strongest prior, 1e4 times the automatic 1e-3, and says
  // what it reached.
  options.jitter_cap = 0.1 * plain_ratio;
  const SequenceFit unreachable = fitSequence(*model, keypoints, options, log);
  EXPECT_GT(unreachable.jitter_cap.after, options.jitter_cap);
  EXPECT_LT(unreachable.jitter_cap.after, capped.jitter_cap.after);
  EXPECT_NEAR(unreachable.jitter_cap.acceleration, 10.0, 1e-9);

  // A cap the fit meets changes nothing.
  options.jitter_cap = 1.02 * plain_ratio;
  const SequenceFit met = fitSequence(*model, keypoints, options, log);
  EXPECT_EQ(met.jitter_cap.acceleration, 0);
  EXPECT_EQ(met.jitter_cap.before, met.jitter_cap.after);
  EXPECT_EQ(met.qpos, plain.qpos);
}

TEST_F(JitterCapTest, ALongSequenceSearchesOnStretchesAndMeetsTheCapOnTheWhole) {
  // From kProbeFrames frames on, the weight is searched on three stretches of 100 frames and the
  // whole sequence refined once (or a few times, doubling): the cap holds on the whole.
  const auto model = test::loadH36m17Model("mjcf/humanoid.xml");
  const KeypointSequence keypoints = withWanderingElbows(*model, test::synthesize(*model, kProbeFrames, 5).keypoints, 0.05);
  SequenceFitOptions options;
  options.algorithm = Algorithm::FastSequence;
  options.quiet = true;
  options.scale = 1;
  options.jitter_cap = 0.9;
  std::ostringstream log;
  const SequenceFit capped = fitSequence(*model, keypoints, options, log);
  const JitterCap& cap = capped.jitter_cap;
  EXPECT_EQ(cap.target, 0.9);
  EXPECT_EQ(cap.stretch_frames, 300);
  EXPECT_GT(cap.before, 0.9);  // on the stretches, at the automatic weights
  EXPECT_GE(cap.stretch_runs, 2);
  EXPECT_GE(cap.whole_runs, 1);
  EXPECT_LE(cap.after, 0.9);
  EXPECT_GT(cap.acceleration, 1e-3);
  Workspace ws(*model);
  EXPECT_NEAR(measureRoughness(*model, ws, keypoints, capped.qpos, 1.0).ratio(), cap.after, 1e-9);
}

}  // namespace
}  // namespace kinefit::internal
