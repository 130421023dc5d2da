// Segment scales: keypoints of scaled models give back every mapped segment length within 1%,
// missing keypoints and outlier frames are ignored, and keypoints in the wrong units are a clear
// error.
#include <cstdint>
#include <filesystem>
#include <fstream>

#include "kinefit/error.hpp"
#include "model/layout.hpp"
#include "model/mjcf_scaling.hpp"
#include "solve/segment_scales.hpp"
#include "eval/synthetic.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

constexpr double kSegmentTolerance = 0.01;  // the acceptance: every segment within 1%

using BodyScale = std::map<std::string, double>;

class SegmentScalesTest : public test::MujocoFixture {
 protected:
  void SetUp() override {
    test::MujocoFixture::SetUp();
    layout = readLayout(test::repoPath("models/h36m17.xml"));
    dir = test::makeTempDir();
  }

  // Writes the scaled copy of a shipped MJCF and loads it with the layout.
  std::shared_ptr<const Model> scaled(const std::string& mjcf, const BodyScale& scale) {
    const std::string path = dir + "/scaled_" + std::to_string(count++) + ".xml";
    writeScaledMjcf(test::repoPath(mjcf), scale, path);
    return loadModel(path, layout);
  }

  // Keypoints of the generating model's motion, the estimate on the unscaled model, the
  // re-scaled model: the largest relative difference of its local link lengths from the
  // generating model's.
  double recoveryError(const std::string& mjcf, const BodyScale& generating, bool truth_poses, uint64_t seed) {
    const auto generator = scaled(mjcf, generating);
    const SyntheticMotion motion = test::synthesize(*generator, 40, seed);
    const auto base = loadModel(test::repoPath(mjcf), layout);
    const ScaleEstimate estimate = truth_poses ? estimateSegmentScales(*base, motion.keypoints, motion.qpos)
                                               : estimateSegmentScales(*base, motion.keypoints);
    const auto rescaled = scaled(mjcf, estimate.body_scale);
    const std::vector<double> want = restLinkLengths(*generator), got = restLinkLengths(*rescaled);
    double worst = 0;
    for (size_t l = 0; l < want.size(); ++l) {
      const double error = std::abs(got[l] / want[l] - 1);
      const SiteLink& link = base->local_links[l];
      EXPECT_LT(error, kSegmentTolerance) << mjcf << ": " << base->siteName(link.site_from) << "-"
                                          << base->siteName(link.site_to);
      worst = std::max(worst, error);
    }
    return worst;
  }

  Layout layout;
  std::string dir;
  int count = 0;
};

const BodyScale kHumanoidLimbs = {{"thigh_r", 1.1}, {"thigh_l", 1.1}, {"upperarm_r", 0.9}, {"upperarm_l", 0.9}};
const BodyScale kKineposeLimbs = {{"HipR", 1.1}, {"HipL", 1.1}, {"ShoulderR", 0.9}, {"ShoulderL", 0.9}};

TEST_F(SegmentScalesTest, HumanoidSegmentsComeBackWithin1PercentFromFittedPoses) {
  const auto base = loadModel(test::repoPath("mjcf/humanoid.xml"), layout);
  for (double factor : {0.8, 1.2}) {
    const double worst = recoveryError("mjcf/humanoid.xml", uniformBodyScale(*base, factor), false, 1);
    std::cout << "humanoid x" << factor << ": worst segment error " << worst * 100 << "%\n";
  }
  const double worst = recoveryError("mjcf/humanoid.xml", kHumanoidLimbs, false, 2);
  std::cout << "humanoid legs x1.1, arms x0.9: worst segment error " << worst * 100 << "%\n";
}

TEST_F(SegmentScalesTest, KineposeSegmentsComeBackWithin1PercentFromFittedPoses) {
  const auto base = loadModel(test::repoPath("mjcf/kinepose_imvip22.xml"), layout);
  for (double factor : {0.8, 1.2}) {
    const double worst = recoveryError("mjcf/kinepose_imvip22.xml", uniformBodyScale(*base, factor), false, 3);
    std::cout << "kinepose x" << factor << ": worst segment error " << worst * 100 << "%\n";
  }
  const double worst = recoveryError("mjcf/kinepose_imvip22.xml", kKineposeLimbs, false, 4);
  std::cout << "kinepose legs x1.1, arms x0.9: worst segment error " << worst * 100 << "%\n";
}

// The trunk starts at the limbs' median factor; the fitted passes must move it to its own.
TEST_F(SegmentScalesTest, ATrunkScaledUnlikeTheLimbsComesBackWithin1Percent) {
  const BodyScale humanoid = {{"pelvis", 1.1}, {"thigh_r", 1.0}, {"thigh_l", 1.0}, {"upperarm_r", 1.0}, {"upperarm_l", 1.0}};
  const BodyScale kinepose = {{"Pelvis", 1.1}, {"HipR", 1.0}, {"HipL", 1.0}, {"ShoulderR", 1.0}, {"ShoulderL", 1.0}};
  std::cout << "humanoid trunk x1.1, limbs x1: worst segment error "
            << 100 * recoveryError("mjcf/humanoid.xml", humanoid, false, 7) << "%\n";
  std::cout << "kinepose trunk x1.1, limbs x1: worst segment error "
            << 100 * recoveryError("mjcf/kinepose_imvip22.xml", kinepose, false, 8) << "%\n";
}

TEST_F(SegmentScalesTest, WithTheTruePosesRecoveryIsExact) {
  EXPECT_LT(recoveryError("mjcf/humanoid.xml", kHumanoidLimbs, true, 5), 1e-9);
  EXPECT_LT(recoveryError("mjcf/kinepose_imvip22.xml", kKineposeLimbs, true, 6), 1e-9);
}

TEST_F(SegmentScalesTest, RestLengthsAreExactForLimbsWhoseLengthDoesNotDependOnThePose) {
  const auto generator = scaled("mjcf/humanoid.xml", kHumanoidLimbs);
  const SyntheticMotion motion = synthesizeMotion(*generator, SyntheticOptions{});
  const auto base = loadModel(test::repoPath("mjcf/humanoid.xml"), layout);
  ScaleEstimateOptions options;
  options.model_lengths = ModelLengths::Rest;
  const ScaleEstimate estimate = estimateSegmentScales(*base, motion.keypoints, options);
  for (const SegmentScale& s : estimate.segments) {
    if (s.keypoint_from.rfind("hip", 0) == 0 || s.keypoint_from.rfind("knee", 0) == 0) EXPECT_NEAR(s.factor, 1.1, 1e-9);
    if (s.keypoint_from.rfind("elbow", 0) == 0) EXPECT_NEAR(s.factor, 0.9, 1e-9);
  }
  EXPECT_NEAR(estimate.body_scale.at("shank_r"), 1.1, 1e-9);
  EXPECT_NEAR(estimate.body_scale.at("foot_r"), 1.1, 1e-9);   // on no link: its parent's
  EXPECT_NEAR(estimate.body_scale.at("hand_l"), 0.9, 1e-9);
}

// Heel and toe markers on the shoe and an ankle keypoint high above them: the foot's height (the
// sole's offset below the ankle, scaled with the foot body) comes back from the ankle-heel link
// like any segment length, apart from the foot's length and breadth (the sole body's factor).
TEST_F(SegmentScalesTest, FootHeightComesBackOnAScaledSubject) {
  layout = readLayout(test::repoPath("models/body25b.xml"));
  const BodyScale subject = {{"thigh_r", 0.9}, {"thigh_l", 0.9}, {"foot_r", 1.5}, {"foot_l", 1.5},
                             {"sole_r", 0.9},  {"sole_l", 0.9}};
  const auto generator = scaled("mjcf/humanoid.xml", subject);
  const SyntheticMotion motion = test::synthesize(*generator, 40, 9);
  const auto base = loadModel(test::repoPath("mjcf/humanoid.xml"), layout);
  const ScaleEstimate estimate = estimateSegmentScales(*base, motion.keypoints);
  for (const char* side : {"r", "l"}) {
    EXPECT_NEAR(estimate.body_scale.at(std::string("foot_") + side), 1.5, 1.5 * kSegmentTolerance) << side;
    EXPECT_NEAR(estimate.body_scale.at(std::string("sole_") + side), 0.9, 0.9 * kSegmentTolerance) << side;
  }
  // The rescaled model stands on its sole: the ankle 1.5 x 110 mm above it.
  const auto rescaled = scaled("mjcf/humanoid.xml", estimate.body_scale);
  const mjModel* m = rescaled->mj.get();
  const int sole = mj_name2id(m, mjOBJ_BODY, "sole_r");
  EXPECT_NEAR(-m->body_pos[3 * sole + 2], 1.5 * 0.110, 1.5 * 0.110 * kSegmentTolerance);
  for (const SegmentScale& s : estimate.segments) EXPECT_FALSE(s.implausible) << s.keypoint_from << "-" << s.keypoint_to;
}

TEST_F(SegmentScalesTest, MissingKeypointsAndOutlierFramesAreIgnored) {
  const auto base = loadModel(test::repoPath("mjcf/humanoid.xml"), layout);
  const auto generator = scaled("mjcf/humanoid.xml", uniformBodyScale(*base, 0.9));
  SyntheticMotion motion = test::synthesize(*generator, 40);
  KeypointSequence& kp = motion.keypoints;
  const int knee = layout.keypointIndex("knee_r"), ankle = layout.keypointIndex("ankle_r");
  for (int f = 0; f < kp.frames; f += 5) {
    kp.point(f, ankle) = kp.point(f, knee) + 3.0 * (kp.point(f, ankle) - kp.point(f, knee));  // implausible
  }
  kp.point(7, knee) = Eigen::Vector3d::Constant(std::nan(""));
  const ScaleEstimate estimate = estimateSegmentScales(*base, kp, motion.qpos);
  for (const SegmentScale& s : estimate.segments) {
    EXPECT_NEAR(s.ratio, 0.9, 1e-9) << s.keypoint_from << "-" << s.keypoint_to;
    if (s.keypoint_from == "knee_r" && s.keypoint_to == "ankle_r") {
      EXPECT_EQ(s.frames_rejected, 8);
      EXPECT_EQ(s.frames_used, 40 - 8 - 1);
    }
  }
}

TEST_F(SegmentScalesTest, SymmetricSegmentsAreAveragedUnlessAskedNotTo) {
  const auto generator = scaled("mjcf/humanoid.xml", {{"thigh_r", 1.2}});
  const SyntheticMotion motion = synthesizeMotion(*generator, SyntheticOptions{});
  const auto base = loadModel(test::repoPath("mjcf/humanoid.xml"), layout);
  ScaleEstimateOptions options;
  const ScaleEstimate averaged = estimateSegmentScales(*base, motion.keypoints, motion.qpos, options);
  EXPECT_NEAR(averaged.body_scale.at("thigh_r"), 1.1, 1e-9);
  EXPECT_NEAR(averaged.body_scale.at("thigh_l"), 1.1, 1e-9);
  options.average_symmetric = false;
  const ScaleEstimate sided = estimateSegmentScales(*base, motion.keypoints, motion.qpos, options);
  EXPECT_NEAR(sided.body_scale.at("thigh_r"), 1.2, 1e-9);
  EXPECT_NEAR(sided.body_scale.at("thigh_l"), 1.0, 1e-9);
}

TEST_F(SegmentScalesTest, KeypointsInTheWrongUnitsAreAClearError) {
  SyntheticMotion motion = synthesizeMotion(*loadModel(test::repoPath("mjcf/humanoid.xml"), layout), SyntheticOptions{});
  for (double& v : motion.keypoints.xyz) v *= 1000;  // millimetres
  const auto base = loadModel(test::repoPath("mjcf/humanoid.xml"), layout);
  try {
    estimateSegmentScales(*base, motion.keypoints, motion.qpos);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--units"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace kinefit::internal
