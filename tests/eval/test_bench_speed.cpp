// The speed suite: its child case (fits a batch, same bytes on any thread count), and a tiny
// whole run through the real executable with every table in its Markdown.
#include <filesystem>
#include <fstream>
#include <sstream>

#include "eval/bench_speed.hpp"
#include "model/model.hpp"
#include "util/npy.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {
namespace fs = std::filesystem;

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

TEST(BenchSpeed, CaseTextRoundTripsAndRejectsUnknownKeys) {
  SpeedCase c;
  c.model = "mjcf/humanoid.xml";
  c.layout = "h36m17";
  c.algorithm = "sequence";
  c.sequences = 3;
  c.frames = 77;
  c.threads = 2;
  c.seed = 9;
  c.qpos_out = "/tmp/x.bin";
  c.input = "/data/swing.npy";
  c.up = "-y";
  const SpeedCase back = parseSpeedCase(formatSpeedCase(c));
  EXPECT_EQ(formatSpeedCase(back), formatSpeedCase(c));
  EXPECT_EQ(back.input, "/data/swing.npy");
  EXPECT_EQ(back.up, "-y");
  EXPECT_EQ(back.frames, 77);
  EXPECT_EQ(back.threads, 2);
  EXPECT_TRUE(contains(errorOf([] { parseSpeedCase("model=a;colour=red"); }), "unknown speed case key 'colour'"));
  EXPECT_TRUE(contains(errorOf([] { parseSpeedCase("frames=many"); }), "frames=many is not a number"));
}

class BenchSpeedTest : public test::MujocoFixture {};

TEST(BenchSpeed, PlusContactsNamesTheContactStageAfterAnAlgorithm) {
  SequenceFitOptions options;
  EXPECT_TRUE(parseSpeedAlgorithm("sequence+contacts", &options));
  EXPECT_EQ(options.algorithm, Algorithm::FastSequence);
  EXPECT_FALSE(parseSpeedAlgorithm("2_3", &options));
  EXPECT_EQ(options.patch_frames, 3);
  EXPECT_TRUE(contains(errorOf([&] { parseSpeedAlgorithm("bogus+contacts", &options); }), "bogus"));
  EXPECT_TRUE(contains(errorOf([&] { parseSpeedAlgorithm("+contacts", &options); }), "+contacts"));
}

TEST_F(BenchSpeedTest, CaseFitsTheSameBytesOnOneAndTwoThreads) {
  const std::string dir = test::makeTempDir();
  const size_t nq = loadMjcf(test::repoPath("mjcf/humanoid.xml"))->nq;
  for (const std::string algorithm : {"frame", "sequence", "1b", "frame+contacts"}) {
    SpeedCase c;
    c.model = test::repoPath("mjcf/humanoid.xml");
    c.layout = "h36m17";
    c.algorithm = algorithm;
    c.sequences = 3;
    c.frames = algorithm == "1b" ? 8 : 40;
    std::string lines[2];
    for (int threads : {1, 2}) {
      c.threads = threads;
      c.qpos_out = dir + "/" + algorithm + std::to_string(threads) + ".bin";
      std::ostringstream out;
      EXPECT_EQ(runSpeedCase(c, out), 0);
      lines[threads - 1] = out.str();
    }
    EXPECT_TRUE(contains(lines[1], "frames=" + std::to_string(3 * c.frames) + " ")) << lines[1];
    const std::string one = readBytes(dir + "/" + algorithm + "1.bin"), two = readBytes(dir + "/" + algorithm + "2.bin");
    EXPECT_EQ(one.size(), 3u * c.frames * nq * sizeof(double));
    EXPECT_TRUE(one == two) << algorithm << ": 2 threads changed the fitted qpos";
  }
}

TEST_F(BenchSpeedTest, TinyRunFillsEveryTable) {
  BenchCommand command;
  command.suite = "speed";
  command.algorithms = {"frame"};
  command.algorithms_given = true;
  command.threads = 2;
  command.repeats = 2;
  command.long_frames = 40;
  command.validate_frames = 20;
  command.batch_scale = 0.02;
  command.file_frames = {300, 2400, 1200};  // the largest is chunked: --file-chunk-frames 1000
  command.file_chunk_frames = 1000;
  command.quiet = true;
  command.real_keypoints = test::repoPath("no_such_keypoints.npy");
  std::ostringstream err;
  const SpeedResult result = runSpeedBench(command, test::cliPath(), err);
  EXPECT_TRUE(result.real_short.seconds.empty());
  EXPECT_TRUE(contains(result.real_skipped, "no_such_keypoints.npy is absent")) << result.real_skipped;
  ASSERT_EQ(result.rows.size(), 4u);  // 2 models x 1 mode x (1 thread, 2 threads)
  for (const SpeedRow& row : result.rows) {
    EXPECT_GT(row.fps, 0);
    EXPECT_GT(row.peak_rss_kb, 1000);
    EXPECT_TRUE(row.identical) << row.model_name << " " << row.threads;
  }
  EXPECT_EQ(result.rows[1].threads, 2);
  EXPECT_EQ(result.short_run.frames, 4);
  EXPECT_EQ(result.long_run.frames, 40);
  // Short and long runs alternate, a long one per repeat, a short one on either side of each.
  EXPECT_EQ(result.short_run.seconds.size(), 3u);
  ASSERT_EQ(result.long_run.seconds.size(), 2u);
  ASSERT_EQ(result.length_ratios.size(), 2u);
  const std::vector<double>& s = result.short_run.seconds;
  EXPECT_NEAR(result.length_ratios[0], result.long_run.seconds[0] / (0.5 * (s[0] + s[1])), 1e-12);
  EXPECT_NEAR(result.length_ratios[1], result.long_run.seconds[1] / (0.5 * (s[1] + s[2])), 1e-12);
  EXPECT_NEAR(result.length_ratio, 0.5 * (result.length_ratios[0] + result.length_ratios[1]), 1e-12);
  // Two one-thread processes at once per model and mode, each repeat, timed. How their rate
  // compares with one alone's is the benchmark's to report: under a loaded test run (ctest -j2)
  // any bound on it is noise.
  ASSERT_EQ(result.processes.size(), 2u);
  for (size_t i = 0; i < result.processes.size(); ++i) {
    EXPECT_EQ(result.processes[i].seconds.size(), 2u);
    EXPECT_GT(result.processes[i].fps, 0);
    EXPECT_GT(result.processes[i].peak_rss_kb, 1000);
  }
  ASSERT_EQ(result.validate.size(), 2u);
  EXPECT_EQ(result.validate[0].model_path, "mjcf/scene.xml");
  // The long-file rows, in the order given: the smallest alone (2 repeats), the largest (2400, in
  // 3 chunks) bracketed by the second (1200, 2 chunks): 1200, 2400, 1200, 2400, 1200.
  ASSERT_EQ(result.files.size(), 3u);
  EXPECT_EQ(result.files[0].seconds.size(), 2u);
  EXPECT_EQ(result.files[1].seconds.size(), 2u);
  EXPECT_EQ(result.files[2].seconds.size(), 3u);
  EXPECT_EQ(result.files[0].chunks, 1);
  EXPECT_EQ(result.files[1].chunks, 3);
  EXPECT_EQ(result.files[2].chunks, 2);
  ASSERT_EQ(result.file_ratios.size(), 2u);
  for (const FileRow& row : result.files) {
    EXPECT_GT(row.peak_rss_kb, 1000);
    EXPECT_GT(row.fit_json_bytes, 1000);
  }
  const std::string md = speedBenchMarkdown(command, result);
  for (const char* part : {"## Frames per second per mode", "## Threads: 2 threads vs 1", "## Length: sequence mode, 4 vs 40",
                           "## kinefit validate on 20 frames", "wall clock", "runs alternate short, long, ..., short (2 long, 3 short",
                           "machine ceiling (2 processes / 1)", "cores (std::thread::hardware_concurrency)",
                           "| kinefit_humanoid | frame | 16 x 20 |", "| kinepose_imvip22 | frame |",
                           "## Real keypoints against synthetic", "Not run: ",
                           "## Long file: `kinefit fit FILE` with checks, 2400 frames and fewer", "| 2400 | 3 |",
                           "| **ratio** 2400 / 1200 |"}) {
    EXPECT_TRUE(contains(md, part)) << part << "\n" << md;
  }
  EXPECT_EQ(err.str(), "");
}

// The real-keypoint rows on the MotionBERT swing, cut short: the file as read, then tiled.
TEST_F(BenchSpeedTest, RealKeypointsRunAsReadAndTiled) {
  KINEFIT_REQUIRE_SHARED("data/motionbert_baseball_277f_h36m17.npy");
  BenchCommand command;
  command.suite = "speed";
  command.algorithms = {"frame"};
  command.algorithms_given = true;
  command.threads = 1;
  command.repeats = 1;
  command.long_frames = 20;
  command.validate_frames = 10;
  command.batch_scale = 0.01;
  command.quiet = true;
  command.real_keypoints = test::sharedPath("data/motionbert_baseball_277f_h36m17.npy");
  command.file_frames.clear();  // no long-file rows
  command.real_frames = 300;
  std::ostringstream err;
  const SpeedResult result = runSpeedBench(command, test::cliPath(), err);
  EXPECT_EQ(result.real_skipped, "");
  EXPECT_EQ(result.real_short.frames, 277);
  EXPECT_EQ(result.real_long.frames, 300);
  EXPECT_EQ(result.real_short.seconds.size(), 2u);
  EXPECT_EQ(result.real_long.seconds.size(), 1u);
  EXPECT_GT(result.real_long.fps, 0);
  EXPECT_TRUE(contains(speedBenchMarkdown(command, result), "| real (motionbert_baseball_277f_h36m17.npy) | 277, "));
}

TEST(BenchSpeed, PalindromeTilingPlaysForwardsThenBackwards) {
  KeypointSequence three;
  three.frames = 3;
  three.keypoints = 1;
  three.source = "three.npy";
  three.xyz = {0, 0, 0, 1, 1, 1, 2, 2, 2};
  const KeypointSequence tiled = palindromeTiling(three, 8);
  ASSERT_EQ(tiled.frames, 8);
  std::vector<double> xs;
  for (int f = 0; f < tiled.frames; ++f) xs.push_back(tiled.point(f, 0).x());
  EXPECT_EQ(xs, (std::vector<double>{0, 1, 2, 2, 1, 0, 0, 1}));
  EXPECT_TRUE(tiled.confidence.empty());
  KeypointSequence none = three;
  none.frames = 0;
  none.xyz.clear();
  EXPECT_TRUE(contains(errorOf([&] { palindromeTiling(none, 4); }), "three.npy has no frame to tile"));
}

TEST(BenchSpeed, MarginalFpsLeavesTheFixedCostsOut) {
  SpeedRow a, b;
  a.sequences = b.sequences = 1;
  a.frames = 100, a.median_seconds = 1.5;  // 1 s of start-up, 100 frames at 200/s
  b.frames = 1100, b.median_seconds = 6.5;
  EXPECT_DOUBLE_EQ(marginalFps(a, b), 200.0);
  b.median_seconds = 1.0;  // the long run no slower: no rate
  EXPECT_EQ(marginalFps(a, b), 0.0);
}

TEST(BenchSpeed, PairedSpeedupComparesRunsOfTheSameTurn) {
  // The machine is slow in the second turn for both rows: paired, the turns say 2x, 2x and 1.5x
  // (median 2x); the ratio of the medians (3 s against 2 s) would say 1.5x.
  SpeedRow one, two;
  one.seconds = {2, 4, 3};
  two.seconds = {1, 2, 2};
  EXPECT_DOUBLE_EQ(pairedSpeedup(one, two), 2);
  EXPECT_EQ(pairedSpeedup(one, SpeedRow()), 0);
}

TEST(BenchSpeed, TiledKeypointsRunForwardsThenBackwards) {
  KeypointSequence base;
  base.frames = 3;
  base.keypoints = 2;
  for (int f = 0; f < 3; ++f) {
    for (int k = 0; k < 2; ++k) base.xyz.insert(base.xyz.end(), {10.0 * f + k, 0.5, -1.0});
  }
  const std::string path = test::makeTempDir() + "/tiled.npy";
  writeTiledKeypoints(path, base, 1, 8);  // the first keypoint only
  const NpyArray array = readNpy(path);
  ASSERT_EQ(array.shape, (std::vector<size_t>{8, 1, 3}));
  std::vector<double> first;
  for (size_t f = 0; f < 8; ++f) first.push_back(array.data[3 * f]);
  EXPECT_EQ(first, (std::vector<double>{0, 10, 20, 20, 10, 0, 0, 10}));
}

TEST(BenchSpeed, BracketedRatiosCancelADrift) {
  // The machine slows down during the second long run and stays slow: short runs 1, 1 and 4 s
  // around long ones of 10 and 25 s. Against its neighbours each long run is 10x and 10x; the
  // ratio of the medians (17.5 s against 1 s) would say 17.5x.
  const std::vector<double> ratios = bracketedRatios({1, 1, 4}, {10, 25});
  ASSERT_EQ(ratios.size(), 2u);
  EXPECT_DOUBLE_EQ(ratios[0], 10);
  EXPECT_DOUBLE_EQ(ratios[1], 10);
  EXPECT_THROW(bracketedRatios({1, 2}, {15, 25}), Error);
}

}  // namespace
}  // namespace kinefit::internal
