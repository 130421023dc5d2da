// kinefit bench --protocol kinepose: the numbers it computes, the Markdown it prints (the paper's
// tables with the paper's figures alongside) and its errors. One reduced run (one sequence pair
// per speed, algorithm 1b) is shared by the tests that only read it.
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "eval/bench.hpp"
#include "eval/bench_text.hpp"
#include "kinefit/error.hpp"
#include "model/layout.hpp"
#include "eval/metrics.hpp"
#include "eval/protocol.hpp"
#include "solve/sequence_fit.hpp"
#include "options/algorithm_options.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {
namespace fs = std::filesystem;

BenchCommand reducedCommand(const std::vector<std::string>& algorithms) {
  BenchCommand command;
  command.model = test::repoPath("mjcf/kinepose_imvip22.xml");
  command.algorithms = algorithms;
  command.sequences_per_speed = 1;
  command.quiet = true;
  return command;
}

int countMatches(const std::string& text, const std::regex& pattern) {
  return static_cast<int>(std::distance(std::sregex_iterator(text.begin(), text.end(), pattern), std::sregex_iterator()));
}

class BenchTest : public test::MujocoFixture {
 protected:
  static void SetUpTestSuite() {
    model_ = test::loadH36m17Model("mjcf/kinepose_imvip22.xml");
    std::ostringstream log;
    result_ = new BenchResult(runProtocolBench(*model_, reducedCommand({"1b"}), log));
    markdown_ = new std::string(protocolBenchMarkdown(*result_));
  }
  static void TearDownTestSuite() {
    delete result_;
    delete markdown_;
    result_ = nullptr;
    markdown_ = nullptr;
    model_.reset();
  }
  static std::shared_ptr<const Model> model_;
  static BenchResult* result_;
  static std::string* markdown_;
};
std::shared_ptr<const Model> BenchTest::model_;
BenchResult* BenchTest::result_ = nullptr;
std::string* BenchTest::markdown_ = nullptr;

TEST(BenchPaper, FiguresAreSpecsTable) {
  ASSERT_NE(paperFigures("2_5"), nullptr);
  EXPECT_EQ(paperFigures("2_5")->e_all, "0.0653");
  EXPECT_DOUBLE_EQ(paperFigures("2_5")->fps_value, 0.014);
  EXPECT_EQ(paperFigures("1a")->e_extbent, "0.120");
  EXPECT_EQ(paperFigures("2_3")->e_bent, "0.0539");
  EXPECT_EQ(paperFigures("2_7"), nullptr);
  EXPECT_DOUBLE_EQ(paperLambda('a'), 0.7);
  EXPECT_DOUBLE_EQ(paperLambda('b'), 0.5);
  EXPECT_DOUBLE_EQ(paperLambda('c'), 0.3);
  EXPECT_THROW(paperLambda('d'), Error);
  BenchCommand command;
  EXPECT_DOUBLE_EQ(benchLambda(command, 'a'), 0.7);
  EXPECT_DOUBLE_EQ(benchLambda(command, 'c'), 0.3);
  command.lambda = 0;
  EXPECT_DOUBLE_EQ(benchLambda(command, 'a'), 0);
  command.lambda = 0.05;
  EXPECT_DOUBLE_EQ(benchLambda(command, 'b'), 0.05);
}

TEST_F(BenchTest, ScoresThePapersFourteenJointsAndTheEightLimbJoints) {
  EXPECT_EQ(result_->bodies, rotatingBodies(*model_));
  EXPECT_EQ(result_->bodies.size(), 14u);
  const std::vector<std::string> limbs = {"HipR", "KneeR", "HipL", "KneeL", "ShoulderL", "ElbowL", "ShoulderR", "ElbowR"};
  EXPECT_EQ(result_->limb_body_names, limbs);
  const std::vector<std::string> legs = {"HipR", "KneeR", "HipL", "KneeL"};
  EXPECT_EQ(result_->lower_limb_body_names, legs);
}

TEST_F(BenchTest, FitsEverySequenceOnceAndTimesEachSpeed) {
  ASSERT_EQ(result_->algorithms.size(), 1u);
  const AlgorithmBench& b = result_->algorithms[0];
  EXPECT_EQ(b.algorithm, "1b");
  ASSERT_EQ(b.sequences.size(), 12u);  // 3 speeds x (bent + extbent), then 2 cases x 3 speeds
  for (int s = 0; s < 3; ++s) {
    EXPECT_EQ(b.frames_speed[s], 60);
    EXPECT_GT(b.seconds_speed[s], 0);
    EXPECT_NEAR(b.fps_speed[s], b.frames_speed[s] / b.seconds_speed[s], 1e-9);
  }
  const double seconds = b.seconds_speed[0] + b.seconds_speed[1] + b.seconds_speed[2];
  EXPECT_NEAR(b.fps_all, 180 / seconds, 1e-9);
  EXPECT_GT(b.boundary_seconds, 0);
  for (const BenchSequence& row : b.sequences) EXPECT_EQ(row.lambda, 0) << row.name;  // not a 2_M run
}

TEST_F(BenchTest, PooledMeansAgreeWithEachOther) {
  const AlgorithmBench& b = result_->algorithms[0];
  // Every main sequence has 30 frames: the overall mean is the mean of the halves and of the speeds.
  EXPECT_NEAR(b.e_all, 0.5 * (b.e_bent + b.e_extbent), 1e-12);
  EXPECT_NEAR(b.e_all, (b.e_speed[0] + b.e_speed[1] + b.e_speed[2]) / 3, 1e-12);
  // 12 of 30 frames extended: the extended & bent mean splits into its extended and bent frames.
  EXPECT_NEAR(b.e_extbent, (12 * b.e_extended_frames + 18 * b.e_bent_frames) / 30, 1e-12);
  double extbent = 0, bent = 0;
  for (size_t j = 0; j < result_->bodies.size(); ++j) {
    extbent += b.joint_extbent[j];
    bent += b.joint_bent[j];
  }
  EXPECT_NEAR(extbent / result_->bodies.size(), b.e_extbent, 1e-12);
  EXPECT_NEAR(bent / result_->bodies.size(), b.e_bent, 1e-12);
}

TEST_F(BenchTest, SequenceScoreMatchesMetricsMpjasOfARefit) {
  ProtocolOptions options;
  options.seed = 1;
  options.sequences_per_speed = 1;
  const std::vector<ProtocolSequence> sequences = kineposeProtocol(*model_, options);
  const ProtocolSequence& sequence = sequences[1];  // a_extbent_1
  ASSERT_EQ(sequence.name, "a_extbent_1");
  SequenceFitOptions fit_options = algorithmOptions("1b");
  fit_options.quiet = true;
  std::ostringstream log;
  const SequenceFit fit = fitSequence(*model_, sequence.motion.keypoints, fit_options, log);
  const double expected = mpjas(*model_, fit.qpos, sequence.motion.qpos, rotatingBodies(*model_));
  EXPECT_EQ(result_->algorithms[0].sequences[1].name, "a_extbent_1");
  EXPECT_NEAR(result_->algorithms[0].sequences[1].mpjas, expected, 1e-9);
}

TEST_F(BenchTest, OneBIsAccurateOnBentLimbsAndWorseWhileExtended) {
  const AlgorithmBench& b = result_->algorithms[0];
  // Measured 0.0057 rad (seed 1, one pair per speed); the paper's 1b: 0.0605.
  EXPECT_LT(b.e_bent, 0.02);
  EXPECT_GT(b.e_extended_frames, b.e_bent_frames);
  EXPECT_LT(b.e_all, paperFigures("1b")->e_all_value);
}

TEST_F(BenchTest, BoundaryCasesHaveFifteenFramesMarkedExtendedOrBent) {
  const std::vector<char> case1 = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1};
  const std::vector<char> case2 = {1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  EXPECT_EQ(result_->boundary_extended[0], case1);
  EXPECT_EQ(result_->boundary_extended[1], case2);
  const AlgorithmBench& b = result_->algorithms[0];
  for (int c = 0; c < 2; ++c) {
    ASSERT_EQ(b.boundary_frame[c].size(), 15u);
    for (double e : b.boundary_frame[c]) EXPECT_TRUE(e >= 0 && e < M_PI);
    EXPECT_NEAR(b.boundary_ratio[c], b.boundary_extended[c] / b.boundary_bent[c], 1e-12);
  }
  // Case 2 opens extended: a fit that only looks backwards cannot know the twist there.
  EXPECT_GT(b.boundary_extended[1], b.boundary_bent[1]);
  // So do the main sequences with extended phases, and 1b fails them the same way.
  EXPECT_GT(b.opening_extended, 3 * b.opening_bent);
  EXPECT_NEAR(b.opening_ratio, b.opening_extended / b.opening_bent, 1e-12);
  EXPECT_NE(markdown_->find("## Extended frames that open a sequence"), std::string::npos);
  EXPECT_NE(markdown_->find("| **opening extended frames** | " + fixedText(b.opening_extended, 4) + " |"), std::string::npos);
}

TEST_F(BenchTest, MarkdownHasThePapersNumbersNextToOurs) {
  const std::string& md = *markdown_;
  for (const char* figure : {"0.0693", "0.092", "0.0605", "0.0780"}) {
    EXPECT_NE(md.find(figure), std::string::npos) << figure;
  }
  EXPECT_NE(md.find("frames/s: single thread on this machine"), std::string::npos);
  EXPECT_NE(md.find("--algorithms 1b --seed 1 --sequences-per-speed 1"), std::string::npos);
  EXPECT_NE(md.find("## Table 1"), std::string::npos);
  EXPECT_NE(md.find("## Table 2"), std::string::npos);
  // One row per algorithm in Tables 1 and 2, and in no other table.
  EXPECT_EQ(countMatches(md, std::regex("\n\\| 1b \\|")), 2);
  // Our fps, the paper's, and their ratio side by side.
  EXPECT_EQ(countMatches(md, std::regex("\\| [0-9.]+ \\| 0\\.092 \\| [0-9.]+x \\|\n")), 1) << md;
}

TEST_F(BenchTest, MarkdownHasFourteenJointRowsPerHalfAndFifteenFramesPerCase) {
  const std::string& md = *markdown_;
  for (const std::string& body : result_->body_names) {
    EXPECT_EQ(countMatches(md, std::regex("\n\\| " + body + " \\| [0-9.]+ \\|\n")), 2) << body;
  }
  EXPECT_EQ(countMatches(md, std::regex("\n\\| [0-9]+ \\| [Eb] \\| [0-9.]+ \\|")), 30);
  // Case 2's first three frames are extended, frame 4 bent.
  const size_t case2 = md.find("## Boundary case 2");
  ASSERT_NE(case2, std::string::npos);
  const std::string tail = md.substr(case2);
  EXPECT_NE(tail.find("\n| 3 | E |"), std::string::npos);
  EXPECT_NE(tail.find("\n| 4 | b |"), std::string::npos);
  EXPECT_NE(md.find("| **ratio extended / bent** | E/b |"), std::string::npos);
  EXPECT_NE(md.find("| a_extbent_1 | 30 |"), std::string::npos);
  EXPECT_NE(md.find("| boundary2_c | 15 |"), std::string::npos);
}

TEST_F(BenchTest, RunBenchPrintsAndWritesTheSameMarkdownAndReportsProgress) {
  BenchCommand command = reducedCommand({"1b"});
  command.quiet = false;
  command.out = (fs::path(test::makeTempDir()) / "bench.md").string();
  std::ostringstream out, err;
  EXPECT_EQ(runBench(command, out, err), 0);
  std::ifstream file(command.out);
  std::stringstream written;
  written << file.rdbuf();
  EXPECT_EQ(written.str(), out.str());
  EXPECT_NE(out.str().find("# KinePose protocol benchmark"), std::string::npos);
  EXPECT_NE(err.str().find("bench 1b (1/1): 12/12 boundary2_c"), std::string::npos) << err.str();
  EXPECT_NE(err.str().find("left"), std::string::npos);
  // Quiet runs are silent on err.
  command.quiet = true;
  command.out.clear();
  std::ostringstream out2, err2;
  runBench(command, out2, err2);
  EXPECT_EQ(err2.str(), "");
}

void expectBenchError(const BenchCommand& command, const std::string& fragment) {
  std::ostringstream out, err;
  try {
    runBench(command, out, err);
    ADD_FAILURE() << "no error; expected one mentioning " << fragment;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
  EXPECT_EQ(out.str(), "");
  EXPECT_EQ(err.str(), "") << "bad input must fail before any work";
}

TEST_F(BenchTest, BadCommandsFailBeforeAnyWork) {
  BenchCommand command = reducedCommand({"1b", "3x"});
  command.quiet = false;
  expectBenchError(command, "unknown algorithm '3x'");
  command.algorithms = {"1b", "2_1"};
  expectBenchError(command, "unknown algorithm '2_1'");
  command.algorithms = {"1b", "1b"};
  expectBenchError(command, "listed twice");
  command.algorithms = {};
  expectBenchError(command, "--algorithms is empty");
  command.algorithms = {"1b"};
  command.suite = "realworld";
  expectBenchError(command, "unknown --suite 'realworld'; expected protocol");
  command.suite = "protocol";
  command.protocol = "h36m";
  expectBenchError(command, "unknown --protocol 'h36m'; expected kinepose");
  command.protocol = "kinepose";
  command.sequences_per_speed = 0;
  expectBenchError(command, "--sequences-per-speed must be at least 1, got 0");
  command.sequences_per_speed = 1;
  command.opening_frames = 12;
  expectBenchError(command, "--opening-frames must be 1-11 (of the paper's 30), got 12");
  command.opening_frames = 3;
  command.lambda = std::nan("");
  expectBenchError(command, "--lambda must be a finite number");
  // The model's problems come from loading it.
  command.lambda = -1;
  command.layout = "no_such_layout";
  expectBenchError(command, "no_such_layout");
  command.layout = "h36m17";
  command.model = test::repoPath("mjcf/no_such_model.xml");
  expectBenchError(command, "no_such_model.xml");
  // runProtocolBench checks its command too.
  std::ostringstream err;
  BenchCommand bad = reducedCommand({"1c"});
  EXPECT_THROW(runProtocolBench(*model_, bad, err), Error);
}

TEST_F(BenchTest, SuitesAndThreadsAreChecked) {
  BenchCommand command = reducedCommand({"1b"});
  command.suite = "all";
  EXPECT_EQ(benchSuites(command), std::vector<std::string>({"protocol", "speed", "robustness", "render", "agreement"}));
  command.suite = "agreement,render,robustness,speed";
  EXPECT_EQ(benchSuites(command), std::vector<std::string>({"speed", "robustness", "render", "agreement"}));
  command.suite = "speed,fast";
  expectBenchError(command, "unknown --suite 'fast'; expected protocol, speed, robustness, render, agreement or all");
  command.suite = "speed";
  command.threads = 0;
  expectBenchError(command, "bench: --threads must be at least 1, got 0");
  command.threads = 1;
  command.repeats = 0;
  expectBenchError(command, "--repeats must be at least 1");
  EXPECT_EQ(suiteAlgorithms(command, {"frame"}), std::vector<std::string>({"frame"}));
  command.algorithms_given = true;
  EXPECT_EQ(suiteAlgorithms(command, {"frame"}), std::vector<std::string>({"1b"}));
}

TEST_F(BenchTest, CommandLineBadSuiteOrThreadsIsOneErrorLineAndExitTwo) {
  std::string output;
  EXPECT_EQ(test::runCommand(test::cliPath() + " bench --suite fastest", &output), 2);
  EXPECT_EQ(output, "kinefit: error: bench: unknown --suite 'fastest'; expected protocol, speed, robustness, render, agreement or all\n");
  EXPECT_EQ(test::runCommand(test::cliPath() + " bench --suite speed --threads 0", &output), 2);
  EXPECT_EQ(output, "kinefit: error: bench: --threads must be at least 1, got 0\n");
}

TEST_F(BenchTest, AModelTheLayoutDoesNotMapIsAnError) {
  const std::string path = (fs::path(test::makeTempDir()) / "unmapped.xml").string();
  std::ofstream(path) << R"(<mujoco model="unmapped">
  <worldbody>
    <body name="torso"><freejoint/><geom type="sphere" size="0.1"/>
      <body name="arm" pos="0 0 0.3"><joint name="arm_x" type="hinge" axis="1 0 0" range="-1 1"/>
        <geom type="capsule" fromto="0 0 0 0 0 0.3" size="0.04"/><site name="hand" pos="0 0 0.3"/></body>
    </body>
  </worldbody>
</mujoco>
)";
  BenchCommand command = reducedCommand({"1b"});
  command.model = path;
  expectBenchError(command, "unmapped.xml");
}

}  // namespace
}  // namespace kinefit::internal
