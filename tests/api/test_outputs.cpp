// kinefit::writeFitOutputs and the other writers: the files of a fit, what they hold, and an
// error, with no file left behind, when they cannot be written.
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/qpos_file.hpp"
#include "kinefit/error.hpp"
#include "kinefit/fit.hpp"
#include "kinefit/option_text.hpp"
#include "kinefit/outputs.hpp"
#include "test_support.hpp"
#include "util/npy.hpp"

namespace kinefit {
namespace {

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class PublicOutputsTest : public internal::test::MujocoFixture {
 protected:
  void SetUp() override {
    MujocoFixture::SetUp();
    const std::string dir = internal::test::makeTempDir();
    std::string output;
    ASSERT_EQ(internal::test::runCommand(
                  internal::test::cliPath() + " synth --out '" + dir + "' --frames 6 --fps 50 --quiet", &output),
              0)
        << output;
    KeypointOptions input;
    input.fps = 50;
    FitOptions options;
    options.algorithm = Algorithm::FastFrames;
    options.scale = parseScale("0.95");
    result = std::make_unique<FitResult>(fit(model, readKeypoints(model, dir + "/keypoints.csv", input).keypoints, options));
  }
  Model model = Model::load("mjcf/humanoid.xml", "h36m17");
  std::unique_ptr<FitResult> result;
};

TEST_F(PublicOutputsTest, QposCsvHasFrameTimeAndOneNamedColumnPerQposElement) {
  const std::string csv = qposCsv(model, result->qpos, 50);
  std::istringstream lines(csv);
  std::string header, row;
  std::getline(lines, header);
  EXPECT_EQ(header.rfind("frame,time,root_x,root_y,root_z,root_qw,root_qx,root_qy,root_qz,lumbar_flexion", 0), 0u)
      << header;
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), 2 + model.nq() - 1);
  std::getline(lines, row);
  std::getline(lines, row);
  EXPECT_EQ(row.rfind("1,0.020000,", 0), 0u) << row;
  int rows = 1;
  while (std::getline(lines, row)) ++rows;
  EXPECT_EQ(rows, 5);
}

TEST_F(PublicOutputsTest, WritesTheFitsFilesWhoseContentIsTheResult) {
  const std::string dir = internal::test::makeTempDir() + "/out/nested";
  ExportOptions exports;
  exports.mot = true;
  exports.keyframe = 2;
  writeFitOutputs(dir, *result, exports);
  const internal::NpyArray npy = internal::readNpy(dir + "/qpos.npy");
  ASSERT_EQ(npy.shape, (std::vector<size_t>{6, static_cast<size_t>(model.nq())}));
  EXPECT_EQ(npy.data, std::vector<double>(result->qpos.data(), result->qpos.data() + result->qpos.size()));
  const QposFile csv = internal::readQposFile(dir + "/qpos.csv", result->model.impl());
  EXPECT_EQ((csv.qpos - result->qpos).norm(), 0.0);
  EXPECT_EQ(nlohmann::json::parse(readText(dir + "/fit.json")), result->report);
  EXPECT_EQ(readText(dir + "/model_scaled.xml"), result->scaled_mjcf);
  // The scaled model was loaded from a temporary file: fit.json names the one beside it.
  EXPECT_EQ(result->report["model"], "model_scaled.xml");
  EXPECT_EQ(result->report["model_given"], model.impl().mjcf_path);
  for (const char* name : {"joint_angles.mot", "keyframe_2.xml"}) {
    EXPECT_TRUE(std::filesystem::is_regular_file(dir + "/" + name)) << name;
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/body_poses_global.csv"));
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << entry.path();
  }
}

TEST_F(PublicOutputsTest, AnUnwritableFolderOrAKeyframeOutsideTheFitIsAnErrorAndWritesNothing) {
  const std::string base = internal::test::makeTempDir();
  std::ofstream(base + "/a_file") << "x";
  EXPECT_TRUE(contains(errorOf([&] { writeFitOutputs(base + "/a_file/sub", *result); }), "cannot create the output folder"));
  ExportOptions exports;
  exports.keyframe = 6;
  const std::string error = errorOf([&] { writeFitOutputs(base + "/out", *result, exports); });
  EXPECT_TRUE(contains(error, "--keyframe 6 is outside the 6 frames fitted (0..5)")) << error;
  EXPECT_FALSE(std::filesystem::exists(base + "/out/qpos.csv"));
}

}  // namespace
}  // namespace kinefit
