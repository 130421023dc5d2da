// The camera path and the keypoint placement of a rendered trajectory (src/render/render_scene.hpp).
#include <gtest/gtest.h>

#include <cmath>

#include "render/render_scene.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

TEST(RenderScene, TheTrackingCameraGlidesWithTheRootAndFrameFDoesNotDependOnTheFramesDrawn) {
  std::vector<Eigen::Vector3d> path;
  for (int f = 0; f < 90; ++f) path.emplace_back(0.02 * f, 0, 0.9 + 0.1 * std::sin(f));  // walks along x, bobs
  const std::vector<CameraPose> cameras = cameraPath(path, 1.75, 0, 30, RenderCamera::Mode::Track);
  ASSERT_EQ(cameras.size(), 90u);
  // A centred 31-frame average: frame 45 looks at x = 0.9 exactly, at a fixed height.
  EXPECT_NEAR(cameras[45].lookat.x(), 0.9, 1e-12);
  EXPECT_NEAR(cameras[45].lookat.z(), 0.875, 1e-12);
  EXPECT_NEAR(cameras[10].lookat.z(), 0.875, 1e-12);
  for (int f = 1; f < 90; ++f) EXPECT_LT(std::abs(cameras[f].lookat.x() - cameras[f - 1].lookat.x()), 0.0201);
}

TEST(RenderScene, TheFixedCameraHoldsTheWholePath) {
  std::vector<Eigen::Vector3d> path = {{0, 0, 1}, {4, 0, 1}, {2, 3, 1}};
  const std::vector<CameraPose> fixed = cameraPath(path, 1.75, 0, 30, RenderCamera::Mode::Fixed);
  const std::vector<CameraPose> track = cameraPath(path, 1.75, 0, 30, RenderCamera::Mode::Track);
  EXPECT_NEAR(fixed[0].lookat.x(), 2, 1e-12);
  EXPECT_NEAR(fixed[0].lookat.y(), 1.5, 1e-12);
  EXPECT_EQ(fixed[0].lookat, fixed[2].lookat);
  EXPECT_GT(fixed[0].distance, track[0].distance + 5);  // 1.2 x the 5 m diagonal further out
}

TEST(RenderScene, KeypointsArePlacedScaledAndShiftedAndMissingOnesStayMissing) {
  KeypointSequence keypoints;
  keypoints.frames = 1;
  keypoints.keypoints = 2;
  keypoints.xyz = {1, 2, 3, NAN, 0, 0};
  const std::vector<double> placed = placeKeypoints(keypoints, 2, {0, 0, -0.5});
  EXPECT_EQ(placed[0], 2);
  EXPECT_EQ(placed[1], 4);
  EXPECT_EQ(placed[2], 5.5);
  EXPECT_TRUE(std::isnan(placed[3]));
}

}  // namespace
}  // namespace kinefit::internal
