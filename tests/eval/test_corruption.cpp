// Keypoint corruptions: each does what it claims (noise of the asked spread, the asked share
// missing, bone factors in range with directions kept, propagation down the chain) and the same
// seed gives the same corruption.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "eval/corruption.hpp"
#include "model/layout.hpp"
#include "eval/synthetic.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

class CorruptionTest : public test::MujocoFixture {
 protected:
  void SetUp() override {
    test::MujocoFixture::SetUp();
    model = test::loadH36m17Model("mjcf/kinepose_imvip22.xml");
    clean = test::synthesize(*model, 200).keypoints;
  }
  int keypoint(const std::string& name) const { return model->layout.keypointIndex(name); }
  std::shared_ptr<const Model> model;
  KeypointSequence clean;
};

TEST_F(CorruptionTest, NoiseHasTheAskedStandardDeviationAndZeroMean) {
  KeypointSequence noisy = clean;
  addKeypointNoise(noisy, 0.02, 7);
  double sum = 0, squares = 0;
  long n = 0;
  for (size_t i = 0; i < clean.xyz.size(); ++i) {
    if (!std::isfinite(clean.xyz[i])) continue;
    const double e = noisy.xyz[i] - clean.xyz[i];
    sum += e;
    squares += e * e;
    ++n;
  }
  ASSERT_GT(n, 9000);  // 200 frames x 16 mapped keypoints x 3
  EXPECT_NEAR(std::sqrt(squares / n), 0.02, 0.02 * 0.03);  // 9,600 samples: 3% is > 4 standard errors
  EXPECT_NEAR(sum / n, 0.0, 0.001);
}

TEST_F(CorruptionTest, ZeroNoiseChangesNothingAndMissingStaysMissing) {
  KeypointSequence same = clean;
  addKeypointNoise(same, 0, 7);
  EXPECT_EQ(0, std::memcmp(same.xyz.data(), clean.xyz.data(), clean.xyz.size() * sizeof(double)));
  KeypointSequence holes = clean;
  dropKeypoints(holes, 0.3, 1);
  KeypointSequence noisy = holes;
  addKeypointNoise(noisy, 0.05, 2);
  for (int f = 0; f < clean.frames; ++f) {
    for (int k = 0; k < clean.keypoints; ++k) EXPECT_EQ(noisy.present(f, k), holes.present(f, k));
  }
}

TEST_F(CorruptionTest, DropsTheAskedShareOfKeypoints) {
  for (double share : {0.1, 0.3}) {
    KeypointSequence holes = clean;
    const long dropped = dropKeypoints(holes, share, 3);
    // The share is of the keypoints present before (the IMVIP22 model has no nose site).
    long before = 0, missing = 0;
    for (int f = 0; f < clean.frames; ++f) {
      for (int k = 0; k < clean.keypoints; ++k) {
        if (!clean.present(f, k)) continue;
        ++before;
        if (!holes.present(f, k)) ++missing;
      }
    }
    EXPECT_EQ(missing, dropped);
    ASSERT_EQ(before, 200 * 16);  // sd of the share < 0.009
    EXPECT_NEAR(static_cast<double>(missing) / before, share, 0.03) << "share " << share;
  }
}

TEST_F(CorruptionTest, SameSeedSameCorruptionOtherSeedAnother) {
  KeypointSequence a = clean, b = clean, c = clean;
  for (KeypointSequence* s : {&a, &b}) {
    dropKeypoints(*s, 0.1, 5);
    addKeypointNoise(*s, 0.01, 5);
    varyBoneLengths(*model, *s, 0.1, 5);
  }
  dropKeypoints(c, 0.1, 6);
  addKeypointNoise(c, 0.01, 6);
  varyBoneLengths(*model, c, 0.1, 6);
  EXPECT_EQ(0, std::memcmp(a.xyz.data(), b.xyz.data(), a.xyz.size() * sizeof(double)));  // NaNs included
  EXPECT_NE(0, std::memcmp(a.xyz.data(), c.xyz.data(), a.xyz.size() * sizeof(double)));
}

TEST_F(CorruptionTest, TreeFollowsTheLayoutsLocalLinks) {
  const KeypointTree tree = keypointTree(*model);
  EXPECT_EQ(tree.parent[keypoint("pelvis")], -1);
  EXPECT_EQ(tree.parent[keypoint("knee_r")], keypoint("hip_r"));
  EXPECT_EQ(tree.parent[keypoint("ankle_r")], keypoint("knee_r"));
  EXPECT_EQ(tree.parent[keypoint("elbow_l")], keypoint("shoulder_l"));
  EXPECT_EQ(tree.parent[keypoint("shoulder_r")], keypoint("spine"));  // the first link to it wins
  EXPECT_EQ(tree.parent[keypoint("nose")], -1);  // no link of this mapping reaches it
  EXPECT_EQ(tree.order.size(), clean.keypoints - 2u);  // every keypoint but the root and the nose
  std::vector<char> seen(clean.keypoints, 0);
  seen[keypoint("pelvis")] = 1;
  for (int k : tree.order) {
    EXPECT_TRUE(seen[tree.parent[k]]) << model->layout.keypoints[k] << " comes before its parent";
    seen[k] = 1;
  }
}

TEST_F(CorruptionTest, BoneFactorsStayInRangeKeepDirectionsAndPropagate) {
  KeypointSequence varied = clean;
  std::vector<double> factors;
  varyBoneLengths(*model, varied, 0.1, 9, &factors);
  const KeypointTree tree = keypointTree(*model);
  double smallest = 2, largest = 0;
  for (int f = 0; f < clean.frames; ++f) {
    // The root keypoint does not move.
    EXPECT_EQ(varied.point(f, model->root_keypoint), clean.point(f, model->root_keypoint));
    for (int k : tree.order) {
      const int p = tree.parent[k];
      const Eigen::Vector3d before = clean.point(f, k) - clean.point(f, p);
      const Eigen::Vector3d after = varied.point(f, k) - varied.point(f, p);
      const double factor = factors[static_cast<size_t>(f) * clean.keypoints + k];
      smallest = std::min(smallest, factor);
      largest = std::max(largest, factor);
      EXPECT_NEAR(after.norm() / before.norm(), factor, 1e-12);
      EXPECT_NEAR(after.normalized().dot(before.normalized()), 1.0, 1e-12);
    }
    // Propagation: the ankle moves with the thigh even when the shin's factor were 1.
    const int knee = keypoint("knee_r"), ankle = keypoint("ankle_r");
    const Eigen::Vector3d knee_shift = varied.point(f, knee) - clean.point(f, knee);
    const Eigen::Vector3d expected_ankle = varied.point(f, knee) +
                                           factors[static_cast<size_t>(f) * clean.keypoints + ankle] *
                                               (clean.point(f, ankle) - clean.point(f, knee));
    EXPECT_NEAR((varied.point(f, ankle) - expected_ankle).norm(), 0.0, 1e-12);
    if (std::abs(factors[static_cast<size_t>(f) * clean.keypoints + knee] - 1) > 0.01) {
      EXPECT_GT(knee_shift.norm(), 1e-4) << "frame " << f;
    }
  }
  EXPECT_GE(smallest, 0.9);
  EXPECT_LE(largest, 1.1);
  EXPECT_LT(smallest, 0.91);  // 3,200 draws cover the range
  EXPECT_GT(largest, 1.09);
}

TEST(Corruption, SingleFrameOutliersMoveTheDrawnShareByTheDrawnDistance) {
  KeypointSequence keypoints;
  keypoints.frames = 400;
  keypoints.keypoints = 5;
  keypoints.xyz.assign(400 * 5 * 3, 1.0);
  keypoints.point(7, 2).setConstant(std::nan(""));
  const KeypointSequence clean = keypoints;
  KeypointSequence none = clean;
  EXPECT_EQ(addSingleFrameOutliers(none, 0, 0.2, 0.4, 3), 0);
  EXPECT_EQ(none.xyz.size(), clean.xyz.size());
  EXPECT_TRUE(std::equal(clean.xyz.begin(), clean.xyz.end(), none.xyz.begin(),
                         [](double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }));
  KeypointSequence a = clean, b = clean;
  const long moved = addSingleFrameOutliers(a, 0.05, 0.2, 0.4, 3);
  EXPECT_EQ(addSingleFrameOutliers(b, 0.05, 0.2, 0.4, 3), moved);  // the same seed, the same draws
  EXPECT_NEAR(moved / 1999.0, 0.05, 0.02);
  long counted = 0;
  for (int f = 0; f < 400; ++f) {
    for (int k = 0; k < 5; ++k) {
      if (!clean.present(f, k)) {
        EXPECT_FALSE(a.present(f, k));
        continue;
      }
      const double distance = (a.point(f, k) - clean.point(f, k)).norm();
      EXPECT_EQ(distance, (b.point(f, k) - clean.point(f, k)).norm());
      if (distance == 0) continue;
      ++counted;
      EXPECT_GE(distance, 0.2 - 1e-12);
      EXPECT_LE(distance, 0.4 + 1e-12);
    }
  }
  EXPECT_EQ(counted, moved);
}

}  // namespace
}  // namespace kinefit::internal
