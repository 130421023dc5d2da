// kinefit summary: the per-input fit.json of a batch gathered into one CSV.
#include <filesystem>
#include <fstream>
#include <sstream>

#include "eval/synthetic.hpp"
#include "fit_batch.hpp"
#include "kinefit/keypoints.hpp"
#include "model/layout.hpp"
#include "summary_command.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {
using cli::runSummary;
using cli::SummaryCommand;
namespace fs = std::filesystem;

std::vector<std::string> lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> rows;
  for (std::string line; std::getline(in, line);) rows.push_back(line);
  return rows;
}

std::vector<std::string> cells(const std::string& row) {
  std::vector<std::string> out;
  std::stringstream stream(row);
  for (std::string cell; std::getline(stream, cell, ',');) out.push_back(cell);
  if (!row.empty() && row.back() == ',') out.push_back("");
  return out;
}

class SummaryTest : public test::MujocoFixture {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(test::makeTempDir());
    const auto model = test::loadH36m17Model("mjcf/humanoid.xml");
    std::vector<std::string> inputs;
    for (int i = 0; i < 2; ++i) {
      SyntheticOptions options;
      options.frames = 20 + 10 * i;
      options.seed = 3 + i;
      inputs.push_back(*dir_ + "/take" + std::to_string(i) + ".csv");
      writeKeypoints(inputs.back(), synthesizeMotion(*model, options).keypoints, model->layout.inputNames());
    }
    cli::FitCommand command;
    command.model = test::repoPath("mjcf/humanoid.xml");
    command.algorithm = "frame";
    command.out = *dir_ + "/fits";
    command.quiet = true;
    std::ostringstream out, err;
    cli::runFitBatch(command, inputs, {2}, out, err);
    std::ofstream(*dir_ + "/list.txt") << inputs[0] << "\n" << inputs[1] << "\n" << *dir_ << "/take9.csv\n";
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string* dir_;
};
std::string* SummaryTest::dir_ = nullptr;

TEST_F(SummaryTest, OneRowPerFittedFolderWithTotalsGroundAndChecks) {
  SummaryCommand command;
  command.dir = *dir_ + "/fits";
  std::ostringstream out, err;
  EXPECT_EQ(runSummary(command, out, err), 0);
  EXPECT_EQ(out.str(), "summary: 2 fitted input(s); wrote " + command.dir + "/summary.csv\n");
  const std::vector<std::string> rows = lines(command.dir + "/summary.csv");
  ASSERT_EQ(rows.size(), 3u);
  const std::vector<std::string> header = cells(rows[0]);
  EXPECT_EQ(header[0], "folder");
  EXPECT_EQ(header[3], "frames");
  EXPECT_EQ(header[17], "floor_penetration");
  EXPECT_EQ(header[18], "floor_penetration_pass");
  EXPECT_EQ(header.back(), "link_angle_pass");
  for (int i = 0; i < 2; ++i) {
    const std::vector<std::string> row = cells(rows[1 + i]);
    ASSERT_EQ(row.size(), header.size()) << rows[1 + i];
    EXPECT_EQ(row[0], command.dir + "/take" + std::to_string(i));
    EXPECT_EQ(row[1], *dir_ + "/take" + std::to_string(i) + ".csv");
    EXPECT_EQ(row[2], "fitted");
    EXPECT_EQ(row[3], std::to_string(20 + 10 * i));
    EXPECT_EQ(row[5], "0");  // no empty frame
    EXPECT_LT(std::stod(row[6]), 1.0) << "mean link error in degrees";
    EXPECT_EQ(row.back(), "true") << "the link angle check passes on synthetic motion";
  }
}

TEST_F(SummaryTest, AListedInputWithoutAResultIsAMissingRowAndStatusOne) {
  SummaryCommand command;
  command.dir = *dir_ + "/fits";
  command.inputs = *dir_ + "/list.txt";
  command.out = *dir_ + "/listed.csv";
  std::ostringstream out, err;
  EXPECT_EQ(runSummary(command, out, err), 1);
  EXPECT_TRUE(contains(err.str(), "summary: " + *dir_ + "/take9.csv: missing")) << err.str();
  const std::vector<std::string> rows = lines(command.out);
  ASSERT_EQ(rows.size(), 4u);
  const std::vector<std::string> missing = cells(rows[3]);
  EXPECT_EQ(missing.size(), cells(rows[0]).size()) << rows[3];
  EXPECT_EQ(missing[2], "missing");
}

TEST_F(SummaryTest, AFolderWithoutResultsIsAnError) {
  SummaryCommand command;
  command.dir = test::makeTempDir();
  std::ostringstream out, err;
  EXPECT_EQ(errorOf([&] { runSummary(command, out, err); }),
            "summary: " + command.dir + " holds no fit.json, nor does any folder in it");
  command.dir += "/absent";
  EXPECT_EQ(errorOf([&] { runSummary(command, out, err); }), "summary: " + command.dir + " is not a folder");
}

}  // namespace
}  // namespace kinefit::internal
