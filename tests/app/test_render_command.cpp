// `kinefit render` and `kinefit report` end to end through the executable: what they write and
// one `kinefit: error:` line with exit status 2 and no file for bad input.
#include <gtest/gtest.h>

#include <filesystem>

#include "test_support.hpp"

namespace kinefit::internal {
namespace fs = std::filesystem;
namespace {

class RenderCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::makeTempDir();
    std::string output;
    ASSERT_EQ(test::runCommand(test::cliPath() + " synth --quiet --frames 8 --out " + dir_ + "/synth", &output), 0)
        << output;
    ASSERT_EQ(test::runCommand(test::cliPath() + " fit --quiet " + dir_ + "/synth/keypoints.csv --out " + dir_ +
                                   "/fit --model " + test::repoPath("mjcf/scene.xml"),
                               &output),
              0)
        << output;
  }
  int run(const std::string& args, std::string* output) { return test::runCommand(test::cliPath() + " " + args, output); }
  std::string dir_;
};

TEST_F(RenderCommandTest, RendersAVideoAPngAndAReport) {
  std::string output;
  const std::string common = " --model " + test::repoPath("mjcf/scene.xml") + " --qpos " + dir_ + "/fit/qpos.csv" +
                             " --keypoints " + dir_ + "/synth/keypoints.csv --size 96x72 --quiet";
  ASSERT_EQ(run("render" + common + " --out " + dir_ + "/v.mp4", &output), 0) << output;
  EXPECT_TRUE(contains(output, "rendered 8 frame(s) at 96x72")) << output;
  ASSERT_EQ(run("render" + common + " --frame -1 --out " + dir_ + "/last.png", &output), 0) << output;
  EXPECT_TRUE(fs::exists(dir_ + "/last.png"));
  ASSERT_EQ(run("report --quiet " + dir_ + "/fit", &output), 0) << output;
  EXPECT_TRUE(contains(output, "wrote " + dir_ + "/fit/report.html")) << output;
}

TEST_F(RenderCommandTest, BadInputIsOneErrorLineWithStatus2AndNoFile) {
  std::string output;
  // The qpos of the scene against a model with another nq (the paper's chain).
  const std::string mismatch = "render --model " + test::repoPath("mjcf/kinepose_imvip22.xml") + " --qpos " + dir_ +
                               "/fit/qpos.npy --out " + dir_ + "/x.mp4";
  EXPECT_EQ(run(mismatch, &output), 2);
  EXPECT_EQ(output.rfind("kinefit: error: ", 0), 0u) << output;
  EXPECT_EQ(std::count(output.begin(), output.end(), '\n'), 1) << output;
  EXPECT_FALSE(fs::exists(dir_ + "/x.mp4"));

  const std::string good = "render --model " + test::repoPath("mjcf/scene.xml") + " --qpos " + dir_ + "/fit/qpos.npy";
  EXPECT_EQ(run(good + " --out " + dir_ + "/no/such/folder/x.mp4", &output), 2);
  EXPECT_TRUE(contains(output, "does not exist")) << output;
  EXPECT_EQ(run(good + " --size 64 --out " + dir_ + "/x.png", &output), 2);
  EXPECT_TRUE(contains(output, "--size takes WIDTHxHEIGHT")) << output;
  // No ffmpeg on PATH: the executable is found by its full path, ffmpeg is not.
  EXPECT_EQ(test::runCommand("env PATH=" + dir_ + " " + test::cliPath() + " " + good + " --out " + dir_ + "/x.mp4",
                             &output),
            2);
  EXPECT_TRUE(contains(output, "kinefit: error: render: ffmpeg is not on PATH")) << output;
  EXPECT_FALSE(fs::exists(dir_ + "/x.mp4"));
  EXPECT_EQ(run("report " + dir_ + "/synth", &output), 2);
  EXPECT_TRUE(contains(output, "has no fit.json")) << output;
  for (const auto& entry : fs::directory_iterator(dir_)) {
    EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << entry.path();
  }
}

}  // namespace
}  // namespace kinefit::internal
