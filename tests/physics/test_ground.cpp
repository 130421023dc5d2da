// The floor estimate and plane geometry (src/ground.hpp).
#include <mujoco/mujoco.h>

#include <cmath>
#include <memory>
#include <random>
#include <string>

#include "kinefit/error.hpp"
#include "physics/ground.hpp"
#include "model/layout.hpp"
#include "model/model.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

constexpr double kFloorTolerance = 0.005;  // m, the brief's acceptance for a recovered floor

using DataPtr = std::unique_ptr<mjData, void (*)(mjData*)>;

class GroundTest : public test::MujocoFixture {
 protected:
  void SetUp() override {
    test::MujocoFixture::SetUp();
    model_ = test::loadH36m17Model("mjcf/humanoid.xml");
  }

  int keypoint(const char* name) const { return model_->layout.keypointIndex(name); }

  // frames of the rest pose's keypoints in keypoint metres (model / scale), standing on z = floor.
  KeypointSequence standing(int frames, double floor, double scale) const {
    const mjModel* m = model_->mj.get();
    DataPtr d(mj_makeData(m), mj_deleteData);
    mj_kinematics(m, d.get());
    KeypointSequence keypoints;
    keypoints.frames = frames;
    keypoints.keypoints = static_cast<int>(model_->layout.keypoints.size());
    keypoints.xyz.assign(static_cast<size_t>(frames) * keypoints.keypoints * 3, 0);
    for (int f = 0; f < frames; ++f) {
      for (int k = 0; k < keypoints.keypoints; ++k) {
        Eigen::Vector3d p(d->site_xpos + 3 * model_->keypoint_site[k]);
        p.z() += floor;
        keypoints.point(f, k) = p / scale;
      }
    }
    return keypoints;
  }

  // Raises both ankles of frame f by the given heights [model metres].
  void liftAnkles(KeypointSequence* keypoints, int f, double right, double left, double scale) const {
    keypoints->point(f, keypoint("ankle_r")).z() += right / scale;
    keypoints->point(f, keypoint("ankle_l")).z() += left / scale;
  }

  std::shared_ptr<const Model> model_;
};

TEST_F(GroundTest, FindsTheScenesFloorAndNoneInTheBareHumanoid) {
  FloorPlane plane;
  EXPECT_FALSE(findFloorPlane(model_->mj.get(), &plane));
  const auto scene = loadMjcf(test::repoPath("mjcf/scene.xml"));
  ASSERT_TRUE(findFloorPlane(scene.get(), &plane));
  EXPECT_STREQ(mj_id2name(scene.get(), mjOBJ_GEOM, plane.geom), "floor");
  EXPECT_NEAR((plane.normal - Eigen::Vector3d::UnitZ()).norm(), 0, 1e-12);
  EXPECT_NEAR(plane.offset, 0, 1e-12);
}

TEST_F(GroundTest, TiltedRaisedPlaneHasItsNormalAndOffset) {
  // A plane through (0, 0, 0.3) tilted 30 deg about x: offset = n . p.
  const char* xml = R"(<mujoco><worldbody>
      <geom name="floor" type="plane" size="1 1 0.1" pos="0 0 0.3" euler="30 0 0"/>
    </worldbody></mujoco>)";
  const std::string dir = test::makeTempDir();
  const std::string path = dir + "/tilted.xml";
  FILE* file = std::fopen(path.c_str(), "w");
  std::fputs(xml, file);
  std::fclose(file);
  const auto m = loadMjcf(path);
  FloorPlane plane;
  ASSERT_TRUE(findFloorPlane(m.get(), &plane));
  const double a = 30 * M_PI / 180;
  EXPECT_NEAR((plane.normal - Eigen::Vector3d(0, -std::sin(a), std::cos(a))).norm(), 0, 1e-9);
  EXPECT_NEAR(plane.offset, 0.3 * std::cos(a), 1e-9);
}

TEST_F(GroundTest, AnalyticGeomDistancesAgreeWithMujocoPlaneContacts) {
  // One body per primitive type, each posed at a random orientation a little into the floor.
  const char* xml = R"(<mujoco><size nconmax="200"/><worldbody>
      <geom name="floor" type="plane" size="0 0 0.1"/>
      <body name="s"><freejoint/><geom type="sphere" size="0.05"/></body>
      <body name="c"><freejoint/><geom type="capsule" size="0.04 0.1"/></body>
      <body name="b"><freejoint/><geom type="box" size="0.05 0.08 0.12"/></body>
      <body name="y"><freejoint/><geom type="cylinder" size="0.05 0.1"/></body>
    </worldbody></mujoco>)";
  const std::string path = test::makeTempDir() + "/primitives.xml";
  FILE* file = std::fopen(path.c_str(), "w");
  std::fputs(xml, file);
  std::fclose(file);
  const auto m = loadMjcf(path);
  DataPtr d(mj_makeData(m.get()), mj_deleteData);
  FloorPlane plane;
  ASSERT_TRUE(findFloorPlane(m.get(), &plane));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(-1, 1);
  for (int trial = 0; trial < 20; ++trial) {
    for (int b = 0; b < 4; ++b) {
      mjtNum* q = d->qpos + 7 * b;
      q[0] = 0.5 * b;
      q[1] = 0;
      q[2] = 0.03;  // every geom reaches at least 0.04 m from its centre: all penetrate
      Eigen::Vector4d quat(unit(rng), unit(rng), unit(rng), unit(rng));
      quat.normalize();
      for (int k = 0; k < 4; ++k) q[3 + k] = quat[k];
    }
    mj_kinematics(m.get(), d.get());
    mj_collision(m.get(), d.get());
    for (int g = 1; g < m->ngeom; ++g) {
      double deepest = INFINITY;
      for (int i = 0; i < d->ncon; ++i) {
        if (d->contact[i].geom1 == g || d->contact[i].geom2 == g) deepest = std::min(deepest, d->contact[i].dist);
      }
      ASSERT_TRUE(std::isfinite(deepest)) << "geom " << g << " trial " << trial;
      EXPECT_NEAR(geomPlaneDistance(m.get(), d.get(), g, plane), deepest, 1e-9)
          << "geom type " << m->geom_type[g] << " trial " << trial;
    }
  }
}

TEST_F(GroundTest, FootKeypointsOfH36mAreTheAnklesAtTheirRestHeight) {
  const std::vector<FootKeypoint> feet = footKeypoints(*model_);
  ASSERT_EQ(feet.size(), 2u);
  EXPECT_EQ(feet[0].keypoint, keypoint("ankle_r"));
  EXPECT_EQ(feet[1].keypoint, keypoint("ankle_l"));
  EXPECT_NEAR(feet[0].sole_offset, 0.110, 1e-9);  // the ankle above the shoe's sole
}

TEST_F(GroundTest, StandingOnAPlaneRecoversItsHeight) {
  const double scale = 1.1;
  for (double floor : {0.0, 0.37, -1.2}) {
    KeypointSequence keypoints = standing(60, floor, scale);
    std::mt19937 rng(3);
    std::normal_distribution<double> noise(0, 0.004);  // m, a good 3D estimator's jitter
    for (double& v : keypoints.xyz) v += noise(rng);
    const GroundEstimate estimate = estimateGround(*model_, keypoints, scale);
    EXPECT_NEAR(estimate.height, floor, kFloorTolerance) << estimate.reason;
    EXPECT_TRUE(estimate.reliable) << estimate.reason;
    EXPECT_GT(estimate.confidence, 0.9);
    EXPECT_EQ(estimate.foot_frames, 60);
  }
}

// Ankle lift [m] of a foot at gait phase phi (rad): swing in the first half of the cycle (up to
// 12 cm), stance in the second, flat until 70 % of stance and then rising by up to 4 cm (heel-off).
double ankleLift(double phi) {
  const double cycle = std::fmod(phi, 2 * M_PI);
  if (cycle < M_PI) return 0.12 * std::sin(cycle);
  const double stance = (cycle - M_PI) / M_PI;
  return 0.04 * std::pow(std::max(0.0, (stance - 0.7) / 0.3), 2);
}

TEST_F(GroundTest, WalkingOnAPlaneRecoversItsHeight) {
  const double scale = 0.9, floor = 0.25;
  const int frames = 120;
  KeypointSequence keypoints = standing(frames, floor, scale);
  std::mt19937 rng(4);
  std::normal_distribution<double> noise(0, 0.003);
  for (int f = 0; f < frames; ++f) {
    const double phi = 2 * M_PI * f / 40.0;
    liftAnkles(&keypoints, f, ankleLift(phi) + noise(rng), ankleLift(phi + M_PI) + noise(rng), scale);
  }
  const GroundEstimate estimate = estimateGround(*model_, keypoints, scale);
  EXPECT_NEAR(estimate.height, floor, kFloorTolerance) << estimate.reason;
  EXPECT_TRUE(estimate.reliable) << estimate.reason;
}

TEST_F(GroundTest, AFallWithFeetRisingIsNotReliable) {
  // Stands for 15 frames, then both feet leave the floor and rise 1.2 m (tumbling over).
  const double scale = 1.0;
  const int frames = 90;
  KeypointSequence keypoints = standing(frames, 0.0, scale);
  for (int f = 15; f < frames; ++f) {
    const double lift = 1.2 * (f - 15) / (frames - 15);
    liftAnkles(&keypoints, f, lift, lift * 0.8, scale);
  }
  const GroundEstimate estimate = estimateGround(*model_, keypoints, scale);
  EXPECT_FALSE(estimate.reliable) << estimate.reason;
  EXPECT_LT(estimate.confidence, 0.5);
  EXPECT_GT(estimate.spread, 0.05);
  EXPECT_NE(estimate.reason.find("not reliable"), std::string::npos);
}

TEST_F(GroundTest, AJumpWithLongFlightIsNotReliable) {
  const double scale = 1.0;
  const int frames = 60;
  KeypointSequence keypoints = standing(frames, 0.0, scale);
  for (int f = 10; f < 50; ++f) {
    const double lift = 0.6 * std::sin(M_PI * (f - 10) / 40.0);
    liftAnkles(&keypoints, f, lift, lift, scale);
  }
  const GroundEstimate estimate = estimateGround(*model_, keypoints, scale);
  EXPECT_FALSE(estimate.reliable) << estimate.reason;
  EXPECT_NEAR(estimate.height, 0, kFloorTolerance);  // the take-off and landing frames still find it
}

TEST_F(GroundTest, NoFootKeypointsAnywhereIsNotReliable) {
  KeypointSequence keypoints = standing(10, 0.0, 1.0);
  for (int f = 0; f < 10; ++f) {
    keypoints.point(f, keypoint("ankle_r")).setConstant(NAN);
    keypoints.point(f, keypoint("ankle_l")).setConstant(NAN);
  }
  const GroundEstimate estimate = estimateGround(*model_, keypoints, 1.0);
  EXPECT_FALSE(estimate.reliable);
  EXPECT_EQ(estimate.foot_frames, 0);
  EXPECT_NE(estimate.reason.find("no frame has a foot keypoint"), std::string::npos);
}

TEST_F(GroundTest, NonPositiveScaleIsAnError) {
  const KeypointSequence keypoints = standing(3, 0.0, 1.0);
  EXPECT_NE(errorOf([&] { estimateGround(*model_, keypoints, 0); }).find("scale"), std::string::npos);
}

}  // namespace
}  // namespace kinefit::internal
