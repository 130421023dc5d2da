// `kinefit bench --suite agreement` on short sequences: exact markers recover the knees and
// elbows exactly, noise costs agreement, the thread count changes nothing, and the table names
// every joint.
#include "eval/bench_agreement.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include "kinefit/evaluation.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

class BenchAgreementTest : public test::MujocoFixture {
 protected:
  static AgreementResult run(int threads) {
    BenchCommand command;
    command.suite = "agreement";
    command.batch_scale = 0.2;  // 60 frames per sequence
    command.threads = threads;
    command.quiet = true;
    std::ostringstream err;
    return runAgreementBench(command, err);
  }
  static size_t jointIndex(const AgreementResult& result, const std::string& joint) {
    for (size_t j = 0; j < result.joints.size(); ++j) {
      if (result.joints[j] == joint) return j;
    }
    ADD_FAILURE() << joint;
    return 0;
  }
};

TEST_F(BenchAgreementTest, ExactMarkersRecoverKneesAndElbowsAndNoiseCostsAgreement) {
  const AgreementResult result = run(2);
  ASSERT_EQ(result.frames, 60);
  ASSERT_EQ(result.conditions.size(), 4u);
  ASSERT_EQ(result.conditions[2].noise, 0.01);
  ASSERT_EQ(result.curves[0].size(), 4u);
  for (const char* joint : {"knee_r_flexion", "knee_l_flexion", "elbow_r_flexion", "elbow_l_flexion"}) {
    const size_t j = jointIndex(result, joint);
    double exact_sd = 0, noisy_sd = 0;
    for (size_t i = 0; i < result.curves[0].size(); ++i) {
      ASSERT_EQ(result.errors[0][i], "");
      ASSERT_EQ(result.curves[0][i].size(), result.joints.size());
      EXPECT_GT(result.curves[0][i][j].correlation, 0.999) << joint << " sequence " << i;
      exact_sd = std::max(exact_sd, result.curves[0][i][j].offset_free_sd);
      noisy_sd += result.curves[2][i][j].offset_free_sd;
    }
    EXPECT_LT(exact_sd * 180 / M_PI, 0.1) << joint;
    EXPECT_GT(noisy_sd / result.curves[2].size(), 10 * exact_sd) << joint;  // 1 cm of noise shows
  }
  // Exact markers: the fit moves as its markers do; raw noise: smoother than they are.
  for (double ratio : result.jitter_ratios[0]) EXPECT_NEAR(ratio, 1, 0.02);
  for (double ratio : result.jitter_ratios[2]) EXPECT_LT(ratio, 1);
}

TEST_F(BenchAgreementTest, TheThreadCountChangesNothingAndTheTableNamesEveryJoint) {
  const AgreementResult one = run(1), two = run(2);
  for (size_t c = 0; c < one.curves.size(); ++c) {
    for (size_t i = 0; i < one.curves[c].size(); ++i) {
      for (size_t j = 0; j < one.curves[c][i].size(); ++j) {
        EXPECT_EQ(one.curves[c][i][j].offset_free_sd, two.curves[c][i][j].offset_free_sd);
      }
    }
  }
  BenchCommand command;
  command.batch_scale = 0.2;
  const std::string md = agreementBenchMarkdown(command, two);
  for (const std::string& joint : two.joints) EXPECT_NE(md.find("| " + joint + " |"), std::string::npos) << joint;
  EXPECT_NE(md.find("**curves that pass**"), std::string::npos);
  EXPECT_NE(md.find("--batch-scale 0.20"), std::string::npos);
}

}  // namespace
}  // namespace kinefit::internal
