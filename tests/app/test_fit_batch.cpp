// kinefit fit with several inputs: one folder per input, the same bytes for any --threads, output
// in input order, a bad input costs only itself, and bad arguments fail before any work.
#include <filesystem>
#include <fstream>
#include <sstream>

#include "fit_batch.hpp"
#include "kinefit/keypoints.hpp"
#include "model/layout.hpp"
#include "eval/synthetic.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {
using cli::FitCommand;
using cli::largestFirst;
using cli::runFitBatch;
namespace fs = std::filesystem;

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in) << path;
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

class FitBatchTest : public test::MujocoFixture {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(test::makeTempDir());
    const auto model = test::loadH36m17Model("mjcf/humanoid.xml");
    for (int i = 0; i < 3; ++i) {
      SyntheticOptions options;
      options.frames = 30 + 10 * i;  // unequal lengths: threads finish out of order
      options.seed = 11 + i;
      const std::string path = *dir_ + "/walk" + std::to_string(i) + ".csv";
      writeKeypoints(path, synthesizeMotion(*model, options).keypoints, model->layout.inputNames());
      inputs_.push_back(path);
    }
  }
  static void TearDownTestSuite() { delete dir_; }

  static FitCommand command(const std::string& algorithm, const std::string& out) {
    FitCommand c;
    c.model = test::repoPath("mjcf/humanoid.xml");
    c.algorithm = algorithm;
    c.out = out;
    c.checks = false;
    c.ground = "none";
    c.quiet = true;
    return c;
  }

  static std::string* dir_;
  static std::vector<std::string> inputs_;
};
std::string* FitBatchTest::dir_ = nullptr;
std::vector<std::string> FitBatchTest::inputs_;

TEST_F(FitBatchTest, TwoThreadsWriteTheSameQposBytesAsOne) {
  for (const std::string algorithm : {"sequence", "1b"}) {
    const std::string one = *dir_ + "/one_" + algorithm, two = *dir_ + "/two_" + algorithm;
    std::ostringstream out1, err1, out2, err2;
    EXPECT_EQ(runFitBatch(command(algorithm, one), inputs_, 1, out1, err1), 0);
    EXPECT_EQ(runFitBatch(command(algorithm, two), inputs_, 2, out2, err2), 0);
    for (int i = 0; i < 3; ++i) {
      const std::string stem = "walk" + std::to_string(i);
      const std::string a = readBytes(one + "/" + stem + "/qpos.npy"), b = readBytes(two + "/" + stem + "/qpos.npy");
      EXPECT_GT(a.size(), 30u * 28 * 8) << stem;
      EXPECT_TRUE(a == b) << algorithm << " " << stem << ": qpos differs between 1 and 2 threads";
    }
    // Printed in input order whichever thread finished first.
    const std::string text = out2.str();
    const size_t p0 = text.find("walk0.csv"), p1 = text.find("walk1.csv"), p2 = text.find("walk2.csv");
    ASSERT_NE(p2, std::string::npos) << text;
    EXPECT_LT(p0, p1);
    EXPECT_LT(p1, p2);
  }
}

TEST(FitBatchOrder, LargestFilesStartFirstTiesInInputOrder) {
  EXPECT_EQ(largestFirst({10, 300, 20, 300, 0}), (std::vector<int>{1, 3, 2, 0, 4}));
  EXPECT_TRUE(largestFirst({}).empty());
}

TEST_F(FitBatchTest, OneInputWritesIntoOutItself) {
  const std::string out_dir = *dir_ + "/single";
  std::ostringstream out, err;
  EXPECT_EQ(runFitBatch(command("frame", out_dir), {inputs_[0]}, 4, out, err), 0);
  EXPECT_TRUE(fs::exists(out_dir + "/qpos.npy"));
  EXPECT_FALSE(fs::exists(out_dir + "/walk0"));
}

TEST_F(FitBatchTest, ABadInputFailsAloneAndIsNamed) {
  const std::string out_dir = *dir_ + "/partly";
  const std::string missing = *dir_ + "/absent.csv";
  std::ostringstream out, err;
  const std::string message =
      errorOf([&] { runFitBatch(command("frame", out_dir), {inputs_[0], missing, inputs_[1]}, 2, out, err); });
  EXPECT_TRUE(contains(message, "1 of 3 inputs failed (first: " + missing + ")")) << message;
  EXPECT_TRUE(contains(err.str(), "kinefit: error: " + missing + ": ")) << err.str();
  EXPECT_TRUE(fs::exists(out_dir + "/walk0/qpos.npy"));
  EXPECT_TRUE(fs::exists(out_dir + "/walk1/qpos.npy"));
  EXPECT_FALSE(fs::exists(out_dir + "/absent"));
}

TEST_F(FitBatchTest, BadArgumentsFailBeforeAnyWork) {
  const std::string out_dir = *dir_ + "/never";
  std::ostringstream out, err;
  EXPECT_EQ(errorOf([&] { runFitBatch(command("frame", out_dir), inputs_, 0, out, err); }),
            "fit: --threads must be at least 1, got 0");
  fs::create_directories(*dir_ + "/other");
  fs::copy_file(inputs_[0], *dir_ + "/other/walk0.csv");
  const std::string clash =
      errorOf([&] { runFitBatch(command("frame", out_dir), {inputs_[0], *dir_ + "/other/walk0.csv"}, 2, out, err); });
  EXPECT_TRUE(contains(clash, "would both write " + out_dir + "/walk0")) << clash;
  EXPECT_EQ(errorOf([&] { runFitBatch(command("frame", out_dir), {}, 2, out, err); }), "fit: no keypoint file given");
  EXPECT_FALSE(fs::exists(out_dir));
}

TEST_F(FitBatchTest, CommandLineThreadsZeroIsOneErrorLineAndExitTwo) {
  std::string output;
  const int status = test::runCommand(test::cliPath() + " fit '" + inputs_[0] + "' '" + inputs_[1] + "' --out '" +
                                          *dir_ + "/cli' --threads 0",
                                      &output);
  EXPECT_EQ(status, 2) << output;
  EXPECT_EQ(output, "kinefit: error: fit: --threads must be at least 1, got 0\n");
}

}  // namespace
}  // namespace kinefit::internal
