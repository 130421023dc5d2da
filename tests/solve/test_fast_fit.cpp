// kinefit's own solver: recovery on the model's own motion, the temporal refinement carrying an
// extended limb's twist over from later bent frames.
#include <algorithm>
#include <functional>
#include <limits>
#include <random>
#include <sstream>

#include "eval/bench.hpp"
#include "eval/corruption.hpp"
#include "solve/fast_fit.hpp"
#include "model/layout.hpp"
#include "eval/metrics.hpp"
#include "eval/protocol.hpp"
#include "eval/score.hpp"
#include "solve/sequence_fit.hpp"
#include "eval/synthetic.hpp"
#include "options/algorithm_options.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

class FastFitTest : public test::MujocoFixture {
 protected:
  std::shared_ptr<const Model> load(const std::string& mjcf) {
    return test::loadH36m17Model(mjcf);
  }
  SequenceFit fit(const Model& model, const KeypointSequence& keypoints, const std::string& algorithm,
                  double temporal_huber = -1) {
    return fitWith(model, keypoints, algorithm, [&](SequenceFitOptions* o) { o->fast.temporal_huber = temporal_huber; });
  }
  SequenceFit fitWith(const Model& model, const KeypointSequence& keypoints, const std::string& algorithm,
                      const std::function<void(SequenceFitOptions*)>& adjust) {
    SequenceFitOptions options = algorithmOptions(algorithm);
    options.quiet = true;
    adjust(&options);
    std::ostringstream log;
    return fitSequence(model, keypoints, options, log);
  }
  // The protocol's sequences (one per kind and speed) of the given boundary case (0: the main
  // ones) and speed ('*': every speed).
  std::vector<ProtocolSequence> protocol(const Model& model, int boundary_case, char speed = '*') {
    ProtocolOptions options;
    options.sequences_per_speed = 1;
    std::vector<ProtocolSequence> chosen;
    for (ProtocolSequence& s : kineposeProtocol(model, options)) {
      if (s.boundary_case == boundary_case && (speed == '*' || s.speed == speed)) chosen.push_back(std::move(s));
    }
    return chosen;
  }
  // MPJAS over bodies (empty: the rotating bodies) at the listed frames (empty: all).
  // Boundary case 2's first bent frame (3): the error of the sequence fit with adjust applied.
  double firstBentError(const Model& model, const ProtocolSequence& s,
                        const std::function<void(SequenceFitOptions*)>& adjust) {
    return error(model, fitWith(model, s.motion.keypoints, "sequence", adjust), s, {3});
  }
  double error(const Model& model, const SequenceFit& result, const ProtocolSequence& s, std::vector<int> frames = {},
               const std::vector<int>& bodies = {}) {
    if (frames.empty()) {
      for (int f = 0; f < s.motion.keypoints.frames; ++f) frames.push_back(f);
    }
    return scoreAngles(bodyRotations(model, result.qpos), bodyRotations(model, s.motion.qpos),
                       bodies.empty() ? rotatingBodies(model) : bodies, frames)
        .mpjas;
  }
};

TEST_F(FastFitTest, FrameModeRecoversTheHumanoidsOwnMotionBelowOneDegree) {
  const auto model = load("mjcf/humanoid.xml");
  const SyntheticMotion motion = test::synthesize(*model, 40);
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
  EXPECT_EQ(scratch.residuals.column_parent[0], -1);
  for (int c = 1; c < columns.size(); ++c) EXPECT_LT(scratch.residuals.column_parent[c], c);
}

TEST_F(FastFitTest, SequenceModeTakesTheOpeningTwistFromLaterBentFrames) {
  // Boundary case 2: limbs extended in the first three frames. Frame by frame nothing fixes
  // their twist; the windowed temporal solve sees the bent frames after them.
  const auto model = load("mjcf/kinepose_imvip22.xml");
  for (const ProtocolSequence& s : protocol(*model, 2, 'b')) {
    std::vector<int> extended;
    for (size_t f = 0; f < s.extended.size(); ++f) {
      if (s.extended[f]) extended.push_back(static_cast<int>(f));
    }
    const double frame_by_frame = error(*model, fit(*model, s.motion.keypoints, "frame"), s, extended);
    const double sequence = error(*model, fit(*model, s.motion.keypoints, "sequence"), s, extended);
    // The backward pass hands the first bent frame's twist to the extended frames before it;
    // what remains is the twist's own motion over those three frames.
    EXPECT_LT(sequence, 0.1 * frame_by_frame) << "frame " << frame_by_frame << " sequence " << sequence;
  }
}

TEST_F(FastFitTest, RobustTemporalTermLeavesTheFramesBesideAJumpAlone) {
  // Boundary case 2 at speed b: the knees and elbows jump from straight to bent between frames 3
  // and 4. With a temporal weight strong enough to matter (1e-2, as under noise) a quadratic
  // term spreads the jump over its neighbours, so the first bent frame comes out half bent;
  // the robust (Cauchy) term hardly charges more for the whole jump and keeps that frame exact.
  const auto model = load("mjcf/kinepose_imvip22.xml");
  for (const ProtocolSequence& s : protocol(*model, 2, 'b')) {
    auto withPenalty = [](double temporal_huber) {
      return [=](SequenceFitOptions* o) {
        o->fast.lambda = 1e-2;
        o->fast.temporal_huber = temporal_huber;
      };
    };
    const double quadratic = firstBentError(*model, s, withPenalty(0)),
                 robust = firstBentError(*model, s, withPenalty(-1));
    EXPECT_LT(robust, 0.2 * quadratic) << "quadratic " << quadratic << " robust " << robust;
    EXPECT_LT(robust, 0.01);  // all 14 bodies, the unseen spine and clavicles included
  }
}

TEST_F(FastFitTest, SecondDifferencesLeaveTheBendJointsAlone) {
  // The same jump at the automatic weights, both terms quadratic: second differences on the
  // knees and elbows too (as the jitter cap has them) round it off; without them, as the
  // automatic term has it, the first bent frame stays exact.
  const auto model = load("mjcf/kinepose_imvip22.xml");
  for (const ProtocolSequence& s : protocol(*model, 2, 'b')) {
    auto quadraticWith = [](bool bend_acceleration) {
      return [=](SequenceFitOptions* o) {
        o->fast.temporal_huber = 0;
        o->fast.bend_acceleration = bend_acceleration;
      };
    };
    const double with = firstBentError(*model, s, quadraticWith(true)),
                 without = firstBentError(*model, s, quadraticWith(false));
    EXPECT_LT(without, 0.2 * with) << "with " << with << " without " << without;
    EXPECT_LT(without, 0.01);
  }
}

TEST_F(FastFitTest, SecondDifferencesCarryTheOpeningTwistsMotion) {
  // Boundary case 2 again: with first differences alone the opening frames keep the first bent
  // frame's twist; the second differences let it go on moving as the bent frames show.
  const auto model = load("mjcf/kinepose_imvip22.xml");
  std::vector<int> limbs, legs;
  limbBodies(*model, &limbs, &legs);
  ASSERT_EQ(limbs.size(), 8u);
  auto limbError = [&](const SequenceFit& result, const ProtocolSequence& s) {
    return error(*model, result, s, {0, 1, 2}, limbs);
  };
  double with = 0, without = 0;
  for (const ProtocolSequence& s : protocol(*model, 2)) {
    const SequenceFit result = fit(*model, s.motion.keypoints, "sequence");
    EXPECT_EQ(result.temporal_acceleration, 1e-3);
    with += limbError(result, s);
    without += limbError(
        fitWith(*model, s.motion.keypoints, "sequence", [](SequenceFitOptions* o) { o->fast.acceleration = 0; }), s);
  }
  EXPECT_LT(with, 0.5 * without) << "with " << with << " without " << without;
}

TEST_F(FastFitTest, WindowGradientMatchesFiniteDifferences) {
  // Both temporal terms quadratic, with Huber's penalty (changes past its threshold) and with
  // Cauchy's, with two committed frames before the window, against central differences of the
  // window's cost.
  const auto model = load("mjcf/humanoid.xml");
  const SyntheticMotion motion = test::synthesize(*model, 8);
  const FitColumns columns = fitColumns(*model);
  const int frames = 6;
  FastScratch scratch(*model, columns, frames);
  for (int k = 0; k < frames; ++k) observedTargets(*model, motion.keypoints, k + 2, &scratch.targets[k]);
  QposTrajectory window = motion.qpos.middleRows(2, frames);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal(0, 0.05);
  for (int k = 0; k < frames; ++k) {
    for (int j = 0; j < model->mj->nq; ++j) {
      if (j >= model->root_qpos + 3 && j < model->root_qpos + 7) continue;  // keep the quaternion unit
      window(k, j) += normal(rng);
    }
    // Inside the ranges, where applyColumnStep does not clamp the finite-difference steps.
    for (int c = 3; c < columns.size(); ++c) {
      double& q = window(k, columns.qpos[c]);
      q = std::clamp(q, columns.lower[c] + 1e-3, columns.upper[c] - 1e-3);
    }
  }
  const Eigen::VectorXd earlier = motion.qpos.row(0).transpose(), previous = motion.qpos.row(1).transpose();
  FastFitOptions options;
  Workspace ws(*model);
  for (const auto& [huber, penalty] : {std::pair{0.0, TemporalPenalty::Huber}, {0.03, TemporalPenalty::Huber},
                                       {0.03, TemporalPenalty::Cauchy}}) {
    const TemporalTerms terms{0.01, huber, 0.02, huber, penalty};
    windowCost(*model, ws, columns, options, terms, scratch, window, frames, previous.data(), earlier.data(), true);
    const std::vector<Eigen::VectorXd> gradient = scratch.gradient;
    const double h = 1e-6;
    for (int k = 0; k < frames; ++k) {
      for (int c = 3; c < columns.size(); c += 5) {
        Eigen::VectorXd step = Eigen::VectorXd::Zero(columns.size());
        double cost[2];
        for (int side = 0; side < 2; ++side) {
          QposTrajectory moved = window;
          step[c] = side == 0 ? h : -h;
          applyColumnStep(*model, columns, step.data(), moved.row(k).data());
          cost[side] = windowCost(*model, ws, columns, options, terms, scratch, moved, frames, previous.data(),
                                  earlier.data(), false);
        }
        const double numeric = (cost[0] - cost[1]) / (2 * h);
        EXPECT_NEAR(gradient[k][c], numeric, 1e-6 * (1 + std::abs(numeric)))
            << penaltyName(penalty) << " " << huber << " frame " << k << " column " << c;
      }
    }
  }
}

TEST_F(FastFitTest, SecondDifferencesOnlyWhereALimbIsStraight) {
  // The model's own motion keeps every knee and elbow bent by at least 0.35 rad: no window has a
  // straight limb, so the second differences are left out and the fit is the first-order one.
  const auto model = load("mjcf/humanoid.xml");
  const SyntheticMotion motion = test::synthesize(*model, 40);
  for (const ScalarJoint& joint : model->scalar_joints) {
    if (joint.bend) EXPECT_GT(motion.qpos.col(joint.qpos).cwiseAbs().minCoeff(), 0.3) << model->jointName(joint.joint);
  }
  const SequenceFit with = fit(*model, motion.keypoints, "sequence");
  EXPECT_EQ(with.temporal_acceleration, 0.0);  // no window used them
  const SequenceFit without =
      fitWith(*model, motion.keypoints, "sequence", [](SequenceFitOptions* o) { o->fast.acceleration = 0; });
  EXPECT_EQ((with.qpos - without.qpos).cwiseAbs().maxCoeff(), 0.0);
}

TEST_F(FastFitTest, WindowsStopEarlierAndKeepTheLimbs) {
  // The windows' stopping rule (window_cost_tolerance 1e-12 per frame) against a hundred times
  // stricter one on the humanoid's own motion: fewer iterations, and the same limbs. What moves
  // is where the fit settles along what h36m17 barely sees (the head's roll against the neck's
  // bend and turn, the lumbar twist), whose error is of the order of their whole motion anyway.
  const auto model = load("mjcf/humanoid.xml");
  const SyntheticMotion motion = test::synthesize(*model, 200);
  // Without the rule that raises the tolerance with the keypoints' noise (windowStopCost).
  const SequenceFit standard = fitWith(*model, motion.keypoints, "sequence",
                                       [](SequenceFitOptions* o) { o->fast.noise_stop_share = 0; });
  const SequenceFit strict = fitWith(*model, motion.keypoints, "sequence", [](SequenceFitOptions* o) {
    o->fast.noise_stop_share = 0;
    o->fast.window_cost_tolerance = 1e-14;
  });
  auto evaluations = [](const SequenceFit& f) {
    int sum = 0;
    for (const FrameReport& r : f.frames) sum += r.fit.evaluations;
    return sum;
  };
  EXPECT_LT(evaluations(standard), 0.95 * evaluations(strict));
  std::vector<int> limbs;
  for (const char* body : {"upperarm_r", "forearm_r", "upperarm_l", "forearm_l", "thigh_r", "shank_r", "thigh_l",
                           "shank_l"}) {
    limbs.push_back(mj_name2id(model->mj.get(), mjOBJ_BODY, body));
  }
  EXPECT_LT(mpjas(*model, standard.qpos, strict.qpos, limbs), 1e-4);
  const std::vector<int> bodies = rotatingBodies(*model);
  const double standard_error = mpjas(*model, standard.qpos, motion.qpos, bodies);
  const double strict_error = mpjas(*model, strict.qpos, motion.qpos, bodies);
  EXPECT_LT(std::abs(standard_error - strict_error), 1e-3) << standard_error << " vs " << strict_error;
}

TEST_F(FastFitTest, AStraighteningArmKeepsItsTwist) {
  // The protocol's a_extbent_1 (seed 1): the right shoulder sits near gimbal lock (its middle
  // hinge past -90 degrees) when the elbow straightens for the last three frames. An unlimited
  // Gauss-Newton step from the last bent frame turned the arm 2 rad about itself into its joint
  // limits, where the straight arm matches the keypoints as well and nothing brings it back.
  // (With every link weighed alike: the length weights take the unlimited step along another
  // path past this sequence's trap, and the control would show nothing.)
  const auto model = load("mjcf/kinepose_imvip22.xml");
  ProtocolSequence chosen;
  for (ProtocolSequence& s : protocol(*model, 0, 'a')) {
    if (s.name == "a_extbent_1") chosen = std::move(s);
  }
  ASSERT_EQ(chosen.name, "a_extbent_1");
  const int upper_arm = mj_name2id(model->mj.get(), mjOBJ_BODY, "ShoulderR");
  const std::vector<int> last = {27, 28, 29};
  for (const char* algorithm : {"frame", "sequence"}) {
    EXPECT_LT(error(*model, fit(*model, chosen.motion.keypoints, algorithm), chosen, last, {upper_arm}), 0.01)
        << algorithm;
    const SequenceFit unlimited = fitWith(*model, chosen.motion.keypoints, algorithm, [](SequenceFitOptions* o) {
      o->fast.max_step = std::numeric_limits<double>::infinity();
      o->weigh_links_by_length = false;
    });
    EXPECT_GT(error(*model, unlimited, chosen, last, {upper_arm}), 1.0) << algorithm;
  }
}

TEST_F(FastFitTest, WobblingBoneLengthsDoNotTiltTheTorso) {
  // Bone lengths drawn anew every frame (+-10%) leave the bones' directions alone but tilt the
  // shoulder-to-shoulder and root-to-limb links; weighed down, they no longer bend the spine.
  const auto model = load("mjcf/kinepose_imvip22.xml");
  double weighed = 0, unweighed = 0, clean = 0;
  for (const ProtocolSequence& s : protocol(*model, 0, 'b')) {
    const SequenceFit rigid = fit(*model, s.motion.keypoints, "sequence");
    EXPECT_EQ(rigid.unsteady_link_weight, 1.0);
    clean += error(*model, rigid, s);
    KeypointSequence wobbly = s.motion.keypoints;
    varyBoneLengths(*model, wobbly, 0.1, 9);
    const SequenceFit result = fit(*model, wobbly, "sequence");
    EXPECT_LT(result.unsteady_link_weight, 0.05);
    weighed += error(*model, result, s);
    unweighed += error(*model, fitWith(*model, wobbly, "sequence",
                                       [](SequenceFitOptions* o) { o->weigh_unsteady_links = false; }),
                       s);
  }
  EXPECT_LT(weighed, 0.75 * unweighed) << "weighed " << weighed << " unweighed " << unweighed << " clean " << clean;
}

TEST_F(FastFitTest, SequenceModeSmoothsTwoCentimetresOfNoise) {
  const auto model = load("mjcf/kinepose_imvip22.xml");
  double sequence = 0, frame = 0;
  for (const ProtocolSequence& s : protocol(*model, 0, 'b')) {
    KeypointSequence noisy = s.motion.keypoints;
    addKeypointNoise(noisy, 0.02, 4);
    sequence += error(*model, fit(*model, noisy, "sequence"), s);
    frame += error(*model, fit(*model, noisy, "frame"), s);
  }
  EXPECT_LT(sequence, 0.5 * frame) << "sequence " << sequence << " frame " << frame;
}

}  // namespace
}  // namespace kinefit::internal
