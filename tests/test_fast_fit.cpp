// kinefit's own solver: recovery on the model's own motion, the temporal refinement carrying an
// extended limb's twist over from later bent frames, and the automatic temporal weight.
#include <random>
#include <sstream>

#include "fast_fit.hpp"
#include "layout.hpp"
#include "metrics.hpp"
#include "protocol.hpp"
#include "score.hpp"
#include "sequence_fit.hpp"
#include "synthetic.hpp"
#include "test_support.hpp"

namespace kinefit {
namespace {

class FastFitTest : public test::MujocoFixture {
 protected:
  std::shared_ptr<const Model> load(const std::string& mjcf) {
    return loadModel(test::repoPath(mjcf), readLayout(test::repoPath("models/h36m17.xml")));
  }
  SequenceFit fit(const Model& model, const KeypointSequence& keypoints, const std::string& algorithm,
                  double temporal_huber = -1) {
    SequenceFitOptions options;
    parseAlgorithm(algorithm, &options);
    options.fast.temporal_huber = temporal_huber;
    options.quiet = true;
    std::ostringstream log;
    return fitSequence(model, keypoints, options, log);
  }
};

TEST_F(FastFitTest, FrameModeRecoversTheHumanoidsOwnMotionBelowOneDegree) {
  const auto model = load("mjcf/humanoid.xml");
  SyntheticOptions synth;
  synth.frames = 40;
  const SyntheticMotion motion = synthesizeMotion(*model, synth);
  const SequenceFit result = fit(*model, motion.keypoints, "frame");
  EXPECT_LT(mpjas(*model, result.qpos, motion.qpos, rotatingBodies(*model)) * 180 / M_PI, 1.0);
  for (const FrameReport& r : result.frames) EXPECT_LT(r.fit.mean_angle * 180 / M_PI, 0.1);
}

TEST_F(FastFitTest, HumanoidFrameSystemHasTheTreesSparsity) {
  // Every h36m17 link runs along one chain of the humanoid, so a frame's Gauss-Newton system is
  // factorised without fill-in; the parent of a column always comes before it.
  const auto model = load("mjcf/humanoid.xml");
  const FitColumns columns = fitColumns(*model);
  const FastScratch scratch(*model, columns, 2);
  EXPECT_TRUE(scratch.tree_sparse);
  EXPECT_EQ(scratch.column_parent[0], -1);
  for (int c = 1; c < columns.size(); ++c) EXPECT_LT(scratch.column_parent[c], c);
}

TEST_F(FastFitTest, SequenceModeTakesTheOpeningTwistFromLaterBentFrames) {
  // Boundary case 2: limbs extended in the first three frames. Frame by frame nothing fixes
  // their twist; the windowed temporal solve sees the bent frames after them.
  const auto model = load("mjcf/kinepose_imvip22.xml");
  ProtocolOptions options;
  options.sequences_per_speed = 1;
  for (const ProtocolSequence& s : kineposeProtocol(*model, options)) {
    if (s.boundary_case != 2 || s.speed != 'b') continue;
    std::vector<int> extended;
    for (size_t f = 0; f < s.extended.size(); ++f) {
      if (s.extended[f]) extended.push_back(static_cast<int>(f));
    }
    const RotationTrajectory truth = bodyRotations(*model, s.motion.qpos);
    const auto bodies = rotatingBodies(*model);
    const double frame_by_frame =
        scoreAngles(bodyRotations(*model, fit(*model, s.motion.keypoints, "frame").qpos), truth, bodies, extended).mpjas;
    const double sequence =
        scoreAngles(bodyRotations(*model, fit(*model, s.motion.keypoints, "sequence").qpos), truth, bodies, extended).mpjas;
    // The backward pass hands the first bent frame's twist to the extended frames before it;
    // what remains is the twist's own motion over those three frames.
    EXPECT_LT(sequence, 0.1 * frame_by_frame) << "frame " << frame_by_frame << " sequence " << sequence;
  }
}

TEST_F(FastFitTest, HuberTemporalTermLeavesTheFramesBesideAJumpAlone) {
  // Boundary case 2 at speed b: the knees and elbows jump from straight to bent between frames 3
  // and 4. A quadratic temporal term spreads the jump over its neighbours, so the first bent
  // frame comes out half bent; the Huber term counts it linearly and keeps that frame exact.
  const auto model = load("mjcf/kinepose_imvip22.xml");
  ProtocolOptions options;
  options.sequences_per_speed = 1;
  for (const ProtocolSequence& s : kineposeProtocol(*model, options)) {
    if (s.boundary_case != 2 || s.speed != 'b') continue;
    const RotationTrajectory truth = bodyRotations(*model, s.motion.qpos);
    const auto bodies = rotatingBodies(*model);
    const std::vector<int> first_bent{3};
    const double quadratic =
        scoreAngles(bodyRotations(*model, fit(*model, s.motion.keypoints, "sequence", 0).qpos), truth, bodies, first_bent)
            .mpjas;
    const double huber =
        scoreAngles(bodyRotations(*model, fit(*model, s.motion.keypoints, "sequence").qpos), truth, bodies, first_bent)
            .mpjas;
    EXPECT_LT(huber, 0.2 * quadratic) << "quadratic " << quadratic << " huber " << huber;
    EXPECT_LT(huber, 0.01);  // all 14 bodies, the unseen spine and clavicles included
  }
}

TEST_F(FastFitTest, HuberThresholdFollowsTheMotionAndTheNoise) {
  const auto model = load("mjcf/humanoid.xml");
  SyntheticOptions synth;
  synth.frames = 60;
  SyntheticMotion slow = synthesizeMotion(*model, synth);
  synth.max_step *= 4;
  const SyntheticMotion fast = synthesizeMotion(*model, synth);
  const double slow_threshold = autoTemporalHuber(*model, slow.keypoints);
  const double fast_threshold = autoTemporalHuber(*model, fast.keypoints);
  EXPECT_GE(slow_threshold, 0.02);
  EXPECT_GT(fast_threshold, 2 * slow_threshold);
  // It is four median steps plus three noise deviations.
  const MotionStatistics stats = measureMotion(*model, fast.keypoints);
  EXPECT_NEAR(fast_threshold, std::max(4 * stats.step + 3 * stats.noise, 0.02), 1e-15);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0, 0.02);
  for (double& v : slow.keypoints.xyz) v += noise(rng);
  EXPECT_GT(autoTemporalHuber(*model, slow.keypoints), 2 * slow_threshold);
  // Too short to tell a jump from motion (no 5-frame stretch): quadratic.
  synth.frames = 4;
  EXPECT_EQ(autoTemporalHuber(*model, synthesizeMotion(*model, synth).keypoints), 0.0);
}

TEST_F(FastFitTest, AutomaticTemporalWeightGrowsWithKeypointNoise) {
  const auto model = load("mjcf/humanoid.xml");
  SyntheticOptions synth;
  synth.frames = 60;
  SyntheticMotion motion = synthesizeMotion(*model, synth);
  const double clean = autoLambda(*model, motion.keypoints);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0, 0.02);
  for (double& v : motion.keypoints.xyz) v += noise(rng);
  const double noisy = autoLambda(*model, motion.keypoints);
  EXPECT_GE(clean, 3e-3);
  EXPECT_GT(noisy, 3 * clean);
}

}  // namespace
}  // namespace kinefit
