// What the keypoints say about motion, noise and bone lengths, and the weights the fit takes
// from it: known answers on the model's own motion with known corruptions.
#include <algorithm>
#include <cmath>
#include <string>

#include "eval/corruption.hpp"
#include "eval/lowpass.hpp"
#include "model/layout.hpp"
#include "solve/motion_statistics.hpp"
#include "eval/synthetic.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

class MotionStatisticsTest : public test::MujocoFixture {
 protected:
  void SetUp() override {
    test::MujocoFixture::SetUp();
    model = test::loadH36m17Model("mjcf/humanoid.xml");
  }
  SyntheticMotion motion(double max_step_scale = 1, int frames = 120) {
    SyntheticOptions synth;
    synth.frames = frames;
    synth.max_step *= max_step_scale;
    return synthesizeMotion(*model, synth);
  }
  std::shared_ptr<const Model> model;
};

TEST_F(MotionStatisticsTest, BonesAreTheLinksAlongTheKeypointTree) {
  // The humanoid's mapping has no shoulder-to-shoulder link, the paper's chain has one.
  for (const char* mjcf : {"mjcf/humanoid.xml", "mjcf/kinepose_imvip22.xml"}) {
    const auto m = test::loadH36m17Model(mjcf);
    int across = 0;
    for (const SiteLink& link : m->local_links) {
      const bool shoulders = m->layout.keypoints[link.keypoint_from] == "shoulder_l" &&
                             m->layout.keypoints[link.keypoint_to] == "shoulder_r";
      EXPECT_EQ(link.bone, !shoulders && !link.bridge()) << mjcf << ": " << m->layout.keypoints[link.keypoint_from] << " -> "
                                       << m->layout.keypoints[link.keypoint_to];
      across += shoulders;
    }
    EXPECT_EQ(across, std::string(mjcf) == "mjcf/humanoid.xml" ? 0 : 1) << mjcf;
    // A root-to-limb link is a bone only where it joins the same keypoints as one: the paper's
    // chain's pelvis -> spine (to SpineUp; its local twin ends at SpineLow).
    for (const SiteLink& link : m->global_links) {
      const bool spine = m->layout.keypoints[link.keypoint_from] == "pelvis" &&
                         m->layout.keypoints[link.keypoint_to] == "spine";
      EXPECT_EQ(link.bone, spine) << mjcf << ": " << m->layout.keypoints[link.keypoint_from] << " -> "
                                  << m->layout.keypoints[link.keypoint_to];
    }
  }
}

TEST_F(MotionStatisticsTest, StepIsTheMotionEvenUnderNoise) {
  const SyntheticMotion clean = motion();
  const MotionStatistics c = measureMotion(*model, clean.keypoints);
  EXPECT_GT(c.step, 0.005);
  EXPECT_LT(c.noise, 0.1 * c.step);
  EXPECT_EQ(c.length_wobble, 0.0);
  // Twice the speed, about twice the step (joints with narrow ranges are capped in frequency).
  EXPECT_NEAR(measureMotion(*model, motion(2).keypoints).step / c.step, 2.0, 0.3);
  // 1 cm of noise moves the directions by more than the motion does; the step stays the motion's.
  KeypointSequence noisy = clean.keypoints;
  addKeypointNoise(noisy, 0.01, 3);
  const MotionStatistics n = measureMotion(*model, noisy);
  EXPECT_GT(n.noise, 1.5 * c.step);
  EXPECT_NEAR(n.step / c.step, 1.0, 0.35);
  // Twice the noise, twice the estimate.
  KeypointSequence noisier = clean.keypoints;
  addKeypointNoise(noisier, 0.02, 3);
  EXPECT_NEAR(measureMotion(*model, noisier).noise / n.noise, 2.0, 0.2);
}

// One or two 5-frame stretches say nothing reliable about noise (across a knee snapping straight
// they read as tenths of a radian): the noise stays unmeasured, 0, as for exact keypoints.
TEST_F(MotionStatisticsTest, TooFewFourthDifferencesMeasureNoNoise) {
  SyntheticMotion noisy = motion(1, 12);
  addKeypointNoise(noisy.keypoints, 0.02, 3);
  EXPECT_GT(measureMotion(*model, noisy.keypoints).noise, 0.01);
  // Keep one bone's keypoints in 6 frames: two stretches of one link.
  const SiteLink& kept = model->local_links.front();
  KeypointSequence sparse = noisy.keypoints;
  for (int f = 0; f < sparse.frames; ++f) {
    for (int k = 0; k < sparse.keypoints; ++k) {
      if (f < 6 && (k == kept.keypoint_from || k == kept.keypoint_to)) continue;
      sparse.point(f, k).setConstant(std::nan(""));
    }
  }
  const MotionStatistics few = measureMotion(*model, sparse);
  EXPECT_EQ(few.samples, 2u);
  EXPECT_EQ(few.noise, 0.0);
}

// Knees and elbows that snap straight and back every 3 frames (as the protocol's extended phases
// do), and every third frame without the trunk, hip and shoulder keypoints: only the shins and
// the forearms keep unbroken 5-frame stretches, and each spans a jump, which is not noise. The
// noise is read from the links no bend joint turns, across the gaps; under 2 cm of noise random
// gaps leave it where it was.
TEST_F(MotionStatisticsTest, SnappingLimbsAreNotNoiseAndGapsLeaveItMeasured) {
  SyntheticMotion snapping = motion(1, 30);
  Workspace ws(*model);
  for (int f = 0; f < snapping.keypoints.frames; ++f) {
    for (const ScalarJoint& joint : model->scalar_joints) {
      if (joint.bend) snapping.qpos(f, joint.qpos) = (f / 3) % 2 == 0 ? 0.0 : 0.5 * (joint.lower + joint.upper);
    }
    const Eigen::VectorXd qpos = snapping.qpos.row(f).transpose();
    keypointsAt(*model, ws, qpos, &snapping.keypoints.xyz[static_cast<size_t>(f) * snapping.keypoints.keypoints * 3]);
  }
  KeypointSequence gaps = snapping.keypoints;
  for (int f = 0; f < gaps.frames; f += 3) {
    for (const char* name : {"pelvis", "hip_r", "hip_l", "spine", "thorax", "nose", "head", "shoulder_l", "shoulder_r"}) {
      gaps.point(f, model->layout.keypointIndex(name)).setConstant(std::nan(""));
    }
  }
  const MotionStatistics clean = measureMotion(*model, gaps);
  EXPECT_GT(clean.samples, 10u);  // the shins' and forearms' stretches
  EXPECT_LT(clean.noise, 1e-3);
  KeypointSequence noisy = snapping.keypoints;
  addKeypointNoise(noisy, 0.02, 4);
  const double full = measureMotion(*model, noisy).noise;
  EXPECT_GT(full, 0.05);
  dropKeypoints(noisy, 0.3, 5);
  EXPECT_NEAR(measureMotion(*model, noisy).noise / full, 1.0, 0.25);
}

// Gaps that leave no link seen five frames in a row still leave stretches: every fourth frame
// empty, the motion's step is measured and the sequence gets the measured terms, not the weak
// quadratic term of an input too short to measure (which let a knee unseen for five frames
// swing about its hip-to-ankle line). Four frames are still too short.
TEST_F(MotionStatisticsTest, GapsInEveryStretchStillMeasureTheMotion) {
  const SyntheticMotion clean = motion(1, 30);
  const MotionStatistics full = measureMotion(*model, clean.keypoints);
  KeypointSequence gaps = clean.keypoints;
  for (int f = 3; f < gaps.frames; f += 4) {
    for (int k = 0; k < gaps.keypoints; ++k) gaps.point(f, k).setConstant(std::nan(""));
  }
  const MotionStatistics gapped = measureMotion(*model, gaps);
  EXPECT_GT(gapped.samples, 10u);
  EXPECT_NEAR(gapped.step / full.step, 1.0, 0.2);
  EXPECT_LT(gapped.noise, 1e-3);
  const TemporalTerms terms = autoTemporalTerms(*model, gapped);
  EXPECT_EQ(terms.penalty, TemporalPenalty::Cauchy);
  EXPECT_GT(terms.threshold, 0.0);
  EXPECT_EQ(terms.lambda, autoTemporalTerms(*model, full).lambda);

  KeypointSequence four = clean.keypoints;
  for (int f = 4; f < four.frames; ++f) {
    for (int k = 0; k < four.keypoints; ++k) four.point(f, k).setConstant(std::nan(""));
  }
  const MotionStatistics short_input = measureMotion(*model, four);
  EXPECT_EQ(short_input.samples, 0u);
  EXPECT_EQ(autoTemporalTerms(*model, short_input).threshold, 0.0);
}

TEST_F(MotionStatisticsTest, LengthWobbleIsTheBonesOwnNotTheNoise) {
  const SyntheticMotion clean = motion();
  KeypointSequence wobbly = clean.keypoints;
  varyBoneLengths(*model, wobbly, 0.1, 5);  // uniform +-10%: deviation 0.1 / sqrt(3) = 0.058
  const MotionStatistics w = measureMotion(*model, wobbly);
  EXPECT_NEAR(w.length_wobble, 0.1 / std::sqrt(3.0), 0.015);
  EXPECT_LT(w.noise, 0.01);  // the directions are untouched
  for (double sigma : {0.01, 0.02}) {
    KeypointSequence noisy = clean.keypoints;
    addKeypointNoise(noisy, sigma, 11);
    EXPECT_LT(measureMotion(*model, noisy).length_wobble, 0.25 * w.length_wobble) << sigma;
  }
}

TEST_F(MotionStatisticsTest, LengthSpreadMarksSmoothKeypointsThatAreNoRigidSkeleton) {
  const SyntheticMotion clean = motion();
  const MotionStatistics rigid = measureMotion(*model, clean.keypoints);
  EXPECT_LT(rigid.length_spread, 1e-9);
  EXPECT_EQ(automaticJitterCap(rigid), 0.0);
  // The whole skeleton breathing about its pelvis by +-6% over 40 frames, as a lifter's scale
  // drifts: every bone's length spreads by 0.06 sin(pi / 4) / 0.6745 = 0.063, nothing is noise.
  KeypointSequence breathing = clean.keypoints;
  const int pelvis = model->layout.keypointIndex("pelvis");
  for (int f = 0; f < breathing.frames; ++f) {
    const double factor = 1 + 0.06 * std::sin(2 * M_PI * f / 40.0);
    const Eigen::Vector3d centre = clean.keypoints.point(f, pelvis);
    for (int k = 0; k < breathing.keypoints; ++k) {
      breathing.point(f, k) = centre + factor * (clean.keypoints.point(f, k) - centre);
    }
  }
  const MotionStatistics breathes = measureMotion(*model, breathing);
  EXPECT_NEAR(breathes.length_spread, 0.06 * std::sin(M_PI / 4) / 0.6745, 0.006);
  EXPECT_LT(breathes.length_spread_noise, 0.005);
  EXPECT_EQ(automaticJitterCap(breathes), 1.0);
  // White noise spreads the lengths as much as it shakes the directions: no cap. Low-passed
  // after the fact, the spread stays and the noise the fourth differences see goes: a cap.
  for (double sigma : {0.005, 0.01, 0.02}) {
    KeypointSequence noisy = clean.keypoints;
    addKeypointNoise(noisy, sigma, 11);
    const MotionStatistics raw = measureMotion(*model, noisy);
    EXPECT_NEAR(raw.length_spread, raw.length_spread_noise, 0.3 * raw.length_spread_noise) << sigma;
    EXPECT_EQ(automaticJitterCap(raw), 0.0) << sigma;
    lowpassKeypoints(&noisy, 6);
    EXPECT_EQ(automaticJitterCap(measureMotion(*model, noisy)), 1.0) << sigma;
  }
}

TEST_F(MotionStatisticsTest, UnsteadyLinksLoseWeightOnlyToWobble) {
  MotionStatistics rigid;
  EXPECT_DOUBLE_EQ(unsteadyLinkWeight(rigid), 1.0);
  MotionStatistics wobbly;
  wobbly.length_wobble = 0.06;
  EXPECT_NEAR(unsteadyLinkWeight(wobbly), 1.0 / 3601, 1e-15);
  wobbly.length_wobble = 0.001;
  EXPECT_DOUBLE_EQ(unsteadyLinkWeight(wobbly), 0.5);
  // Under noise the same wobble matters less: the bones are no better than these links.
  wobbly.length_wobble = 0.06;
  wobbly.noise = 0.1;
  EXPECT_NEAR(unsteadyLinkWeight(wobbly), 0.010001 / (0.010001 + 0.0036), 1e-12);
}

TEST_F(MotionStatisticsTest, TemporalTermsKnownAnswers) {
  const double c = 1.0 / model->layout_local_links;  // 1/16 for the humanoid's h36m17 mapping
  ASSERT_EQ(model->layout_local_links, 16u);
  MotionStatistics s;
  s.samples = 100;
  // Clean and moving: no noise, so the weight is the floor; h is the step, and the Cauchy
  // penalty's scale 3 h.
  s.step = 0.03;
  TemporalTerms t = autoTemporalTerms(*model, s);
  EXPECT_EQ(t.lambda, 3e-5);
  EXPECT_EQ(t.penalty, TemporalPenalty::Cauchy);
  EXPECT_NEAR(t.threshold, 0.09, 1e-15);
  EXPECT_NEAR(t.acceleration_threshold, 0.09, 1e-15);
  EXPECT_EQ(t.acceleration, 1e-3);
  EXPECT_FALSE(t.acceleration_everywhere);
  // Some noise, motion well above it: Gaussian, c sigma^2 / s^2 = (1/16) 0.01^2 / 0.03^2; the
  // second differences 30 lambda, times the share 0.01^2 / (0.01^2 + 0.05^2) = 1/26 of the
  // misfit the noise explains, in every window.
  s.noise = 0.01;
  t = autoTemporalTerms(*model, s);
  EXPECT_NEAR(t.lambda, 0.0625 / 9, 1e-15);
  EXPECT_NEAR(t.acceleration, 30 * 0.0625 / 9 / 26, 1e-15);
  EXPECT_TRUE(t.acceleration_everywhere);
  // A lifter's smooth output (noise 0.001 rad): 30 lambda / 2501 is far below 1e-3, which stays,
  // near straight limbs only.
  s.noise = 0.001;
  t = autoTemporalTerms(*model, s);
  EXPECT_EQ(t.acceleration, 1e-3);
  EXPECT_FALSE(t.acceleration_everywhere);
  s.noise = 0.01;
  // Slow motion under the same noise: the Gaussian weight (1/16) 1e-4 / 1e-6 = 6.25 would give a
  // slope of 0.125 at h = 0.02; held at 3 c sigma = 0.001875, lambda = 0.09375.
  s.step = 0.001;
  t = autoTemporalTerms(*model, s);
  EXPECT_NEAR(t.threshold, 0.06, 1e-15);
  EXPECT_NEAR(t.lambda, 0.09375, 1e-15);
  // Noise alone (the step is all noise): the slope bound decides.
  s.step = 0;
  EXPECT_NEAR(autoTemporalTerms(*model, s).lambda, 3 * c * 0.01 / 0.02, 1e-15);
  // Neither motion nor noise: hold still.
  s.noise = 0;
  EXPECT_EQ(autoTemporalTerms(*model, s).lambda, 10.0);
  // Too short to tell a jump from motion (no 5-frame stretch): weak, quadratic, first order.
  const TemporalTerms short_terms = autoTemporalTerms(*model, measureMotion(*model, motion(1, 4).keypoints));
  EXPECT_EQ(short_terms.lambda, 1e-3);
  EXPECT_EQ(short_terms.threshold, 0.0);
  EXPECT_EQ(short_terms.acceleration, 0.0);
  // Two stretches (keypoints missing around them): the noise is unmeasured, the step is not, and
  // the Cauchy term of clean motion applies, which lets a knee snap straight inside a gap.
  s = MotionStatistics();
  s.samples = 2;
  s.step = 0.01;
  t = autoTemporalTerms(*model, s);
  EXPECT_EQ(t.penalty, TemporalPenalty::Cauchy);
  EXPECT_EQ(t.lambda, 3e-5);
  EXPECT_NEAR(t.threshold, 0.06, 1e-15);
}

// The bridges point in every frame once white noise explains half of the links' misfit.
TEST_F(MotionStatisticsTest, BridgesPointInEveryFrameFromHalfTheMisfitOn) {
  MotionStatistics s;
  EXPECT_FALSE(bridgesEveryFrame(s));  // clean
  s.noise = 0.0012;                    // a lifter's smooth output (the MotionBERT swing)
  EXPECT_FALSE(bridgesEveryFrame(s));
  s.noise = 0.9999 * kRigidMismatch;
  EXPECT_FALSE(bridgesEveryFrame(s));
  s.noise = kRigidMismatch;
  EXPECT_TRUE(bridgesEveryFrame(s));
  s.noise = 0.11;  // 2 cm of noise on the paper's chain
  EXPECT_TRUE(bridgesEveryFrame(s));
}

TEST_F(MotionStatisticsTest, WindowStopCostIsAShareOfTheSquaredNoiseUpToTheCap) {
  MotionStatistics s;
  EXPECT_EQ(windowStopCost(s, 1e-12, 0.1, 1e-6), 1e-12);  // clean: the given tolerance
  s.noise = 0.001;
  EXPECT_NEAR(windowStopCost(s, 1e-12, 0.1, 1e-6), 1e-7, 1e-20);
  EXPECT_EQ(windowStopCost(s, 1e-12, 0, 1e-6), 1e-12);  // share 0: never raised
  s.noise = 0.05;                                        // heavy noise: the cap
  EXPECT_EQ(windowStopCost(s, 1e-12, 0.1, 1e-6), 1e-6);
}

TEST_F(MotionStatisticsTest, NoiseRaisesTheTemporalWeightAndSpeedLowersIt) {
  KeypointSequence slow = motion().keypoints, fast = motion(2).keypoints;
  const double clean = autoTemporalTerms(*model, measureMotion(*model, slow)).lambda;
  addKeypointNoise(slow, 0.005, 2);
  addKeypointNoise(fast, 0.005, 2);
  const double slow_lambda = autoTemporalTerms(*model, measureMotion(*model, slow)).lambda;
  EXPECT_GT(slow_lambda, 10 * clean);
  EXPECT_LT(autoTemporalTerms(*model, measureMotion(*model, fast)).lambda, 0.5 * slow_lambda);
}

}  // namespace
}  // namespace kinefit::internal
