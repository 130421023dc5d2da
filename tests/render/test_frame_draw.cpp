// Drawing frames offscreen (src/render/frame_draw.hpp) through the public Renderer: the same
// inputs give the same pixels, penetration turns geoms red, planted feet green, keypoints show.
#include <gtest/gtest.h>

#include "kinefit/error.hpp"
#include "kinefit/render.hpp"
#include "render/frame_draw.hpp"
#include "render/gl_context.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

// Pixels at least this far from neutral towards red (r high, g and b low) or green.
int countPixels(const Image& image, bool red) {
  int n = 0;
  for (size_t i = 0; i + 2 < image.rgb.size(); i += 3) {
    const int r = image.rgb[i], g = image.rgb[i + 1], b = image.rgb[i + 2];
    if (red ? (r > 150 && g < 80 && b < 80) : (g > 140 && r < 100 && b < 120)) ++n;
  }
  return n;
}

class FrameDrawTest : public test::MujocoFixture {
 protected:
  void SetUp() override {
    test::MujocoFixture::SetUp();
    model_ = std::make_unique<kinefit::Model>(kinefit::Model::load(test::repoPath("mjcf/scene.xml"), "h36m17"));
    const mjModel* m = model_->mujoco();
    rest_.resize(1, m->nq);
    for (int i = 0; i < m->nq; ++i) rest_(0, i) = m->qpos0[i];
    options_.width = 160;
    options_.height = 120;
  }
  std::unique_ptr<kinefit::Model> model_;
  QposTrajectory rest_;
  RenderOptions options_;
};

TEST_F(FrameDrawTest, TheSameInputsGiveTheSamePixelsAndTheImageIsNotBlank) {
  const Image a = Renderer(*model_, rest_, nullptr, options_).draw(0);
  const Image b = Renderer(*model_, rest_, nullptr, options_).draw(0);
  ASSERT_EQ(a.width, 160);
  ASSERT_EQ(a.height, 120);
  ASSERT_EQ(a.rgb.size(), 160u * 120 * 3);
  EXPECT_EQ(a.rgb, b.rgb);
  // The sky at the top, the floor at the bottom: not one colour.
  EXPECT_NE(std::vector<unsigned char>(a.rgb.begin(), a.rgb.begin() + 3),
            std::vector<unsigned char>(a.rgb.end() - 3, a.rgb.end()));
}

TEST_F(FrameDrawTest, StandingAtRestPlantsTheFeetAndSinkingTurnsGeomsRed) {
  const Image standing = Renderer(*model_, rest_, nullptr, options_).draw(0);
  EXPECT_GT(countPixels(standing, false), 20) << "planted feet are green";
  EXPECT_EQ(countPixels(standing, true), 0) << "nothing penetrates at rest";
  QposTrajectory sunk = rest_;
  sunk(0, 2) -= 0.1;  // root 10 cm lower: the feet go into the floor
  const Image sinking = Renderer(*model_, sunk, nullptr, options_).draw(0);
  EXPECT_GT(countPixels(sinking, true), 20);
}

TEST_F(FrameDrawTest, KeypointsAndAModelWithoutFloorAreDrawn) {
  const kinefit::Model bare = kinefit::Model::load(test::repoPath("mjcf/humanoid.xml"), "h36m17");
  const Image without = Renderer(bare, rest_, nullptr, options_).draw(0);
  KeypointSequence keypoints;
  keypoints.frames = 1;
  keypoints.keypoints = static_cast<int>(bare.keypointNames().size() + bare.virtualKeypointNames().size());
  keypoints.xyz.assign(keypoints.keypoints * 3, 0.0);
  for (int k = 0; k < keypoints.keypoints; ++k) keypoints.xyz[3 * k + 2] = 0.3 + 0.08 * k;  // a column of points
  const Image with = Renderer(bare, rest_, &keypoints, options_).draw(0);
  EXPECT_NE(without.rgb, with.rgb);
  // The floor drawn for a model without one: the lowest row is not the sky.
  const size_t last = (static_cast<size_t>(without.height) - 1) * without.width * 3;
  EXPECT_FALSE(without.rgb[last] > 220 && without.rgb[last + 2] > 230);
}

TEST_F(FrameDrawTest, AMissingGlLibraryIsOneClearError) {
  const std::string message = errorOf([] { GlContext context(16, 16, "libkinefit-no-such-gl.so"); });
  EXPECT_TRUE(contains(message, "cannot load libkinefit-no-such-gl.so")) << message;
  EXPECT_TRUE(contains(message, "libosmesa6")) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos);
}

TEST_F(FrameDrawTest, BadSizesCamerasAndFramesAreRefused) {
  RenderOptions tiny = options_;
  tiny.width = 8;
  EXPECT_TRUE(contains(errorOf([&] { Renderer(*model_, rest_, nullptr, tiny); }), "16x16"));
  RenderOptions named = options_;
  named.camera.mode = RenderCamera::Mode::Named;
  named.camera.name = "nope";
  const std::string message = errorOf([&] { Renderer(*model_, rest_, nullptr, named); });
  EXPECT_TRUE(contains(message, "--camera 'nope'")) << message;
  EXPECT_TRUE(contains(message, "no <camera>")) << message;
  QposTrajectory wide(1, model_->nq() + 1);
  EXPECT_TRUE(contains(errorOf([&] { Renderer(*model_, wide, nullptr, options_); }), "nq = "));
  Renderer renderer(*model_, rest_, nullptr, options_);
  EXPECT_TRUE(contains(errorOf([&] { renderer.draw(1); }), "outside the 1 frames"));
}

}  // namespace
}  // namespace kinefit::internal
