// The robustness suite: corrupted inputs are what the row says, the scores do not depend on the
// thread count, and the corruptions hurt in the expected order.
#include <cstring>
#include <sstream>
#include <string>

#include "eval/bench.hpp"
#include "eval/bench_robustness.hpp"
#include "kinefit/error.hpp"
#include "model/layout.hpp"
#include "eval/synthetic.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

class BenchRobustnessTest : public test::MujocoFixture {};

TEST_F(BenchRobustnessTest, CleanIsUntouchedAndEachRowCorruptsOnlyItsWay) {
  const auto model = loadModelAndLayout(test::repoPath("mjcf/kinepose_imvip22.xml"), "h36m17");
  const KeypointSequence clean = test::synthesize(*model, 50).keypoints;
  const auto& conditions = robustnessConditions();
  ASSERT_EQ(conditions.size(), 9u);
  const KeypointSequence same = corruptKeypoints(*model, clean, conditions[0], 1);
  EXPECT_EQ(0, std::memcmp(same.xyz.data(), clean.xyz.data(), clean.xyz.size() * sizeof(double)));
  for (const RobustnessCondition& condition : conditions) {
    const KeypointSequence a = corruptKeypoints(*model, clean, condition, 4);
    const KeypointSequence b = corruptKeypoints(*model, clean, condition, 4);
    EXPECT_EQ(0, std::memcmp(a.xyz.data(), b.xyz.data(), a.xyz.size() * sizeof(double))) << condition.name;
    long missing = 0, present = 0;
    for (int f = 0; f < clean.frames; ++f) {
      for (int k = 0; k < clean.keypoints; ++k) {
        if (!clean.present(f, k)) continue;
        ++present;
        missing += !a.present(f, k);
      }
    }
    EXPECT_NEAR(static_cast<double>(missing) / present, condition.missing_share, 0.05) << condition.name;
  }
}

TEST_F(BenchRobustnessTest, ScoresDoNotDependOnThreadsAndNoiseHurts) {
  BenchCommand command;
  command.suite = "robustness";
  command.model = test::repoPath("mjcf/kinepose_imvip22.xml");
  command.sequences_per_speed = 1;
  command.algorithms = {"frame"};
  command.algorithms_given = true;
  command.quiet = true;
  std::ostringstream err;
  command.threads = 1;
  const RobustnessResult one = runRobustnessBench(command, err);
  command.threads = 2;
  const RobustnessResult two = runRobustnessBench(command, err);
  ASSERT_EQ(one.cells.size(), 9u);
  for (size_t c = 0; c < one.cells.size(); ++c) {
    EXPECT_EQ(one.cells[c][0].mpjas, two.cells[c][0].mpjas) << one.conditions[c].name;  // bit for bit
    EXPECT_EQ(one.cells[c][0].frames, 6 * 30);
    EXPECT_EQ(one.cells[c][0].completed_frames, 6 * 30) << one.conditions[c].name;
    EXPECT_EQ(one.cells[c][0].failed_sequences, 0);
  }
  EXPECT_LT(one.cells[0][0].mpjas, 0.05);                 // clean
  EXPECT_LT(one.cells[1][0].mpjas, one.cells[3][0].mpjas);  // 1 cm < 5 cm
  EXPECT_LT(one.cells[0][0].mpjas, one.cells[5][0].mpjas);  // clean < 30% missing
  const std::string md = robustnessBenchMarkdown(command, two);
  for (const char* part : {"| noise 2 cm |", "| bone lengths +-10% |", "| outliers 1% (20-40 cm, one frame) |",
                           "| noise 2 cm + missing 30% |", "noise 2 cm: MPJAS <= 0.10 rad",
                           "missing 30%: MPJAS <= 0.020 rad (issue 15)",
                           "missing 30%: every frame completes | 180/180 yes"}) {
    EXPECT_TRUE(contains(md, part)) << part << "\n" << md;
  }
  // Noise and gaps together hurt more than either alone.
  EXPECT_GT(one.cells[8][0].mpjas, one.cells[2][0].mpjas);
  EXPECT_GT(one.cells[8][0].mpjas, one.cells[5][0].mpjas);

  // Per fit: one CSV row each, whose frame-weighted mean is the pooled cell (every sequence has
  // as many frames).
  const std::string csv = robustnessSequencesCsv(two);
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "algorithm,condition,sequence,mpjas_rad");
  double sum = 0;
  int rows = 0, in_row = 0;
  while (std::getline(lines, line)) {
    ++rows;
    if (line.rfind("frame,noise 2 cm,", 0) != 0) continue;
    sum += std::stod(line.substr(line.rfind(',') + 1));
    ++in_row;
  }
  EXPECT_EQ(rows, 9 * two.sequences);
  ASSERT_EQ(in_row, two.sequences);
  EXPECT_NEAR(sum / in_row, two.cells[2][0].mpjas, 1e-6);
}

TEST_F(BenchRobustnessTest, SequencesCsvNeedsTheRobustnessSuite) {
  BenchCommand command;
  command.suite = "protocol";
  command.sequences_csv = "fits.csv";
  try {
    validateBenchCommand(command);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--sequences-csv needs the robustness suite"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace kinefit::internal
