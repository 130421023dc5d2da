// What a fit's outputs were made from (fit.json "request") and how --resume reads it.
#include <filesystem>
#include <fstream>
#include <sstream>

#include "eval/synthetic.hpp"
#include "fit_request.hpp"
#include "kinefit/keypoints.hpp"
#include "model/layout.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {
using cli::FitCommand;
using cli::fitRequest;
using cli::incompleteReason;
namespace fs = std::filesystem;

class FitRequestTest : public test::MujocoFixture {
 protected:
  void SetUp() override {
    test::MujocoFixture::SetUp();
    dir_ = test::makeTempDir();
    const auto model = test::loadH36m17Model("mjcf/humanoid.xml");
    writeKeypoints(dir_ + "/walk.csv", test::synthesize(*model, 20).keypoints, model->layout.inputNames());
    command_.keypoints = dir_ + "/walk.csv";
    command_.out = dir_ + "/out";
    command_.model = test::repoPath("mjcf/humanoid.xml");
    command_.algorithm = "frame";
    command_.checks = false;
    command_.quiet = true;
  }
  void fit() {
    std::ostringstream out, err;
    ASSERT_EQ(cli::runFit(command_, out, err), 0) << err.str();
  }

  std::string dir_;
  FitCommand command_;
};

TEST_F(FitRequestTest, RecordsTheInputsBytesAndHashAndTheFlags) {
  const nlohmann::json request = fitRequest(command_);
  EXPECT_EQ(request["input"]["path"], command_.keypoints);
  EXPECT_EQ(request["input"]["bytes"].get<std::uintmax_t>(), fs::file_size(command_.keypoints));
  EXPECT_EQ(request["input"]["fnv1a64"].get<std::string>().size(), 16u);
  EXPECT_EQ(request["flags"]["algorithm"], "frame");
  EXPECT_FALSE(request["flags"].contains("out")) << "the folder is what is checked, not part of the key";
  // One byte more changes the hash.
  std::ofstream(command_.keypoints, std::ios::app) << "\n";
  EXPECT_NE(fitRequest(command_)["input"]["fnv1a64"], request["input"]["fnv1a64"]);
}

TEST_F(FitRequestTest, FnvOfAKnownText) {
  std::ofstream(dir_ + "/a.txt") << "a";
  EXPECT_EQ(cli::fileHash(dir_ + "/a.txt"), "af63dc4c8601ec8c");  // FNV-1a 64 of "a"
}

TEST_F(FitRequestTest, AFolderIsCompleteOnlyForTheSameInputAndOptions) {
  EXPECT_EQ(incompleteReason(command_.out, fitRequest(command_)), "no fit.json");
  fit();
  EXPECT_EQ(incompleteReason(command_.out, fitRequest(command_)), "");

  FitCommand other = command_;
  other.scale = "1.1";
  EXPECT_EQ(incompleteReason(command_.out, fitRequest(other)), "fit.json was made with other options (--scale)");
  other = command_;
  other.checks = true;
  EXPECT_EQ(incompleteReason(command_.out, fitRequest(other)), "fit.json was made with other options (--no-checks)");

  // The same bytes under another path are the same input.
  fs::copy_file(command_.keypoints, dir_ + "/copy.csv");
  other = command_;
  other.keypoints = dir_ + "/copy.csv";
  EXPECT_EQ(incompleteReason(command_.out, fitRequest(other)), "");
  std::ofstream(other.keypoints, std::ios::app) << "\n";
  EXPECT_EQ(incompleteReason(command_.out, fitRequest(other)), "fit.json was made from other input bytes");

  fs::remove(command_.out + "/qpos.npy");
  EXPECT_EQ(incompleteReason(command_.out, fitRequest(command_)), "no qpos.npy");
  std::ofstream(command_.out + "/fit.json") << "{\"totals\":";
  EXPECT_EQ(incompleteReason(command_.out, fitRequest(command_)), "fit.json is not valid JSON");
}

}  // namespace
}  // namespace kinefit::internal
