// Whole-sequence fits (algorithm 1b) on motions the model itself generated: the hidden joint
// orientations come back, missing keypoints drop out, empty frames keep the previous pose.
#include <cmath>
#include <limits>
#include <iostream>
#include <sstream>

#include "kinefit/error.hpp"
#include "model/layout.hpp"
#include "eval/metrics.hpp"
#include "util/paths.hpp"
#include "solve/link_residuals.hpp"
#include "solve/sequence_fit.hpp"
#include "eval/corruption.hpp"
#include "eval/synthetic.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

std::shared_ptr<const Model> load(const std::string& mjcf) {
  return test::loadH36m17Model(mjcf);
}

class SequenceFitTest : public test::MujocoFixture {};

double recoveredError(const Model& model, uint64_t seed, double* link_error_deg) {
  const SyntheticMotion motion = test::synthesize(model, 40, seed);
  SequenceFitOptions options;
  options.quiet = true;
  // No initial pose: the first frame starts from the rest pose, as a user's fit does.
  std::ostringstream log;
  const SequenceFit fit = fitSequence(model, motion.keypoints, options, log);
  double link = 0;
  for (const auto& r : fit.frames) link += r.fit.mean_angle;
  *link_error_deg = link / fit.frames.size() * 180 / M_PI;
  return mpjas(model, fit.qpos, motion.qpos, rotatingBodies(model));
}

TEST_F(SequenceFitTest, RecoversHiddenOrientationsOfTheImvip22ChainBelowOneDegree) {
  const auto model = load("mjcf/kinepose_imvip22.xml");
  for (uint64_t seed : {1, 2, 3}) {
    double link_deg = 0;
    const double error = recoveredError(*model, seed, &link_deg);
    RecordProperty("mpjas_deg_seed" + std::to_string(seed), std::to_string(error * 180 / M_PI));
    EXPECT_LT(error * 180 / M_PI, 1.0) << "seed " << seed;
    EXPECT_LT(link_deg, 0.2) << "seed " << seed;
  }
}

TEST_F(SequenceFitTest, RecoversHiddenOrientationsOfTheHumanoidBelowOneDegree) {
  const auto model = load("mjcf/humanoid.xml");
  // From a single rest start, seeds 4, 5 and 7 left an arm half a turn out in the first frame.
  for (uint64_t seed : {1, 4, 5, 7}) {
    double link_deg = 0;
    const double error = recoveredError(*model, seed, &link_deg);
    std::cout << "humanoid seed " << seed << ": MPJAS " << error * 180 / M_PI << " deg over "
              << rotatingBodies(*model).size() << " bodies, link error " << link_deg << " deg\n";
    EXPECT_LT(error * 180 / M_PI, 1.0) << "seed " << seed;
    EXPECT_LT(link_deg, 0.2) << "seed " << seed;
  }
}

// 2_3's patches cannot see past their last frame. With only a backward difference there, that
// frame lagged behind the motion, the next patch was stitched to the lag, and the error grew
// along the sequence (seed 1: last frames of the patches 0.012-0.032 rad, first frames
// 0.005-0.025, 0.017 overall).
TEST_F(SequenceFitTest, TwoThreeIsNoWorseAtTheEndOfAPatchThanAtItsStart) {
  const auto model = load("mjcf/kinepose_imvip22.xml");
  for (uint64_t seed : {1, 2}) {
    const SyntheticMotion motion = test::synthesize(*model, 30, seed);
    SequenceFitOptions options;
    options.algorithm = Algorithm::Patches;
    options.patch_frames = 3;
    options.quiet = true;
    std::ostringstream log;
    const SequenceFit fit = fitSequence(*model, motion.keypoints, options, log);
    const std::vector<int> bodies = rotatingBodies(*model);
    // Patch ends inside the sequence: the last frame of each patch, and the first of the next.
    double last = 0, first = 0;
    int patches = 0;
    for (int f = 2; f + 2 < motion.keypoints.frames; f += 3) {
      last += mpjas(*model, fit.qpos.middleRows(f, 1), motion.qpos.middleRows(f, 1), bodies);
      first += mpjas(*model, fit.qpos.middleRows(f + 1, 1), motion.qpos.middleRows(f + 1, 1), bodies);
      ++patches;
    }
    EXPECT_LT(last / patches, 1.5 * first / patches + 1e-3) << "seed " << seed;
    EXPECT_LT(mpjas(*model, fit.qpos, motion.qpos, bodies), 0.01) << "seed " << seed;
  }
}

SequenceFit quietFit(const Model& model, const KeypointSequence& keypoints) {
  SequenceFitOptions options;
  options.quiet = true;
  std::ostringstream log;
  return fitSequence(model, keypoints, options, log);
}

void setMissing(KeypointSequence& kp, int frame, int keypoint) {
  kp.point(frame, keypoint).setConstant(std::numeric_limits<double>::quiet_NaN());
}

// Without its hip keypoint the humanoid's left leg loses pelvis -> hip and hip -> knee; the
// bridge pelvis -> knee comes in and, with the shin, decides the leg in each frame on its own
// (frame mode: nothing carries it over from neighbouring frames).
TEST_F(SequenceFitTest, ABridgeDecidesALegWhoseHipKeypointIsMissing) {
  const auto model = load("mjcf/humanoid.xml");
  SyntheticMotion motion = test::synthesize(*model, 40, 3);
  const int hip = model->layout.keypointIndex("hip_l");
  for (int f = 10; f < 30; ++f) setMissing(motion.keypoints, f, hip);
  SequenceFitOptions options;
  options.algorithm = Algorithm::FastFrames;
  options.quiet = true;
  std::ostringstream log;
  const SequenceFit fit = fitSequence(*model, motion.keypoints, options, log);
  for (const char* joint : {"hip_l_flexion", "hip_l_adduction", "knee_l_flexion"}) {
    const int a = model->mj->jnt_qposadr[mj_name2id(model->mj.get(), mjOBJ_JOINT, joint)];
    double worst = 0, moved = 0;
    for (int f = 10; f < 30; ++f) {
      worst = std::max(worst, std::abs(fit.qpos(f, a) - motion.qpos(f, a)));
      moved = std::max(moved, std::abs(motion.qpos(f, a) - motion.qpos(10, a)));
    }
    EXPECT_LT(worst * 180 / M_PI, 0.5) << joint;
    EXPECT_GT(moved * 180 / M_PI, 3.0) << joint << ": the truth moves in the gap";
  }
}

// The windows stop once an iteration gains less than a share of the keypoints' squared noise
// (windowStopCost): on noisy keypoints far fewer iterations, the same accuracy; on clean ones
// the same fit to the bit.
TEST_F(SequenceFitTest, WindowsStopWithinTheNoiseAtTheSameAccuracy) {
  const auto model = load("mjcf/humanoid.xml");
  const SyntheticMotion motion = test::synthesize(*model, 120, 11);
  KeypointSequence noisy = motion.keypoints;
  addKeypointNoise(noisy, 0.0005, 5);  // link directions' noise about 1.5e-3 rad, as a lifter's
  auto fitWith = [&](const KeypointSequence& keypoints, double share, int* evaluations) {
    SequenceFitOptions options;
    options.quiet = true;
    options.algorithm = Algorithm::FastSequence;  // the default of `kinefit fit`
    options.fast.noise_stop_share = share;
    std::ostringstream log;
    SequenceFit fit = fitSequence(*model, keypoints, options, log);
    *evaluations = 0;
    for (const FrameReport& frame : fit.frames) *evaluations += frame.fit.evaluations;
    return fit.qpos;
  };
  int stopped = 0, unstopped = 0;
  const QposTrajectory early = fitWith(noisy, 0.1, &stopped);
  const QposTrajectory late = fitWith(noisy, 0, &unstopped);
  const double early_error = mpjas(*model, early, motion.qpos, rotatingBodies(*model));
  const double late_error = mpjas(*model, late, motion.qpos, rotatingBodies(*model));
  std::cout << "noisy: " << stopped << " vs " << unstopped << " evaluations, MPJAS " << early_error << " vs "
            << late_error << " rad\n";
  EXPECT_LT(stopped, 0.8 * unstopped);
  EXPECT_LT(early_error, 1.05 * late_error + 0.002);
  int clean_a = 0, clean_b = 0;
  const double clean_early = mpjas(*model, fitWith(motion.keypoints, 0.1, &clean_a), motion.qpos, rotatingBodies(*model));
  const double clean_late = mpjas(*model, fitWith(motion.keypoints, 0, &clean_b), motion.qpos, rotatingBodies(*model));
  std::cout << "clean: " << clean_a << " vs " << clean_b << " evaluations, MPJAS " << clean_early << " vs "
            << clean_late << " rad\n";
  EXPECT_LT(clean_early, 1.02 * clean_late + 1e-4);
}

TEST_F(SequenceFitTest, ScaleIsModelSizeOverKeypointSize) {
  const auto model = load("mjcf/kinepose_imvip22.xml");
  SyntheticMotion motion = test::synthesize(*model, 5, 4);
  // Links that span a joint (spine to shoulder over the clavicle) change length with the pose, so
  // the model's own motion gives about 1, and halving the keypoints exactly doubles it.
  const double own = estimateKeypointScale(*model, motion.keypoints);
  EXPECT_NEAR(own, 1.0, 0.01);
  for (double& v : motion.keypoints.xyz) v *= 0.5;
  EXPECT_NEAR(estimateKeypointScale(*model, motion.keypoints), 2.0 * own, 1e-12);
}

TEST_F(SequenceFitTest, RootSiteFollowsTheScaledRootKeypointShiftedToFitEveryKeypoint) {
  const auto model = load("mjcf/kinepose_imvip22.xml");
  SyntheticMotion motion = test::synthesize(*model, 8, 5);
  for (double& v : motion.keypoints.xyz) v *= 0.8;  // a smaller subject, or other units
  const SequenceFit fit = quietFit(*model, motion.keypoints);
  EXPECT_NEAR(fit.scale, 1.25, 0.0125);
  // The estimated scale is within 1% of the true one: the shift that fits every keypoint stays
  // within a few millimetres, and it is one shift for every frame.
  EXPECT_GT(fit.root_shift.norm(), 0.0);
  EXPECT_LT(fit.root_shift.norm(), 0.005);
  Workspace ws(*model);
  for (int f = 0; f < 8; ++f) {
    ws.qpos = fit.qpos.row(f).transpose();
    updateKinematics(*model, ws);
    const Eigen::Map<const Eigen::Vector3d> site(ws.data->site_xpos + 3 * model->root_site);
    const Eigen::Vector3d placed = fit.scale * motion.keypoints.point(f, model->root_keypoint) + fit.root_shift;
    EXPECT_LT((site - placed).norm(), 1e-9) << "frame " << f;
  }
  // A given shift is used as it is (a chunked file passes its first chunk's on).
  SequenceFitOptions options;
  options.quiet = true;
  options.root_shift = Eigen::Vector3d(0.1, -0.2, 0.3);
  std::ostringstream log;
  const SequenceFit shifted = fitSequence(*model, motion.keypoints, options, log);
  EXPECT_EQ(shifted.root_shift, options.root_shift);
  const Eigen::Vector3d moved = (shifted.qpos.row(3) - fit.qpos.row(3)).segment<3>(model->root_qpos).transpose();
  EXPECT_LT((moved - (options.root_shift - fit.root_shift)).norm(), 1e-9);
}

TEST_F(SequenceFitTest, MissingKeypointsDropOutAndTheFitCarriesOn) {
  const auto model = load("mjcf/kinepose_imvip22.xml");
  SyntheticMotion motion = test::synthesize(*model, 20, 6);
  const int elbow = model->layout.keypointIndex("elbow_r");
  const int knee = model->layout.keypointIndex("knee_l");
  for (int f = 5; f < 8; ++f) setMissing(motion.keypoints, f, elbow);
  setMissing(motion.keypoints, 12, knee);
  const SequenceFit fit = quietFit(*model, motion.keypoints);
  EXPECT_TRUE(fit.empty_frames.empty());
  // Without the elbow: its two local links and pelvis -> elbow go, the bridge shoulder -> wrist comes.
  EXPECT_EQ(fit.frames[6].links, static_cast<int>(model->layout_local_links + model->global_links.size()) - 3 + 1);
  for (const FrameReport& r : fit.frames) EXPECT_LT(r.fit.mean_angle * 180 / M_PI, 0.2);
  EXPECT_LT(mpjas(*model, fit.qpos, motion.qpos, rotatingBodies(*model)) * 180 / M_PI, 2.0);
}

TEST_F(SequenceFitTest, EmptyFrameKeepsThePreviousPoseAndIsReported) {
  const auto model = load("mjcf/kinepose_imvip22.xml");
  SyntheticMotion motion = test::synthesize(*model, 10, 7);
  for (int k = 0; k < motion.keypoints.keypoints; ++k) setMissing(motion.keypoints, 4, k);
  const SequenceFit fit = quietFit(*model, motion.keypoints);
  ASSERT_EQ(fit.empty_frames, std::vector<int>{4});
  EXPECT_EQ(fit.frames[4].fit.status, "empty");
  EXPECT_EQ((fit.qpos.row(4) - fit.qpos.row(3)).norm(), 0.0);
}

TEST_F(SequenceFitTest, NoFrameWithKeypointsIsAnError) {
  const auto model = load("mjcf/kinepose_imvip22.xml");
  SyntheticMotion motion = test::synthesize(*model, 3, 8);
  std::fill(motion.keypoints.xyz.begin(), motion.keypoints.xyz.end(), std::numeric_limits<double>::quiet_NaN());
  try {
    quietFit(*model, motion.keypoints);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no frame has enough keypoints"), std::string::npos) << e.what();
  }
}

TEST_F(SequenceFitTest, KeypointCountOtherThanTheLayoutsIsAnError) {
  const auto model = load("mjcf/kinepose_imvip22.xml");
  KeypointSequence kp;
  kp.frames = 1;
  kp.keypoints = 5;
  kp.xyz.assign(15, 0.0);
  kp.source = "five.txt";
  EXPECT_THROW(quietFit(*model, kp), Error);
}

// The humanoid with Pose2Sim's BODY_25B markers: heels and toes seen, on the shoe.
std::shared_ptr<const Model> loadBody25b() {
  return loadModel(test::repoPath("mjcf/humanoid.xml"), readLayout(test::repoPath("models/body25b.xml")));
}

// RMS of the fitted minus the true angle of a joint over the frames [deg].
double rmsErrorDeg(const Model& model, const QposTrajectory& fitted, const QposTrajectory& truth, const char* joint) {
  const int a = model.mj->jnt_qposadr[mj_name2id(model.mj.get(), mjOBJ_JOINT, joint)];
  return std::sqrt((fitted.col(a) - truth.col(a)).array().square().mean()) * 180 / M_PI;
}

// kinefit's default mode (the internal default is the paper's 1b).
SequenceFit fitWithPrior(const Model& model, const KeypointSequence& keypoints, bool prior) {
  SequenceFitOptions options;
  options.algorithm = Algorithm::FastSequence;
  options.quiet = true;
  options.joint_prior = prior;
  std::ostringstream log;
  return fitSequence(model, keypoints, options, log);
}

// One-leg stance on the right foot, flat and still, its toes at their springref (0) in the truth;
// 1 cm keypoint noise gives the toes something to chase. The stiffness prior holds them nearer
// springref without costing the ankle (seed 11: toes 7.7 deg RMS with it, 9.7 without; ankle
// 3.4 / 3.4 deg).
TEST_F(SequenceFitTest, ToesStayAtTheirSpringrefWhenTheToeKeypointsAgreeWithTheFoot) {
  const auto model = loadBody25b();
  SyntheticOptions synth;
  synth.frames = 60;
  synth.seed = 11;
  synth.planted_foot = "foot_r";
  SyntheticMotion motion = synthesizeMotion(*model, synth);
  addKeypointNoise(motion.keypoints, 0.01, 12);
  const SequenceFit held = fitWithPrior(*model, motion.keypoints, true);
  const SequenceFit free = fitWithPrior(*model, motion.keypoints, false);
  const double toes_held = rmsErrorDeg(*model, held.qpos, motion.qpos, "toes_r_flexion");
  const double toes_free = rmsErrorDeg(*model, free.qpos, motion.qpos, "toes_r_flexion");
  const double ankle_held = rmsErrorDeg(*model, held.qpos, motion.qpos, "ankle_r_dorsiflexion");
  const double ankle_free = rmsErrorDeg(*model, free.qpos, motion.qpos, "ankle_r_dorsiflexion");
  std::cout << "stance toes_r RMS error " << toes_held << " deg with the prior, " << toes_free
            << " without; ankle_r " << ankle_held << " / " << ankle_free << " deg\n";
  EXPECT_LT(toes_held, 10.0);
  EXPECT_LT(toes_held, 0.9 * toes_free);
  EXPECT_LT(ankle_held, 8.0);
  EXPECT_LE(ankle_held, ankle_free + 0.25);
}

// Motion at one of the protocol's speeds (by default its middle one, pi/200 per frame at most)
// with 2 cm of keypoint noise.
SyntheticMotion motionUnderNoise(const Model& model, int frames, uint64_t seed, uint64_t noise_seed,
                                 double max_step = M_PI / 200) {
  SyntheticOptions synth;
  synth.frames = frames;
  synth.seed = seed;
  synth.max_step = max_step;
  SyntheticMotion motion = synthesizeMotion(model, synth);
  addKeypointNoise(motion.keypoints, 0.02, noise_seed);
  return motion;
}

// The paper's model lets its spine turn +-3 deg per joint, which the keypoints barely see: under
// 2 cm of noise the spine joints took up the noise's pull and sat at a limit for whole sequences.
// The range prior (weighed by the measured noise) holds them near rest and lowers the error of
// every body.
TEST_F(SequenceFitTest, UnderNoiseTheNarrowSpineJointsStayOffTheirLimits) {
  const auto model = load("mjcf/kinepose_imvip22.xml");
  const SyntheticMotion motion = motionUnderNoise(*model, 60, 4, 9);
  const SequenceFit held = fitWithPrior(*model, motion.keypoints, true);
  const SequenceFit free = fitWithPrior(*model, motion.keypoints, false);
  // Mean share of their half range by which the spine joints miss the truth.
  auto spineMiss = [&](const SequenceFit& fit) {
    double sum = 0;
    int count = 0;
    for (const ScalarJoint& joint : model->scalar_joints) {
      const std::string name = mj_id2name(model->mj.get(), mjOBJ_JOINT, joint.joint);
      if (name.rfind("Spine", 0) != 0) continue;
      const double half = 0.5 * (joint.upper - joint.lower);
      sum += (fit.qpos.col(joint.qpos) - motion.qpos.col(joint.qpos)).cwiseAbs().mean() / half;
      ++count;
    }
    return sum / count;
  };
  const std::vector<int> bodies = rotatingBodies(*model);
  const double error_held = mpjas(*model, held.qpos, motion.qpos, bodies);
  const double error_free = mpjas(*model, free.qpos, motion.qpos, bodies);
  std::cout << "2 cm noise: MPJAS " << error_held << " rad with the joint prior, " << error_free
            << " without; spine joints miss by " << spineMiss(held) << " / " << spineMiss(free)
            << " of their half range\n";
  EXPECT_LT(spineMiss(held), 0.7 * spineMiss(free));
  EXPECT_LT(error_held, 0.95 * error_free);
}

// Under noise the second differences are the smoother, in every window (autoTemporalTerms):
// white noise on slow motion is averaged better by a prior on the change of speed than by one on
// the speed alone. The same fit with the weight the straight limbs use (1e-3, set by hand, so
// only near straight limbs) is the comparison.
TEST_F(SequenceFitTest, UnderNoiseTheSecondDifferencesSmoothEveryWindow) {
  const auto model = load("mjcf/kinepose_imvip22.xml");
  const SyntheticMotion motion = motionUnderNoise(*model, 120, 12, 5);
  auto fitWith = [&](double acceleration) {
    SequenceFitOptions options;
    options.algorithm = Algorithm::FastSequence;
    options.quiet = true;
    options.fast.acceleration = acceleration;
    std::ostringstream log;
    return fitSequence(*model, motion.keypoints, options, log);
  };
  const SequenceFit automatic = fitWith(-1), near_straight = fitWith(1e-3);
  const std::vector<int> bodies = rotatingBodies(*model);
  const double error_automatic = mpjas(*model, automatic.qpos, motion.qpos, bodies);
  const double error_near_straight = mpjas(*model, near_straight.qpos, motion.qpos, bodies);
  std::cout << "2 cm noise: MPJAS " << error_automatic << " rad with mu " << automatic.temporal_acceleration
            << " in every window, " << error_near_straight << " with 1e-3 near straight limbs\n";
  EXPECT_GT(automatic.temporal_acceleration, 0.01);
  EXPECT_LT(error_automatic, 0.95 * error_near_straight);
}

// Under 2 cm of noise the fit takes the bridges as targets in every frame (bridgesEveryFrame):
// pelvis to ankle and hip to ankle point more steadily than the thigh and the shin, and the
// error falls; on clean keypoints they stay over missing keypoints only.
TEST_F(SequenceFitTest, UnderNoiseTheBridgesPointInEveryFrame) {
  const auto model = load("mjcf/kinepose_imvip22.xml");
  auto fitWith = [&](const KeypointSequence& keypoints, bool bridges) {
    SequenceFitOptions options;
    options.algorithm = Algorithm::FastSequence;
    options.quiet = true;
    options.bridges_under_noise = bridges;
    std::ostringstream log;
    return fitSequence(*model, keypoints, options, log);
  };
  // Two sequences at the protocol's fastest speed (pi/70 per frame), where the gain is largest.
  const std::vector<int> bodies = rotatingBodies(*model);
  double error_with = 0, error_without = 0;
  for (uint64_t seed : {13, 14}) {
    const SyntheticMotion motion = motionUnderNoise(*model, 60, seed, seed + 1, M_PI / 70);
    const SequenceFit with = fitWith(motion.keypoints, true), without = fitWith(motion.keypoints, false);
    EXPECT_TRUE(with.bridges_every_frame);
    EXPECT_FALSE(without.bridges_every_frame);
    EXPECT_GT(with.keypoint_noise, kRigidMismatch);
    error_with += mpjas(*model, with.qpos, motion.qpos, bodies) / 2;
    error_without += mpjas(*model, without.qpos, motion.qpos, bodies) / 2;
  }
  std::cout << "2 cm noise: MPJAS " << error_with << " rad with the bridges in every frame, " << error_without
            << " over missing keypoints only\n";
  EXPECT_LT(error_with, 0.97 * error_without);
  const SyntheticMotion clean = test::synthesize(*model, 30, 13);
  EXPECT_FALSE(fitWith(clean.keypoints, true).bridges_every_frame);
}

// Under noise the sequence mode's frame and backward passes stop within a small share of it
// (FastFitOptions::frame_noise_stop_share): fewer iterations, and the windows end where they did.
TEST_F(SequenceFitTest, TheFramePassStopsWithinTheNoiseAndTheWindowsFinishTheFit) {
  const auto model = load("mjcf/kinepose_imvip22.xml");
  SyntheticMotion motion = test::synthesize(*model, 90, 6);
  addKeypointNoise(motion.keypoints, 0.002, 8);
  auto fitWithShare = [&](double share, long* evaluations) {
    SequenceFitOptions options;
    options.algorithm = Algorithm::FastSequence;
    options.quiet = true;
    options.fast.frame_noise_stop_share = share;
    std::ostringstream log;
    const SequenceFit fit = fitSequence(*model, motion.keypoints, options, log);
    *evaluations = 0;
    for (const FrameReport& frame : fit.frames) *evaluations += frame.fit.evaluations;
    return mpjas(*model, fit.qpos, motion.qpos, rotatingBodies(*model));
  };
  long loose = 0, strict = 0;
  const double error_loose = fitWithShare(0.001, &loose), error_strict = fitWithShare(0, &strict);
  std::cout << "2 mm noise: " << loose << " evaluations with the noise stop, " << strict << " without; MPJAS "
            << error_loose << " / " << error_strict << " rad\n";
  EXPECT_LT(loose, 0.9 * strict);
  EXPECT_NEAR(error_loose, error_strict, 0.03 * error_strict);
}

// Where the toe keypoints do move (the generator swings the toes through most of their range)
// and are exact, the prior (weighed by the keypoints' noise) does not hold the toes back.
TEST_F(SequenceFitTest, ToesFollowToeKeypointsThatDemandIt) {
  const auto model = loadBody25b();
  const SyntheticMotion motion = test::synthesize(*model, 60, 13);
  const SequenceFit fit = fitWithPrior(*model, motion.keypoints, true);
  for (const char* joint : {"toes_r_flexion", "toes_l_flexion", "ankle_r_dorsiflexion", "ankle_l_dorsiflexion"}) {
    const double error = rmsErrorDeg(*model, fit.qpos, motion.qpos, joint);
    std::cout << joint << " RMS error " << error << " deg\n";
    EXPECT_LT(error, 1.0) << joint;
  }
}

}  // namespace
}  // namespace kinefit::internal
