// Scoring: the metric maths on known answers, reading rotation truths with clear errors, and
// whole scores of a trajectory against a truth (qpos files: test_qpos_file.cpp).
#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "kinefit/error.hpp"
#include "model/layout.hpp"
#include "eval/metrics.hpp"
#include "util/npy.hpp"
#include "eval/score.hpp"
#include "model/so3.hpp"
#include "eval/synthetic.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

Eigen::Matrix3Xd randomPoints(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::Matrix3Xd points(3, n);
  for (int i = 0; i < n; ++i) points.col(i) = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return points;
}

TEST(Umeyama, RecoversAKnownSimilarityExactly) {
  const Eigen::Matrix3Xd source = randomPoints(17, 3);
  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(1.2, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  const double scale = 1000.0 / 1.7;
  const Eigen::Vector3d translation(0.3, -20, 7);
  const Eigen::Matrix3Xd target = (scale * rotation * source).colwise() + translation;
  const Similarity s = umeyama(source, target);
  EXPECT_NEAR(s.scale, scale, 1e-9 * scale);
  EXPECT_LT((s.rotation - rotation).norm(), 1e-12);
  EXPECT_LT((s.translation - translation).norm(), 1e-9);
}

TEST(Umeyama, NeverReturnsAReflectionForMirroredPoints) {
  const Eigen::Matrix3Xd source = randomPoints(10, 5);
  Eigen::Matrix3Xd mirrored = source;
  mirrored.row(0) *= -1;
  const Similarity s = umeyama(source, mirrored);
  EXPECT_NEAR(s.rotation.determinant(), 1.0, 1e-12);
  EXPECT_LT((s.rotation.transpose() * s.rotation - Eigen::Matrix3d::Identity()).norm(), 1e-12);
}

TEST(Umeyama, FewerThanThreePointsGiveTheTranslationOnly) {
  Eigen::Matrix3Xd source(3, 2), target(3, 2);
  source << 0, 1, 0, 0, 0, 0;
  target << 5, 5, 1, 3, 0, 0;  // not a rigid image: only the centroids are matched
  const Similarity s = umeyama(source, target);
  EXPECT_EQ(s.scale, 1.0);
  EXPECT_TRUE(s.rotation.isIdentity());
  EXPECT_LT((s.translation - Eigen::Vector3d(4.5, 2, 0)).norm(), 1e-15);
}

TEST(MeanPointDistance, IsTheMeanOfTheEuclideanDistances) {
  Eigen::Matrix3Xd a = Eigen::Matrix3Xd::Zero(3, 2), b(3, 2);
  b << 3, 0, 4, 0, 0, 1;
  EXPECT_DOUBLE_EQ(meanPointDistance(a, b), 3.0);  // (5 + 1) / 2
  EXPECT_THROW(meanPointDistance(Eigen::Matrix3Xd(3, 0), Eigen::Matrix3Xd(3, 0)), Error);
}

TEST(FrameRange, ParsesHalfOpenZeroBasedRanges) {
  EXPECT_EQ(parseFrameRange("2:5", 30), (std::vector<int>{2, 3, 4}));
  EXPECT_EQ(parseFrameRange(" 28: ", 30), (std::vector<int>{28, 29}));
  EXPECT_EQ(parseFrameRange(":2", 30), (std::vector<int>{0, 1}));
  EXPECT_EQ(parseFrameRange("7", 30), (std::vector<int>{7}));
  EXPECT_EQ(parseFrameRange("", 3), (std::vector<int>{0, 1, 2}));
  EXPECT_TRUE(contains(errorOf([] { parseFrameRange("5:2", 30); }), "0 <= A < B <= 30"));
  EXPECT_TRUE(contains(errorOf([] { parseFrameRange("0:31", 30); }), "has 30 frames"));
  EXPECT_TRUE(contains(errorOf([] { parseFrameRange("a:b", 30); }), "expected A:B"));
  EXPECT_TRUE(contains(errorOf([] { parseFrameRange("-1:3", 30); }), "expected A:B"));
}

TEST(FrameRange, MaskSelectsTheMarkedFrames) {
  EXPECT_EQ(framesWhere({1, 0, 0, 1, 1}), (std::vector<int>{0, 3, 4}));
}

class ScoreTest : public test::MujocoFixture {
 protected:
  void SetUp() override {
    test::MujocoFixture::SetUp();
    layout_ = readLayout(test::repoPath("models/h36m17.xml"));
    model_ = loadModel(test::repoPath("mjcf/kinepose_imvip22.xml"), layout_);
    motion_ = test::synthesize(*model_, 12);
  }
  int body(const char* name) const { return mj_name2id(model_->mj.get(), mjOBJ_BODY, name); }
  int qposOf(const char* joint) const {
    return model_->mj->jnt_qposadr[mj_name2id(model_->mj.get(), mjOBJ_JOINT, joint)];
  }

  Layout layout_;
  std::shared_ptr<const Model> model_;
  SyntheticMotion motion_;
};

TEST_F(ScoreTest, RotationsAreMujocosBodyOrientationsWithoutTheWorld) {
  const RotationTrajectory r = bodyRotations(*model_, motion_.qpos);
  ASSERT_EQ(r.frames, 12);
  ASSERT_EQ(r.bodies, model_->mj->nbody - 1);
  const int f = 5;
  const Eigen::Matrix3d root = quaternionFromWxyz(motion_.qpos.row(f).data() + model_->root_qpos + 3).toRotationMatrix();
  EXPECT_LT((r.at(f, model_->root_body - 1) - root).norm(), 1e-12);
  EXPECT_THROW(bodyRotations(*model_, QposTrajectory::Zero(2, 10)), Error);
}

TEST_F(ScoreTest, OneBodyRotatedByATenthOfARadianScoresATenth) {
  QposTrajectory predicted = motion_.qpos;
  predicted.col(qposOf("KneeR_y")).array() += 0.1;  // a hinge: the knee body turns by exactly 0.1
  const RotationTrajectory truth = bodyRotations(*model_, motion_.qpos);
  const Score knee = scoreTrajectory(*model_, predicted, truth, {body("KneeR")}, {}, nullptr);
  EXPECT_NEAR(knee.angles.mpjas, 0.1, 1e-9);
  const std::vector<int> rotating = resolveBodySet(*model_, "rotating");
  const Score all = scoreTrajectory(*model_, predicted, truth, rotating, {}, nullptr);
  EXPECT_NEAR(all.angles.mpjas, 0.1 / rotating.size(), 1e-9);
  for (size_t i = 0; i < rotating.size(); ++i) {
    EXPECT_NEAR(all.angles.per_body[i], rotating[i] == body("KneeR") ? 0.1 : 0.0, 1e-9) << all.body_names[i];
  }
  for (double e : all.angles.per_frame) EXPECT_NEAR(e, 0.1 / rotating.size(), 1e-9);
}

TEST_F(ScoreTest, AngleScoreAgreesWithTheMetricsModule) {
  QposTrajectory predicted = motion_.qpos;
  std::mt19937 rng(4);
  std::normal_distribution<double> noise(0, 0.05);
  for (Eigen::Index i = 0; i < predicted.size(); ++i) predicted.data()[i] += noise(rng);
  const std::vector<int> bodies = resolveBodySet(*model_, "all");
  const Score score = scoreTrajectory(*model_, predicted, bodyRotations(*model_, motion_.qpos), bodies, {}, nullptr);
  const std::vector<double> reference = meanBodyAngleErrors(*model_, predicted, motion_.qpos, bodies);
  ASSERT_EQ(score.angles.per_body.size(), reference.size());
  for (size_t i = 0; i < reference.size(); ++i) EXPECT_NEAR(score.angles.per_body[i], reference[i], 1e-12);
  EXPECT_NEAR(score.angles.mpjas, mpjas(*model_, predicted, motion_.qpos, bodies), 1e-12);
  EXPECT_GT(score.angles.mpjas, 0.01);
}

TEST_F(ScoreTest, FrameSubsetAveragesOnlyThoseFrames) {
  QposTrajectory predicted = motion_.qpos;
  predicted.row(3)[qposOf("KneeR_y")] += 0.2;
  const RotationTrajectory truth = bodyRotations(*model_, motion_.qpos);
  const Score some = scoreTrajectory(*model_, predicted, truth, {body("KneeR")}, {3, 4}, nullptr);
  EXPECT_NEAR(some.angles.mpjas, 0.1, 1e-9);
  EXPECT_EQ(some.frames, (std::vector<int>{3, 4}));
  const Score rest = scoreTrajectory(*model_, predicted, truth, {body("KneeR")}, {0, 1, 2, 5}, nullptr);
  EXPECT_NEAR(rest.angles.mpjas, 0.0, 1e-12);
}

TEST_F(ScoreTest, TruthAgainstItselfScoresZeroWithKeypointsInOtherUnitsAndAxes) {
  // The keypoints in millimetres, turned and moved: the aligned error ignores all of that.
  KeypointSequence keypoints = motion_.keypoints;
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(2.0, Eigen::Vector3d(0.3, 1, 0).normalized()).toRotationMatrix();
  for (int f = 0; f < keypoints.frames; ++f) {
    for (int k = 0; k < keypoints.keypoints; ++k) {
      if (keypoints.present(f, k)) keypoints.point(f, k) = 1000 * turn * keypoints.point(f, k) + Eigen::Vector3d(5, 6, 7);
    }
  }
  keypoints.point(2, 13) = Eigen::Vector3d::Constant(std::nan(""));  // missing keypoints are skipped
  const Score score = scoreTrajectory(*model_, motion_.qpos, bodyRotations(*model_, motion_.qpos),
                                      resolveBodySet(*model_, "rotating"), {}, &keypoints);
  EXPECT_EQ(score.angles.mpjas, 0.0);
  ASSERT_TRUE(score.has_positions);
  EXPECT_LT(score.positions.pa_mpjpe, 1e-9);
  EXPECT_EQ(score.positions.pa_frames_left_out, 0);
  EXPECT_GT(score.positions.root_mpjpe, 10);  // not aligned: units and axes differ
  // In the model's own frame and units, the root-translated error is zero too.
  const Score plain = scoreTrajectory(*model_, motion_.qpos, bodyRotations(*model_, motion_.qpos),
                                      resolveBodySet(*model_, "rotating"), {}, &motion_.keypoints);
  EXPECT_LT(plain.positions.root_mpjpe, 1e-12);
}

TEST_F(ScoreTest, DisplacedKeypointRaisesTheAlignedErrorOnlyInItsFrame) {
  KeypointSequence keypoints = motion_.keypoints;
  keypoints.point(4, 16) += Eigen::Vector3d(0.1, 0, 0);
  const Score score = scoreTrajectory(*model_, motion_.qpos, bodyRotations(*model_, motion_.qpos),
                                      resolveBodySet(*model_, "rotating"), {}, &keypoints);
  for (int f = 0; f < keypoints.frames; ++f) {
    if (f == 4) {
      EXPECT_GT(score.positions.pa_per_frame[f], 0.001);
      // Mean <= RMS after alignment <= RMS without it = 0.1 / sqrt(n), n >= 16 mapped keypoints.
      EXPECT_LT(score.positions.pa_per_frame[f], 0.1 / 4);
    } else {
      EXPECT_LT(score.positions.pa_per_frame[f], 1e-9) << f;
    }
  }
}

TEST_F(ScoreTest, MismatchedFrameCountsAreAnError) {
  const RotationTrajectory truth = bodyRotations(*model_, motion_.qpos.topRows(10));
  const std::string error =
      errorOf([&] { scoreTrajectory(*model_, motion_.qpos, truth, resolveBodySet(*model_, ""), {}, nullptr); });
  EXPECT_TRUE(contains(error, "12 frames, the truth has 10")) << error;
  KeypointSequence short_keypoints = motion_.keypoints;
  short_keypoints.frames = 11;
  short_keypoints.xyz.resize(11 * 17 * 3);
  const std::string keypoint_error = errorOf([&] {
    scoreTrajectory(*model_, motion_.qpos, bodyRotations(*model_, motion_.qpos), {1}, {}, &short_keypoints);
  });
  EXPECT_TRUE(contains(keypoint_error, "keypoints have 11 frames")) << keypoint_error;
}

TEST_F(ScoreTest, BodySetsResolveToTheirBodies) {
  EXPECT_EQ(resolveBodySet(*model_, "rotating").size(), 14u);
  EXPECT_EQ(resolveBodySet(*model_, "").size(), 14u);
  EXPECT_EQ(resolveBodySet(*model_, "all").size(), static_cast<size_t>(model_->mj->nbody - 1));
  EXPECT_EQ(resolveBodySet(*model_, "KneeR, Pelvis"), (std::vector<int>{body("KneeR"), body("Pelvis")}));
}

TEST_F(ScoreTest, UnknownBodyIsAnErrorListingTheModelsBodies) {
  const std::string error = errorOf([&] { resolveBodySet(*model_, "Pelvis,knee_r"); });
  EXPECT_TRUE(contains(error, "no body 'knee_r'")) << error;
  EXPECT_TRUE(contains(error, "ShoulderL")) << error;
  EXPECT_TRUE(contains(error, "rotating, all")) << error;
  EXPECT_TRUE(contains(errorOf([&] { resolveBodySet(*model_, "rotatin"); }), "no body 'rotatin'"));
  EXPECT_TRUE(contains(errorOf([&] { resolveBodySet(*model_, "KneeR,KneeR"); }), "listed twice"));
  EXPECT_TRUE(contains(errorOf([&] { resolveBodySet(*model_, "world"); }), "no body 'world'"));
}

TEST_F(ScoreTest, RotationFilesRoundTripAndWrongShapesAreErrors) {
  const std::string dir = test::makeTempDir();
  const RotationTrajectory r = bodyRotations(*model_, motion_.qpos);
  const size_t bodies = r.bodies;
  writeNpy(dir + "/r.npy", {12, bodies, 3, 3}, r.data);
  const RotationTrajectory read = readRotationsFile(dir + "/r.npy", *model_);
  EXPECT_EQ(read.frames, 12);
  EXPECT_EQ(read.data, r.data);

  writeNpy(dir + "/other.npy", {12, bodies + 2, 3, 3}, std::vector<double>(12 * (bodies + 2) * 9, 0.0));
  std::string error = errorOf([&] { readRotationsFile(dir + "/other.npy", *model_); });
  EXPECT_TRUE(contains(error, "has " + std::to_string(bodies + 2) + " bodies per frame")) << error;
  writeNpy(dir + "/flat.npy", {12, bodies * 9}, std::vector<double>(12 * bodies * 9, 0.0));
  error = errorOf([&] { readRotationsFile(dir + "/flat.npy", *model_); });
  EXPECT_TRUE(contains(error, "expected (frames x " + std::to_string(bodies) + " x 3 x 3)")) << error;
  std::vector<double> scaled = r.data;
  for (int i = 0; i < 9; ++i) scaled[(5 * bodies + 2) * 9 + i] *= 2;
  writeNpy(dir + "/scaled.npy", {12, bodies, 3, 3}, scaled);
  error = errorOf([&] { readRotationsFile(dir + "/scaled.npy", *model_); });
  EXPECT_TRUE(contains(error, "frame 5, body " + model_->bodyName(3) + ": not a rotation matrix")) << error;
}

TEST_F(ScoreTest, JsonAndTableReportEveryBodyAndTheOverallScore) {
  QposTrajectory predicted = motion_.qpos;
  predicted.col(qposOf("KneeR_y")).array() += 0.1;
  KeypointSequence keypoints = motion_.keypoints;
  for (int k = 0; k < keypoints.keypoints; ++k) keypoints.point(0, k) = Eigen::Vector3d::Constant(std::nan(""));
  const Score score = scoreTrajectory(*model_, predicted, bodyRotations(*model_, motion_.qpos),
                                      resolveBodySet(*model_, "KneeR,HipR"), {}, &keypoints);
  const nlohmann::json json = scoreJson(score);
  EXPECT_EQ(json["model"], "kinepose_imvip22");
  ASSERT_EQ(json["bodies"].size(), 2u);
  EXPECT_EQ(json["bodies"][0]["name"], "KneeR");
  EXPECT_NEAR(json["bodies"][0]["mpjas_deg"].get<double>(), 0.1 * 180 / M_PI, 1e-7);
  EXPECT_NEAR(json["mpjas_rad"].get<double>(), 0.05, 1e-9);
  EXPECT_EQ(json["frames"].size(), 12u);
  EXPECT_TRUE(json["positions"]["per_frame_pa_mpjpe"][0].is_null());  // frame 0 had no keypoints
  EXPECT_EQ(json["positions"]["pa_frames_left_out"], 1);
  const std::string table = scoreTable(score);
  EXPECT_TRUE(contains(table, "| KneeR | 0.1000 | 5.73 |")) << table;
  EXPECT_TRUE(contains(table, "| HipR | 0.0000 | 0.00 |")) << table;
  EXPECT_TRUE(contains(table, "| **overall** | **0.0500** | **2.86** |")) << table;
  EXPECT_TRUE(contains(table, "PA-MPJPE")) << table;
}

}  // namespace
}  // namespace kinefit::internal
