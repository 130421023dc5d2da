// Per-frame physical checks (src/physics_checks.hpp) on the humanoid and its floor scene.
#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "kinefit/error.hpp"
#include "model/layout.hpp"
#include "model/model.hpp"
#include "physics/physics_checks.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

constexpr double kDepthTolerance = 0.5e-3;  // m, issue 5's acceptance for the lowering test
constexpr double kExact = 1e-9;             // m, quantities that are exact up to rounding

class PhysicsChecksTest : public test::MujocoFixture {
 protected:
  void SetUp() override {
    test::MujocoFixture::SetUp();
    const std::string path = test::repoPath("mjcf/scene.xml");
    scene_ = modelWithoutLayout(loadMjcf(path), path);
    ws_ = std::make_unique<PhysicsWorkspace>(*scene_);
    checks_ = makePhysicsModel(scene_, {}, ws_.get());
  }

  const mjModel* mj() const { return scene_->mj.get(); }

  // frames copies of the rest pose (standing, soles on z = 0).
  QposTrajectory rest(int frames) const {
    QposTrajectory q(frames, mj()->nq);
    for (int f = 0; f < frames; ++f) {
      for (int i = 0; i < mj()->nq; ++i) q(f, i) = mj()->qpos0[i];
    }
    return q;
  }

  int qposOf(const char* joint) const { return mj()->jnt_qposadr[mj_name2id(mj(), mjOBJ_JOINT, joint)]; }

  // The checks with the scene's floor and default options.
  CheckSeries run(const QposTrajectory& q, double fps = 30) { return checkTrajectory(checks_, *ws_, q, fps); }

  std::vector<CheckSummary> summarize(const CheckSeries& series) const {
    return summarizeChecks(checks_, series, CheckThresholds());
  }

  const CheckSummary& find(const std::vector<CheckSummary>& summaries, const std::string& name) const {
    const auto it = std::find_if(summaries.begin(), summaries.end(),
                                 [&](const CheckSummary& s) { return s.name == name; });
    if (it == summaries.end()) throw std::runtime_error("no summary " + name);
    return *it;
  }

  std::string bodyName(int id) const { return scene_->bodyName(id); }
  std::string geomName(int id) const { return mj_id2name(mj(), mjOBJ_GEOM, id); }

  std::shared_ptr<const Model> scene_;
  std::unique_ptr<PhysicsWorkspace> ws_;
  PhysicsModel checks_;
};

TEST_F(PhysicsChecksTest, SceneFloorIsThePlaneGeomAndFeetAreHeelSoleAndToeGeoms) {
  const PhysicsModel& checks = checks_;
  ASSERT_TRUE(checks.has_floor);
  EXPECT_EQ(geomName(checks.floor.geom), "floor");
  EXPECT_NEAR(checks.floor.offset, 0, kExact);
  std::set<std::string> feet;
  for (int g : checks.foot_geoms) feet.insert(geomName(g));
  EXPECT_EQ(feet, (std::set<std::string>{"heel_r_geom", "sole_r_medial_geom", "sole_r_lateral_geom", "toe_r_geom",
                                         "heel_l_geom", "sole_l_medial_geom", "sole_l_lateral_geom", "toe_l_geom"}));
  EXPECT_EQ(std::count(checks.body_geoms.begin(), checks.body_geoms.end(), checks.floor.geom), 0);
}

TEST_F(PhysicsChecksTest, RestPoseStandsOnTheFloorWithoutPenetrationOrJitter) {
  const CheckSeries series = run(rest(5));
  for (const FrameChecks& c : series.frames) {
    EXPECT_NEAR(c.floor_penetration, 0, kExact);
    EXPECT_NEAR(c.float_height, 0, kExact);
    EXPECT_EQ(c.self_penetration, 0);
    EXPECT_EQ(c.self_body1, -1);
    EXPECT_EQ(c.foot_contacts, 8);  // heels, both sole capsules and toes: every foot geom touches
  }
  // A static pose has no acceleration: jitter is exactly 0 where it is defined (not at the ends).
  EXPECT_TRUE(std::isnan(series.frames.front().jitter));
  EXPECT_TRUE(std::isnan(series.frames.back().jitter));
  for (int f = 1; f < 4; ++f) EXPECT_EQ(series.frames[f].jitter, 0) << "frame " << f;
  const auto summaries = summarize(series);
  for (const CheckSummary& s : summaries) EXPECT_TRUE(s.pass) << s.name << " " << s.value << " " << s.detail;
}

TEST_F(PhysicsChecksTest, LoweringTheStandingModelByDGivesPenetrationD) {
  for (double depth : {0.001, 0.004, 0.01, 0.025, 0.05}) {
    QposTrajectory q = rest(1);
    q(0, 2) -= depth;
    const CheckSeries series = run(q);
    EXPECT_NEAR(series.frames[0].floor_penetration, depth, kDepthTolerance) << "depth " << depth;
    const std::string geom = geomName(series.frames[0].floor_geom);
    EXPECT_TRUE(geom.rfind("heel_", 0) == 0 || geom.rfind("sole_", 0) == 0 || geom.rfind("toe_", 0) == 0) << geom;
    EXPECT_EQ(series.frames[0].float_height, 0);
  }
}

TEST_F(PhysicsChecksTest, FloorDistanceAgreesWithMujocoPlaneContacts) {
  // Two routes: the analytic lowest geom point and MuJoCo's plane contacts (dist = -depth).
  QposTrajectory q = rest(1);
  q(0, 2) -= 0.03;
  q(0, qposOf("ankle_r_dorsiflexion")) = 0.3;  // tilts the right sole capsules into the floor
  q(0, qposOf("toes_l_flexion")) = -0.5;
  const PhysicsModel& checks = checks_;
  PhysicsWorkspace& ws = *ws_;
  mjData* d = ws.ws.data.get();
  mju_copy(d->qpos, q.row(0).data(), mj()->nq);
  mj_kinematics(mj(), d);
  mj_collision(mj(), d);
  int compared = 0;
  for (int g : checks.body_geoms) {
    double deepest = INFINITY;
    for (int i = 0; i < d->ncon; ++i) {
      const mjContact& c = d->contact[i];
      if ((c.geom1 == checks.floor.geom && c.geom2 == g) || (c.geom2 == checks.floor.geom && c.geom1 == g)) {
        deepest = std::min(deepest, static_cast<double>(c.dist));
      }
    }
    if (!std::isfinite(deepest)) continue;
    EXPECT_NEAR(geomPlaneDistance(mj(), d, g, checks.floor), deepest, 1e-9) << geomName(g);
    ++compared;
  }
  EXPECT_GE(compared, 5);  // both heels, the right toe and the sole capsules at least
}

TEST_F(PhysicsChecksTest, RaisedModelFloatsByTheLiftAndTouchesNothing) {
  QposTrajectory q = rest(1);
  q(0, 2) += 0.1;
  const CheckSeries series = run(q);
  EXPECT_NEAR(series.frames[0].float_height, 0.1, kExact);
  EXPECT_EQ(series.frames[0].floor_penetration, 0);
  EXPECT_EQ(series.frames[0].foot_contacts, 0);
  const auto summaries = summarize(series);
  EXPECT_FALSE(find(summaries, "float").pass);
}

TEST_F(PhysicsChecksTest, ModelWithoutFloorIsCheckedAgainstTheGivenHeight) {
  const std::string path = test::repoPath("mjcf/humanoid.xml");
  const auto humanoid = modelWithoutLayout(loadMjcf(path), path);
  PhysicsCheckOptions options;
  options.floor_height = 0.02;
  PhysicsWorkspace ws(*humanoid);
  const PhysicsModel checks = makePhysicsModel(humanoid, options, &ws);
  ASSERT_TRUE(checks.has_floor);
  EXPECT_EQ(checks.floor.geom, -1);
  QposTrajectory q(1, humanoid->mj->nq);
  for (int i = 0; i < humanoid->mj->nq; ++i) q(0, i) = humanoid->mj->qpos0[i];
  const CheckSeries series = checkTrajectory(checks, ws, q, 30);
  EXPECT_NEAR(series.frames[0].floor_penetration, 0.02, kExact);
}

TEST_F(PhysicsChecksTest, NoFloorSkipsFloorChecks) {
  PhysicsCheckOptions options;
  options.floor = false;
  const PhysicsModel checks = makePhysicsModel(scene_, options, ws_.get());
  const CheckSeries series = checkTrajectory(checks, *ws_, rest(3), 30);
  EXPECT_TRUE(std::isnan(series.frames[0].floor_penetration));
  const auto summaries = summarizeChecks(checks, series, CheckThresholds());
  for (const CheckSummary& s : summaries) {
    EXPECT_NE(s.name, "floor_penetration");
    EXPECT_NE(s.name, "skating");
  }
}

TEST_F(PhysicsChecksTest, CrossedLegsReportTheLegPairAndADepth) {
  QposTrajectory q = rest(1);
  q(0, 2) += 0.05;  // clear of the floor, so that only the legs meet
  q(0, qposOf("hip_r_adduction")) = 0.45;
  q(0, qposOf("hip_l_adduction")) = 0.45;
  const CheckSeries series = run(q);
  const FrameChecks& c = series.frames[0];
  ASSERT_GE(c.self_body1, 0);
  const std::set<std::string> pair = {bodyName(c.self_body1), bodyName(c.self_body2)};
  const std::set<std::set<std::string>> legs = {{"thigh_r", "thigh_l"}, {"shank_r", "shank_l"}};
  EXPECT_EQ(legs.count(pair), 1u) << *pair.begin() << " / " << *pair.rbegin();
  EXPECT_GT(c.self_penetration, 0.01);
  const auto summaries = summarize(series);
  const CheckSummary& self = find(summaries, "self_penetration");
  EXPECT_FALSE(self.pass);
  EXPECT_NE(self.detail.find("_r"), std::string::npos);
}

TEST_F(PhysicsChecksTest, SelfPenetrationDepthIsMujocosContactDistance) {
  // The deepest body-body contact in the crossed-leg pose equals -dist of MuJoCo's contact,
  // and excluded neighbours (thigh and shank at the knee) never show up.
  QposTrajectory q = rest(1);
  q(0, 2) += 0.05;
  q(0, qposOf("hip_r_adduction")) = 0.3;
  q(0, qposOf("hip_l_adduction")) = 0.3;
  q(0, qposOf("knee_r_flexion")) = 2.3;
  const PhysicsModel& checks = checks_;
  PhysicsWorkspace& ws = *ws_;
  mjData* d = ws.ws.data.get();
  mju_copy(d->qpos, q.row(0).data(), mj()->nq);
  mj_kinematics(mj(), d);
  mj_collision(mj(), d);
  FrameChecks c;
  checkFrame(checks, ws, &c, nullptr);
  double deepest = 0;
  for (int i = 0; i < d->ncon; ++i) {
    const int b1 = mj()->geom_bodyid[d->contact[i].geom1], b2 = mj()->geom_bodyid[d->contact[i].geom2];
    if (b1 > 0 && b2 > 0) deepest = std::max(deepest, -static_cast<double>(d->contact[i].dist));
    const std::set<std::string> pair = {bodyName(b1), bodyName(b2)};
    EXPECT_NE(pair, (std::set<std::string>{"thigh_r", "shank_r"}));
  }
  EXPECT_GT(deepest, 0);
  EXPECT_EQ(c.self_penetration, deepest);
}

TEST_F(PhysicsChecksTest, JointOutsideItsRangeIsNamedWithItsFrame) {
  QposTrajectory q = rest(6);
  const int knee = qposOf("knee_r_flexion");
  q(3, knee) = -0.3;  // range -0.08727 .. 2.35619
  const CheckSeries series = run(q);
  EXPECT_NEAR(series.frames[3].joint_margin, -0.3 + 0.08727, 1e-9);
  const auto summaries = summarize(series);
  const CheckSummary& range = find(summaries, "joint_range");
  EXPECT_FALSE(range.pass);
  EXPECT_EQ(range.worst_frame, 3);
  EXPECT_EQ(range.detail, "knee_r_flexion");
  // In range everywhere else: the rest pose keeps a positive margin.
  EXPECT_GT(series.frames[2].joint_margin, 0);
}

TEST_F(PhysicsChecksTest, PlantedFeetMovedOneCentimetrePerFrameSkateOneCentimetrePerFrame) {
  QposTrajectory q = rest(10);
  for (int f = 0; f < 10; ++f) q(f, 0) += 0.01 * f;
  const CheckSeries series = run(q);
  EXPECT_TRUE(std::isnan(series.frames[0].skating));
  for (int f = 1; f < 10; ++f) EXPECT_NEAR(series.frames[f].skating, 0.01, kExact) << "frame " << f;
  // At 30 fps, 1 cm per frame is 0.3 m/s: below GMD's 0.5 m/s, so no frame counts as skating ...
  const auto slow = summarize(series);
  EXPECT_EQ(find(slow, "skating").value, 0);
  // ... while at 60 fps it is 0.6 m/s and every frame pair skates.
  const auto fast = summarize(run(q, 60));
  EXPECT_EQ(find(fast, "skating").value, 1);
  EXPECT_FALSE(find(fast, "skating").pass);
}

TEST_F(PhysicsChecksTest, FeetInTheAirDoNotSkate) {
  QposTrajectory q = rest(4);
  for (int f = 0; f < 4; ++f) {
    q(f, 0) += 0.05 * f;
    q(f, 2) += 0.2;
  }
  for (const FrameChecks& c : run(q).frames) {
    if (!std::isnan(c.skating)) EXPECT_EQ(c.skating, 0);
  }
}

TEST_F(PhysicsChecksTest, JitterIsTheAccelerationOfTheSites) {
  // Root height z(t) = z0 + a t^2 / 2: every site's second difference is a / fps^2 exactly.
  const double a = 2.0, fps = 30;
  QposTrajectory q = rest(8);
  for (int f = 0; f < 8; ++f) q(f, 2) += 0.5 * a * std::pow(f / fps, 2);
  const CheckSeries series = run(q, fps);
  for (int f = 1; f < 7; ++f) EXPECT_NEAR(series.frames[f].jitter, a, 1e-6) << "frame " << f;
}

TEST_F(PhysicsChecksTest, LinkAngleIsZeroForKeypointsAtTheModelsOwnSites) {
  const auto model = test::loadH36m17Model("mjcf/scene.xml");
  PhysicsWorkspace ws(*model);
  const PhysicsModel checks = makePhysicsModel(model, {}, &ws);
  QposTrajectory q = rest(2);
  q(1, qposOf("elbow_r_flexion")) = 1.0;
  // Keypoints of frame 0's pose for both frames: frame 1's bent elbow is off.
  KeypointSequence keypoints;
  keypoints.frames = 2;
  keypoints.keypoints = static_cast<int>(model->layout.keypoints.size());
  keypoints.xyz.assign(static_cast<size_t>(2 * keypoints.keypoints * 3), 0);
  mjData* d = ws.ws.data.get();
  mju_copy(d->qpos, q.row(0).data(), model->mj->nq);
  mj_kinematics(model->mj.get(), d);
  for (int f = 0; f < 2; ++f) {
    for (int k = 0; k < keypoints.keypoints; ++k) {
      keypoints.point(f, k) = Eigen::Map<const Eigen::Vector3d>(d->site_xpos + 3 * model->keypoint_site[k]);
    }
  }
  const CheckSeries series = checkTrajectory(checks, ws, q, 30, &keypoints);
  EXPECT_NEAR(series.frames[0].link_angle, 0, 1e-6);
  EXPECT_GT(series.frames[1].link_angle, 0.01);
  const auto summaries = summarizeChecks(checks, series, CheckThresholds());
  EXPECT_NEAR(find(summaries, "link_angle").worst, series.frames[1].link_angle, 1e-12);
}

// Keypoints at the model's own sites for every frame of q (the layout's keypoints, z up).
KeypointSequence keypointsAtSites(const Model& model, PhysicsWorkspace& ws, const QposTrajectory& q) {
  KeypointSequence keypoints;
  keypoints.frames = static_cast<int>(q.rows());
  keypoints.keypoints = static_cast<int>(model.layout.keypoints.size());
  keypoints.xyz.assign(static_cast<size_t>(keypoints.frames) * keypoints.keypoints * 3, std::nan(""));
  mjData* d = ws.ws.data.get();
  for (int f = 0; f < keypoints.frames; ++f) {
    mju_copy(d->qpos, q.row(f).data(), model.mj->nq);
    mj_kinematics(model.mj.get(), d);
    for (int k = 0; k < keypoints.keypoints; ++k) {
      if (model.keypoint_site[k] >= 0) {
        keypoints.point(f, k) = Eigen::Map<const Eigen::Vector3d>(d->site_xpos + 3 * model.keypoint_site[k]);
      }
    }
  }
  return keypoints;
}

TEST_F(PhysicsChecksTest, WithKeypointsJitterIsJudgedAgainstTheKeypointsOwn) {
  const auto model = test::loadH36m17Model("mjcf/scene.xml");
  PhysicsWorkspace ws(*model);
  const PhysicsModel checks = makePhysicsModel(model, {}, &ws);
  // A root that accelerates: keypoints at the model's sites have exactly the sites' acceleration.
  QposTrajectory q = rest(12);
  for (int f = 0; f < 12; ++f) q(f, 2) += 0.5 * 3.0 * std::pow(f / 30.0, 2);
  KeypointSequence keypoints = keypointsAtSites(*model, ws, q);
  CheckSeries series = checkTrajectory(checks, ws, q, 30, &keypoints);
  EXPECT_NEAR(series.keypoint_scale, 1, 1e-9);
  EXPECT_NEAR(series.frames[5].site_jitter, 3.0, 1e-6);
  EXPECT_NEAR(series.frames[5].keypoint_jitter, 3.0, 1e-6);
  CheckSummary jitter = find(summarizeChecks(checks, series, CheckThresholds()), "jitter");
  EXPECT_EQ(jitter.tested, "ratio");
  EXPECT_NEAR(jitter.value, 1.0, 1e-6);
  EXPECT_TRUE(jitter.pass);

  // An elbow that shakes while its keypoints stay still adds acceleration the keypoints lack.
  QposTrajectory shaking = q;
  for (int f = 0; f < 12; ++f) shaking(f, qposOf("elbow_r_flexion")) = 0.5 + 0.05 * (f % 2);
  KeypointSequence still = keypointsAtSites(*model, ws, q);
  series = checkTrajectory(checks, ws, shaking, 30, &still);
  jitter = find(summarizeChecks(checks, series, CheckThresholds()), "jitter");
  EXPECT_GT(jitter.value, 1.05);
  EXPECT_FALSE(jitter.pass);
  CheckThresholds loose;
  loose.max_jitter_ratio = 10;
  EXPECT_TRUE(find(summarizeChecks(checks, series, loose), "jitter").pass);

  // Keypoints twice as far apart (another unit or scale) count at the model's scale: the same ratio.
  for (double& x : keypoints.xyz) x *= 2;
  series = checkTrajectory(checks, ws, q, 30, &keypoints);
  EXPECT_NEAR(series.keypoint_scale, 0.5, 1e-9);
  EXPECT_NEAR(find(summarizeChecks(checks, series, CheckThresholds()), "jitter").value, 1.0, 1e-6);
}

TEST_F(PhysicsChecksTest, AStillSubjectsJitterIsJudgedAgainstTheFloor) {
  // A subject standing still: the keypoints do not move at all, the fitted elbow trembles by
  // 0.002 rad (a wrist moving half a millimetre). A ratio to the keypoints' zero would fail any
  // fit; against the floor of 1 m/s^2 it is a small fraction.
  const auto model = test::loadH36m17Model("mjcf/scene.xml");
  PhysicsWorkspace ws(*model);
  const PhysicsModel checks = makePhysicsModel(model, {}, &ws);
  const QposTrajectory q = rest(12);
  QposTrajectory trembling = q;
  for (int f = 0; f < 12; ++f) trembling(f, qposOf("elbow_r_flexion")) = 0.5 + 0.002 * (f % 2);
  KeypointSequence still = keypointsAtSites(*model, ws, q);
  const CheckSeries series = checkTrajectory(checks, ws, trembling, 30, &still);
  CheckSummary jitter = find(summarizeChecks(checks, series, CheckThresholds()), "jitter");
  EXPECT_EQ(jitter.tested, "ratio");
  EXPECT_GT(jitter.value, 0.001);
  EXPECT_LT(jitter.value, 0.5);
  EXPECT_TRUE(jitter.pass);
  EXPECT_TRUE(contains(jitter.detail, "counted as the floor")) << jitter.detail;
  CheckThresholds low_floor;  // a floor far below the tremble: the tremble fails
  low_floor.jitter_floor = 1e-3;
  EXPECT_FALSE(find(summarizeChecks(checks, series, low_floor), "jitter").pass);
}

TEST_F(PhysicsChecksTest, WithoutKeypointsJitterKeepsItsAbsoluteLimit) {
  QposTrajectory q = rest(8);
  for (int f = 0; f < 8; ++f) q(f, 2) += 0.5 * 20.0 * std::pow(f / 30.0, 2);
  const CheckSummary jitter = find(summarize(run(q)), "jitter");
  EXPECT_EQ(jitter.tested, "mean");
  EXPECT_EQ(jitter.threshold, CheckThresholds().max_mean_jitter);
  EXPECT_FALSE(jitter.pass);  // 20 m/s^2 > 10
}

TEST_F(PhysicsChecksTest, WrongColumnCountIsRefused) {
  const PhysicsModel& checks = checks_;
  PhysicsWorkspace& ws = *ws_;
  const QposTrajectory q = QposTrajectory::Zero(2, mj()->nq - 1);
  const std::string message = errorOf([&] { checkTrajectory(checks, ws, q, 30); });
  EXPECT_NE(message.find("nq = 50"), std::string::npos) << message;
}

TEST_F(PhysicsChecksTest, WorkspaceOfAnotherModelIsRefused) {
  const std::string path = test::repoPath("mjcf/humanoid.xml");
  PhysicsWorkspace other(*modelWithoutLayout(loadMjcf(path), path));
  const std::string message = errorOf([&] { checkTrajectory(checks_, other, rest(2), 30); });
  EXPECT_NE(message.find("another model"), std::string::npos) << message;
}

TEST_F(PhysicsChecksTest, UnknownFootGeomListsTheModelsGeoms) {
  PhysicsCheckOptions options;
  options.foot_geoms = {"heel_x_geom"};
  const std::string message = errorOf([&] { makePhysicsModel(scene_, options, ws_.get()); });
  EXPECT_NE(message.find("heel_x_geom"), std::string::npos) << message;
  EXPECT_NE(message.find("heel_r_geom"), std::string::npos) << message;
}

TEST_F(PhysicsChecksTest, TenThousandFramesRunWellWithinSeconds) {
  // Not a benchmark (kinefit bench measures speed): a coarse guard against a per-frame
  // mj_forward or allocation creeping in; the goal is < 1 s in a Release build.
  QposTrajectory q = rest(10000);
  for (int f = 0; f < 10000; ++f) q(f, qposOf("knee_r_flexion")) = 0.5 + 0.5 * std::sin(f * 0.01);
  const auto start = std::chrono::steady_clock::now();
  const CheckSeries series = run(q);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(series.frames.size(), 10000u);
  EXPECT_LT(seconds, 5.0);
  RecordProperty("seconds_for_10000_frames", std::to_string(seconds));
  std::printf("10000 frames: %.3f s\n", seconds);
}

}  // namespace
}  // namespace kinefit::internal
