// Single-frame spikes of keypoint tracks: found where a keypoint leaps off its track for one
// frame, not where a track steps, kinks, moves fast or is noisy; dropped, they no longer bend
// the default fit's limbs.
#include <cmath>
#include <random>
#include <sstream>

#include "solve/sequence_fit.hpp"
#include "solve/spike_filter.hpp"
#include "eval/synthetic.hpp"
#include "options/algorithm_options.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

// Two keypoints 1.7 m apart (the body's size), the second moving along smooth, fast curves.
KeypointSequence twoKeypointTracks(int frames) {
  KeypointSequence keypoints;
  keypoints.frames = frames;
  keypoints.keypoints = 2;
  keypoints.xyz.assign(static_cast<size_t>(frames) * 2 * 3, 0.0);
  for (int f = 0; f < frames; ++f) {
    keypoints.point(f, 0) = Eigen::Vector3d(0, 0, 1.7);
    const double t = f / 30.0;
    keypoints.point(f, 1) = Eigen::Vector3d(0.4 * std::sin(3 * t), 0.3 * std::cos(2 * t), 0.1 * t);
  }
  return keypoints;
}

TEST(SpikeFilter, FindsAOneFrameLeapAndOnlyIt) {
  KeypointSequence keypoints = twoKeypointTracks(200);
  keypoints.point(80, 1) += Eigen::Vector3d(0.15, -0.1, 0.05);
  const std::vector<Spike> spikes = findSingleFrameSpikes(keypoints, SpikeOptions());
  ASSERT_EQ(spikes.size(), 1u);
  EXPECT_EQ(spikes[0].frame, 80);
  EXPECT_EQ(spikes[0].keypoint, 1);
  EXPECT_NEAR(spikes[0].distance, std::sqrt(0.15 * 0.15 + 0.1 * 0.1 + 0.05 * 0.05), 0.01);

  dropSpikes(spikes, &keypoints);
  EXPECT_FALSE(keypoints.present(80, 1));
  EXPECT_TRUE(keypoints.present(80, 0));
  EXPECT_TRUE(findSingleFrameSpikes(keypoints, SpikeOptions()).empty());
}

TEST(SpikeFilter, StepsKinksAndFastMotionAreNotSpikes) {
  KeypointSequence step = twoKeypointTracks(200);
  for (int f = 100; f < 200; ++f) step.point(f, 1) += Eigen::Vector3d(0.3, 0, 0);  // jumps and stays
  EXPECT_TRUE(findSingleFrameSpikes(step, SpikeOptions()).empty());

  // Still, then 0.3 m per frame at once: the kink's offset (0.15 m) is above every threshold, so
  // only the missing echo in its neighbours tells it from a spike.
  KeypointSequence kink = twoKeypointTracks(200);
  for (int f = 0; f < 200; ++f) kink.point(f, 1) = Eigen::Vector3d(f < 100 ? 0.0 : 0.3 * (f - 100), 0, 1.0);
  EXPECT_TRUE(findSingleFrameSpikes(kink, SpikeOptions()).empty());

  // A keypoint swinging at 20 m/s (a pitcher's wrist) on a circle of 0.8 m at 30 frames/s.
  KeypointSequence fast = twoKeypointTracks(200);
  for (int f = 0; f < 200; ++f) {
    const double angle = 20.0 / 0.8 * f / 30.0;
    fast.point(f, 1) = Eigen::Vector3d(0.8 * std::cos(angle), 0.8 * std::sin(angle), 1.0);
  }
  EXPECT_TRUE(findSingleFrameSpikes(fast, SpikeOptions()).empty());
}

TEST(SpikeFilter, NoiseIsNotSpikesButASpikeInNoiseIs) {
  KeypointSequence noisy = twoKeypointTracks(2000);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0, 0.05);  // 5 cm per coordinate
  for (int f = 0; f < noisy.frames; ++f) {
    for (int k = 0; k < 2; ++k) noisy.point(f, k) += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  }
  EXPECT_TRUE(findSingleFrameSpikes(noisy, SpikeOptions()).empty());
  noisy.point(500, 0) += Eigen::Vector3d(0, 0, 1.5);  // far beyond the noise
  const std::vector<Spike> spikes = findSingleFrameSpikes(noisy, SpikeOptions());
  ASSERT_EQ(spikes.size(), 1u);
  EXPECT_EQ(spikes[0].frame, 500);
  EXPECT_EQ(spikes[0].keypoint, 0);
}

TEST(SpikeFilter, AFrameNextToAGapIsNotJudged) {
  KeypointSequence keypoints = twoKeypointTracks(100);
  keypoints.point(50, 1) += Eigen::Vector3d(0.3, 0, 0);
  keypoints.point(52, 1).setConstant(std::nan(""));  // frame 51 cannot be judged, so neither is 50
  EXPECT_TRUE(findSingleFrameSpikes(keypoints, SpikeOptions()).empty());
}

TEST(SpikeFilter, OnlyFramesWithTwoFramesOnEitherSideAreJudged) {
  for (int frame : {1, 2, 37, 38}) {
    KeypointSequence keypoints = twoKeypointTracks(40);
    keypoints.point(frame, 1) += Eigen::Vector3d(0.3, 0, 0);
    const std::vector<Spike> spikes = findSingleFrameSpikes(keypoints, SpikeOptions());
    EXPECT_EQ(spikes.size(), frame == 2 || frame == 37 ? 1u : 0u) << "frame " << frame;
  }
}

class VirtualSpikeTest : public test::MujocoFixture {};

TEST_F(VirtualSpikeTest, AMidpointOfADroppedKeypointIsMissingToo) {
  // coco17's pelvis is the hips' midpoint: it carries half of a hip's leap, and must go with it.
  const auto model = loadModelAndLayout(test::repoPath("mjcf/humanoid.xml"), "coco17");
  ASSERT_GT(static_cast<int>(model->layout.keypoints.size()), model->layout.input_keypoints);
  KeypointSequence keypoints = test::synthesize(*model, 60).keypoints;
  const int hip = model->layout.keypointIndex("hip_l"), pelvis = model->layout.keypointIndex("pelvis");
  ASSERT_GE(hip, 0);
  ASSERT_GE(pelvis, model->layout.input_keypoints);
  keypoints.point(30, hip) += Eigen::Vector3d(0.2, 0, 0);
  keypoints.point(30, pelvis) += Eigen::Vector3d(0.1, 0, 0);  // as a file read would compute it
  const std::vector<Spike> spikes = findSingleFrameSpikes(keypoints, SpikeOptions(), model->layout.input_keypoints);
  ASSERT_EQ(spikes.size(), 1u);
  EXPECT_EQ(spikes[0].keypoint, hip);
  const KeypointSequence cleaned = withoutSpikes(model->layout, keypoints, spikes);
  EXPECT_FALSE(cleaned.present(30, hip));
  EXPECT_FALSE(cleaned.present(30, pelvis));
  EXPECT_TRUE(cleaned.present(29, pelvis));
  EXPECT_EQ(cleaned.point(29, pelvis), keypoints.point(29, pelvis));
}

class SpikeFitTest : public test::MujocoFixture {};

TEST_F(SpikeFitTest, TheDefaultFitDoesNotReachForAGlitchedWrist) {
  const auto model = test::loadH36m17Model("mjcf/humanoid.xml");
  const SyntheticMotion motion = test::synthesize(*model, 120, 3);
  KeypointSequence glitched = motion.keypoints;
  const int wrist = model->layout.keypointIndex("wrist_l");
  ASSERT_GE(wrist, 0);
  glitched.point(60, wrist) += Eigen::Vector3d(0.3, 0, 0);

  auto fit = [&](const KeypointSequence& keypoints, bool drop) {
    SequenceFitOptions options = algorithmOptions("sequence");
    options.quiet = true;
    options.drop_spikes = drop;
    std::ostringstream log;
    return fitSequence(*model, keypoints, options, log);
  };
  const SequenceFit clean = fit(motion.keypoints, true);
  const SequenceFit dropped = fit(glitched, true);
  const SequenceFit kept = fit(glitched, false);
  EXPECT_TRUE(clean.spikes.empty());
  ASSERT_EQ(dropped.spikes.size(), 1u);
  EXPECT_EQ(dropped.spikes[0].frame, 60);
  EXPECT_EQ(dropped.spikes[0].keypoint, wrist);
  EXPECT_TRUE(kept.spikes.empty());
  // The glitch frame's joints: as fitted without the glitch when it is dropped; bent towards it
  // when it is kept.
  const double moved_dropped = (dropped.qpos.row(60) - clean.qpos.row(60)).tail(model->mj->nq - 7).cwiseAbs().maxCoeff();
  const double moved_kept = (kept.qpos.row(60) - clean.qpos.row(60)).tail(model->mj->nq - 7).cwiseAbs().maxCoeff();
  EXPECT_LT(moved_dropped, 0.01);
  EXPECT_GT(moved_kept, 0.2);
}

}  // namespace
}  // namespace kinefit::internal
