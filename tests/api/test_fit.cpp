// kinefit::fit, the public entry point: the same qpos as the CLI bit for bit, a result that
// describes what was done, fit.json's options from the caller's record, and errors for options
// that cannot work.
#include <filesystem>

#include "kinefit/error.hpp"
#include "kinefit/fit.hpp"
#include "kinefit/keypoints.hpp"
#include "kinefit/option_text.hpp"
#include "test_support.hpp"
#include "util/npy.hpp"

namespace kinefit {
namespace {

std::string q(const std::string& path) { return "'" + path + "'"; }

class PublicFitTest : public internal::test::MujocoFixture {
 protected:
  void SetUp() override {
    MujocoFixture::SetUp();
    dir = internal::test::makeTempDir();
    std::string output;
    ASSERT_EQ(internal::test::runCommand(
                  internal::test::cliPath() + " synth --out " + q(dir) + " --frames 40 --seed 5 --quiet", &output),
              0)
        << output;
    input = readKeypoints(model, dir + "/keypoints.csv");
  }
  std::string dir;
  Model model = Model::load("mjcf/humanoid.xml", "h36m17");
  KeypointInput input;
};

TEST_F(PublicFitTest, TheQposIsTheClisBitForBit) {
  std::string output;
  ASSERT_EQ(internal::test::runCommand(internal::test::cliPath() + " fit " + q(dir + "/keypoints.csv") + " --out " +
                                           q(dir + "/cli") + " --ground 0 --smooth-window 5 --quiet",
                                       &output),
            0)
      << output;
  FitOptions options;
  options.ground = parseGround("0");
  options.smooth_window = 5;
  const FitResult result = fit(model, input.keypoints, options);
  const internal::NpyArray cli = internal::readNpy(dir + "/cli/qpos.npy");
  ASSERT_EQ(cli.shape, (std::vector<size_t>{40, static_cast<size_t>(model.nq())}));
  EXPECT_EQ(cli.data, std::vector<double>(result.qpos.data(), result.qpos.data() + result.qpos.size()));
}

TEST_F(PublicFitTest, TheResultDescribesEveryStage) {
  FitOptions options;
  options.ground = parseGround("0");
  const FitResult result = fit(model, input.keypoints, options);
  EXPECT_EQ(result.qpos.rows(), 40);
  EXPECT_EQ(result.qpos.cols(), model.nq());
  ASSERT_EQ(result.frames.size(), 40u);
  for (const FrameResult& frame : result.frames) EXPECT_LT(frame.mean_link_angle, 0.01);  // its own motion
  EXPECT_TRUE(result.empty_frames.empty());
  EXPECT_EQ(result.ground.mode, GroundSpec::Mode::Height);
  EXPECT_TRUE(result.ground.applied);
  EXPECT_FALSE(result.ground.reason.empty());
  EXPECT_FALSE(result.checks.empty());
  EXPECT_EQ(result.check_floor, "horizontal plane at z = 0.0000 m");
  EXPECT_TRUE(result.scaled_mjcf.empty());
  EXPECT_EQ(result.model.path(), model.path());
  EXPECT_EQ(result.report["totals"]["frames"], 40);
  EXPECT_EQ(result.report["options"]["algorithm"], "sequence");
  EXPECT_EQ(result.report["options"]["ground"], "0");
  EXPECT_EQ(result.report["physics"]["checks"].size(), result.checks.size());

  options.checks = false;
  const FitResult unchecked = fit(model, input.keypoints, options);
  EXPECT_TRUE(unchecked.checks.empty());
  EXPECT_TRUE(unchecked.report["physics"].is_null());
}

TEST_F(PublicFitTest, TheCallersRecordOverridesTheFitsOwnOptions) {
  FitOptions options;
  options.algorithm = Algorithm::FastFrames;
  options.record = {{"ground", "as typed"}, {"keypoints", "walk.csv"}};
  const FitResult result = fit(model, input.keypoints, options);
  EXPECT_EQ(result.report["options"]["ground"], "as typed");
  EXPECT_EQ(result.report["options"]["keypoints"], "walk.csv");
  EXPECT_EQ(result.report["options"]["algorithm"], "frame");
  EXPECT_EQ(result.report["options"]["solver"], "kinefit_levenberg_marquardt");
}

TEST_F(PublicFitTest, AScaledFitReturnsTheScaledModelAndItsMjcf) {
  FitOptions options;
  options.scale = parseScale("1.1");
  options.checks = false;
  const FitResult result = fit(model, input.keypoints, options);
  EXPECT_NE(result.model.path(), model.path());
  EXPECT_EQ(result.model.nq(), model.nq());
  EXPECT_NE(result.scaled_mjcf.find("Scaled by kinefit"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(result.model.path())) << "the temporary copy is removed";
  EXPECT_EQ(result.report["options"]["scale"], "1.1");
  EXPECT_EQ(result.report["options"]["scaling"]["body_scale"]["pelvis"], 1.1);
}

TEST_F(PublicFitTest, OptionsThatCannotWorkAreErrorsNamingTheOption) {
  FitOptions options;
  options.smooth_window = 4;
  EXPECT_TRUE(contains(errorOf([&] { fit(model, input.keypoints, options); }), "--smooth-window must be odd"));
  options.smooth_window = 41;
  EXPECT_TRUE(contains(errorOf([&] { fit(model, input.keypoints, options); }), "longer than the 40 frames"));
  options = FitOptions();
  options.jitter_cap = -0.5;
  EXPECT_TRUE(contains(errorOf([&] { fit(model, input.keypoints, options); }), "--jitter-cap must be auto, 0 (off)"));
  options.jitter_cap = kAutomaticJitterCap;  // automatic: the algorithms without windows fit uncapped
  options.algorithm = Algorithm::FastFrames;
  EXPECT_NO_THROW(fit(model, input.keypoints, options));
  options.jitter_cap = 1;
  options.algorithm = Algorithm::FastFrames;
  EXPECT_TRUE(contains(errorOf([&] { fit(model, input.keypoints, options); }), "--jitter-cap needs --algorithm sequence"));
  options = FitOptions();
  options.lambda = -1;
  EXPECT_TRUE(contains(errorOf([&] { fit(model, input.keypoints, options); }), "--lambda"));
  options = FitOptions();
  options.initial_qpos = Eigen::VectorXd::Zero(3);
  EXPECT_TRUE(contains(errorOf([&] { fit(model, input.keypoints, options); }), "initial pose: has 3 values"));

  // coco17 adds virtual keypoints (pelvis, thorax, ...): a file's 17 are not what a fit takes.
  const Model coco = Model::load("mjcf/humanoid.xml", "coco17");
  KeypointSequence unprepared = input.keypoints;
  EXPECT_EQ(unprepared.keypoints, 17);
  const std::string error = errorOf([&] { fit(coco, unprepared); });
  EXPECT_TRUE(contains(error, "layout coco17 needs its 20")) << error;
  EXPECT_TRUE(contains(error, "prepare the keypoints")) << error;
  const Model bare = Model::load("mjcf/humanoid.xml", "");
  EXPECT_TRUE(contains(errorOf([&] { fit(bare, input.keypoints); }), "without a layout"));
}

}  // namespace
}  // namespace kinefit
