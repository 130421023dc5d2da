// ffmpeg through a pipe (src/render/video_pipe.hpp): an MP4 that ffprobe reads with the frames
// sent, and clear errors for odd sizes and for an ffmpeg that is not on PATH.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "render/video_pipe.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

// Sets PATH for one test and puts it back.
struct ScopedPath {
  std::string saved;
  explicit ScopedPath(const std::string& path) : saved(std::getenv("PATH") ? std::getenv("PATH") : "") {
    setenv("PATH", path.c_str(), 1);
  }
  ~ScopedPath() { setenv("PATH", saved.c_str(), 1); }
};

TEST(VideoPipe, FramesSentBecomeAnMp4OfThatSizeAndLength) {
  const std::string path = test::makeTempDir() + "/clip.mp4";
  Image frame;
  frame.width = 64;
  frame.height = 48;
  frame.rgb.assign(64 * 48 * 3, 0);
  VideoPipe pipe(path, 64, 48, 30);
  for (int f = 0; f < 12; ++f) {
    for (size_t i = 0; i < frame.rgb.size(); ++i) frame.rgb[i] = static_cast<unsigned char>(i * 7 + f * 20);
    pipe.write(frame);
  }
  pipe.finish();
  ASSERT_TRUE(std::filesystem::exists(path));
  std::string output;
  ASSERT_EQ(test::runCommand("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                             "stream=codec_name,width,height,nb_read_frames -of csv=p=0 '" + path + "'",
                             &output),
            0);
  EXPECT_TRUE(contains(output, "h264,64,48,12")) << output;
}

TEST(VideoPipe, OddSizesAndAMissingFfmpegAreOneLineErrors) {
  const std::string dir = test::makeTempDir();
  EXPECT_TRUE(contains(errorOf([&] { VideoPipe pipe(dir + "/a.mp4", 63, 48, 30); }), "even width and height"));
  ScopedPath no_ffmpeg(dir);
  EXPECT_EQ(findOnPath("ffmpeg"), "");
  const std::string message = errorOf([&] { VideoPipe pipe(dir + "/a.mp4", 64, 48, 30); });
  EXPECT_TRUE(contains(message, "ffmpeg is not on PATH")) << message;
  EXPECT_FALSE(std::filesystem::exists(dir + "/a.mp4"));
}

TEST(VideoPipe, AnFfmpegThatFailsReportsItsOwnMessage) {
  // A folder that does not exist: ffmpeg cannot open its output and says so.
  const std::string path = test::makeTempDir() + "/missing/clip.mp4";
  Image frame;
  frame.width = 32;
  frame.height = 32;
  frame.rgb.assign(32 * 32 * 3, 128);
  const std::string message = errorOf([&] {
    VideoPipe pipe(path, 32, 32, 30);
    for (int f = 0; f < 200; ++f) pipe.write(frame);
    pipe.finish();
  });
  EXPECT_TRUE(contains(message, "render: ffmpeg")) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

}  // namespace
}  // namespace kinefit::internal
