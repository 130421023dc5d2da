// renderTrajectory (src/render/render_output.cpp): the output kind from its name, frame ranges,
// a folder of frames whose frame f equals the .png of frame f, and no partial file on failure.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "kinefit/render.hpp"
#include "render/render_output.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace fs = std::filesystem;
namespace {

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class RenderOutputTest : public test::MujocoFixture {
 protected:
  void SetUp() override {
    test::MujocoFixture::SetUp();
    model_ = std::make_unique<kinefit::Model>(kinefit::Model::load(test::repoPath("mjcf/scene.xml"), ""));
    const mjModel* m = model_->mujoco();
    qpos_.resize(4, m->nq);
    for (int f = 0; f < 4; ++f) {
      for (int i = 0; i < m->nq; ++i) qpos_(f, i) = m->qpos0[i];
      qpos_(f, 0) = 0.1 * f;  // walks along x
    }
    options_.width = 64;
    options_.height = 48;
    dir_ = test::makeTempDir();
  }
  std::unique_ptr<kinefit::Model> model_;
  QposTrajectory qpos_;
  RenderOptions options_;
  std::string dir_;
};

TEST_F(RenderOutputTest, KindsAndFrameSpans) {
  EXPECT_EQ(renderKind("a/b.MP4"), RenderKind::Video);
  EXPECT_EQ(renderKind("b.png"), RenderKind::Image);
  EXPECT_EQ(renderKind("frames"), RenderKind::Folder);
  FrameRange range;
  range.begin = -2;
  range.text = "-2:";
  EXPECT_EQ(frameSpan(range, 10), std::make_pair(8, 10));
  range.begin = 9;
  range.end = 12;
  range.text = "9:12";
  EXPECT_TRUE(contains(errorOf([&] { frameSpan(range, 10); }), "outside the 10 frames"));
}

TEST_F(RenderOutputTest, AFolderHoldsTheFramesAndEachEqualsThePngOfThatFrame) {
  RenderOutput folder;
  folder.out = dir_ + "/frames";
  folder.quiet = true;
  folder.frames.begin = 1;
  folder.frames.text = "1:";
  const RenderSummary summary = renderTrajectory(*model_, qpos_, nullptr, options_, folder);
  EXPECT_EQ(summary.frames, 3);
  EXPECT_FALSE(fs::exists(dir_ + "/frames/" + frameFileName(0)));
  ASSERT_TRUE(fs::exists(dir_ + "/frames/" + frameFileName(3)));
  RenderOutput png;
  png.out = dir_ + "/two.png";
  png.frame = 2;
  png.quiet = true;
  renderTrajectory(*model_, qpos_, nullptr, options_, png);
  EXPECT_EQ(readBytes(png.out), readBytes(dir_ + "/frames/" + frameFileName(2)));
  EXPECT_NE(readBytes(png.out), readBytes(dir_ + "/frames/" + frameFileName(1)));
  // Rendering again replaces an earlier render's folder; a folder holding anything else is kept.
  renderTrajectory(*model_, qpos_, nullptr, options_, folder);
  std::ofstream(dir_ + "/frames/notes.txt") << "mine";
  EXPECT_TRUE(contains(errorOf([&] { renderTrajectory(*model_, qpos_, nullptr, options_, folder); }),
                       "not replacing it"));
  EXPECT_TRUE(fs::exists(dir_ + "/frames/notes.txt"));
}

TEST_F(RenderOutputTest, AnMp4IsWrittenAndNothingIsLeftWhenItFails) {
  RenderOutput video;
  video.out = dir_ + "/walk.mp4";
  video.quiet = true;
  const RenderSummary summary = renderTrajectory(*model_, qpos_, nullptr, options_, video);
  EXPECT_EQ(summary.frames, 4);
  EXPECT_GT(fs::file_size(video.out), 100u);
  RenderOptions odd = options_;
  odd.width = 65;
  video.out = dir_ + "/odd.mp4";
  EXPECT_TRUE(contains(errorOf([&] { renderTrajectory(*model_, qpos_, nullptr, odd, video); }), "even width"));
  video.out = dir_ + "/missing/walk.mp4";
  EXPECT_TRUE(contains(errorOf([&] { renderTrajectory(*model_, qpos_, nullptr, options_, video); }), "does not exist"));
  RenderOutput png;
  png.out = dir_ + "/late.png";
  png.frame = 4;
  EXPECT_TRUE(contains(errorOf([&] { renderTrajectory(*model_, qpos_, nullptr, options_, png); }), "--frame 4"));
  // Only the two good outputs: no temporary file or folder left behind.
  int entries = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) entries += entry.path().filename() != "missing";
  EXPECT_EQ(entries, 1);
}

TEST_F(RenderOutputTest, AnUnwritableFolderIsRefusedBeforeDrawing) {
  if (geteuid() == 0) {
    // root writes anywhere; a file in place of the folder is refused instead.
    std::ofstream(dir_ + "/file") << "x";
    RenderOutput output;
    output.out = dir_ + "/file/out.png";
    EXPECT_TRUE(contains(errorOf([&] { renderTrajectory(*model_, qpos_, nullptr, options_, output); }),
                         "does not exist"));
    return;
  }
  fs::create_directory(dir_ + "/locked");
  fs::permissions(dir_ + "/locked", fs::perms::owner_read | fs::perms::owner_exec);
  RenderOutput output;
  output.out = dir_ + "/locked/out.png";
  EXPECT_TRUE(contains(errorOf([&] { renderTrajectory(*model_, qpos_, nullptr, options_, output); }), "not writable"));
}

}  // namespace
}  // namespace kinefit::internal
