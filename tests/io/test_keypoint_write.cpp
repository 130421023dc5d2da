// Writing keypoint sequences (src/keypoint_write.hpp) and reading them back with readKeypoints
// (src/keypoint_io.hpp) in every format.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "kinefit/error.hpp"
#include "io/keypoint_io.hpp"
#include "kinefit/keypoints.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {
namespace fs = std::filesystem;

const std::vector<std::string> kNames = {"pelvis", "knee_r", "wrist_l"};
constexpr int kMissingFrame = 1;
constexpr int kMissingKeypoint = 2;

// 3 frames x 3 keypoints with values that need all 17 significant digits, and one missing keypoint.
KeypointSequence sampleSequence() {
  KeypointSequence s;
  s.frames = 3;
  s.keypoints = static_cast<int>(kNames.size());
  s.xyz.resize(static_cast<size_t>(s.frames) * s.keypoints * 3);
  for (size_t i = 0; i < s.xyz.size(); ++i) {
    s.xyz[i] = (i % 2 ? -1.0 : 1.0) * (static_cast<double>(i) + 1.0 / 3.0) * std::pow(10.0, static_cast<int>(i % 5) - 2);
  }
  s.xyz[5] = 1e-300;
  s.xyz[6] = 0.1 + 0.2;
  s.point(kMissingFrame, kMissingKeypoint).setConstant(std::numeric_limits<double>::quiet_NaN());
  return s;
}

KeypointReadOptions readOptions() {
  KeypointReadOptions options;
  options.keypoints = static_cast<int>(kNames.size());
  options.names = kNames;
  return options;
}

std::string readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void expectSameSequence(const KeypointSequence& written, const KeypointSequence& read, const std::string& path) {
  ASSERT_EQ(read.frames, written.frames) << path;
  ASSERT_EQ(read.keypoints, written.keypoints) << path;
  ASSERT_EQ(read.xyz.size(), written.xyz.size()) << path;
  for (int f = 0; f < written.frames; ++f) {
    for (int k = 0; k < written.keypoints; ++k) {
      const bool missing = f == kMissingFrame && k == kMissingKeypoint;
      EXPECT_EQ(read.present(f, k), !missing) << path << " frame " << f << " keypoint " << k;
      if (missing) continue;
      for (int c = 0; c < 3; ++c) {
        const double expected = written.point(f, k)[c];
        EXPECT_NEAR(read.point(f, k)[c], expected, 1e-12 * std::max(1.0, std::abs(expected)))
            << path << " frame " << f << " keypoint " << k << " axis " << c;
      }
    }
  }
  if (!read.confidence.empty()) {
    for (int f = 0; f < read.frames; ++f)
      for (int k = 0; k < read.keypoints; ++k)
        if (!(f == kMissingFrame && k == kMissingKeypoint)) {
          EXPECT_EQ(read.confidence[static_cast<size_t>(f) * read.keypoints + k], 1.0) << path;
        }
  }
}

class KeypointWriteRoundTrip : public ::testing::TestWithParam<std::string> {};

TEST_P(KeypointWriteRoundTrip, ReadingBackGivesTheSameValuesAndTheMissingKeypoint) {
  const std::string dir = test::makeTempDir();
  const std::string path = dir + "/keypoints" + GetParam();
  const KeypointSequence written = sampleSequence();
  writeKeypoints(path, written, kNames);
  ASSERT_TRUE(fs::is_regular_file(path));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1) << "no temporary file left";
  const KeypointSequence read = readKeypoints(path, readOptions());
  expectSameSequence(written, read, path);
}

INSTANTIATE_TEST_SUITE_P(Formats, KeypointWriteRoundTrip, ::testing::Values(".csv", ".npy", ".txt"),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param.substr(1); });

// readKeypoints picks the format from the lower-cased extension, so the writer must too, or
// "K.CSV" would be written in the text layout and then read as CSV.
INSTANTIATE_TEST_SUITE_P(UppercaseExtensions, KeypointWriteRoundTrip, ::testing::Values(".CSV", ".NPY"),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param.substr(1); });

TEST(KeypointWriteTest, ASequenceWhoseDataDoesNotMatchItsShapeIsAnErrorInEveryFormat) {
  // Every format must refuse data that does not match frames x keypoints x 3, instead of
  // writing part of it (or reading past the end of a shorter array, which this test avoids).
  KeypointSequence inconsistent = sampleSequence();
  inconsistent.xyz.resize(inconsistent.xyz.size() + 3, 0.5);
  const std::string dir = test::makeTempDir();
  for (const char* extension : {".npy", ".csv", ".txt"}) {
    const std::string path = dir + "/bad" + extension;
    EXPECT_THROW(writeKeypoints(path, inconsistent, kNames), Error) << extension;
    EXPECT_FALSE(fs::exists(path)) << extension;
  }
}

TEST(KeypointWriteTest, CsvHasOneHeaderColumnPerCoordinateAndOneRowPerFrame) {
  const std::string path = test::makeTempDir() + "/k.csv";
  writeKeypoints(path, sampleSequence(), kNames);
  const std::string text = readAll(path);
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "pelvis_x,pelvis_y,pelvis_z,knee_r_x,knee_r_y,knee_r_z,wrist_l_x,wrist_l_y,wrist_l_z");
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 4);
  EXPECT_NE(text.find("nan,nan,nan\n"), std::string::npos) << text;
}

TEST(KeypointWriteTest, TextHasOneRowPerKeypointPerFrame) {
  const std::string path = test::makeTempDir() + "/k.txt";
  writeKeypoints(path, sampleSequence(), kNames);
  const std::string text = readAll(path);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 9);
  EXPECT_NE(text.find("nan nan nan\n"), std::string::npos) << text;
}

TEST(KeypointWriteTest, CsvWithoutOneNamePerKeypointIsAnError) {
  const std::string dir = test::makeTempDir();
  const std::string path = dir + "/k.csv";
  EXPECT_THROW(writeKeypoints(path, sampleSequence(), {"pelvis", "knee_r"}), Error);
  EXPECT_FALSE(fs::exists(path));
}

}  // namespace
}  // namespace kinefit::internal
