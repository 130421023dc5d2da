// The fit's output files: qpos.csv columns, qpos.npy shape and values, fit.json contents.
#include <filesystem>
#include <fstream>
#include <sstream>

#include "kinefit/error.hpp"
#include "pipeline/fit_output.hpp"
#include "model/layout.hpp"
#include "util/npy.hpp"
#include "eval/synthetic.hpp"
#include "test_support.hpp"

namespace kinefit {
namespace {

class FitOutputTest : public test::MujocoFixture {
 protected:
  void SetUp() override {
    test::MujocoFixture::SetUp();
    model = test::loadH36m17Model("mjcf/kinepose_imvip22.xml");
    SyntheticOptions synth;
    synth.frames = 6;
    motion = synthesizeMotion(*model, synth);
    motion.keypoints.fps = 50;
    SequenceFitOptions options;
    options.quiet = true;
    std::ostringstream log;
    fit = fitSequence(*model, motion.keypoints, options, log);
  }
  std::shared_ptr<const Model> model;
  SyntheticMotion motion;
  SequenceFit fit;
};

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST_F(FitOutputTest, CsvHasFrameTimeAndOneNamedColumnPerQposElement) {
  const std::string csv = qposCsv(*model, fit.qpos, 50);
  std::istringstream lines(csv);
  std::string header, row;
  std::getline(lines, header);
  EXPECT_EQ(header.rfind("frame,time,root_x,root_y,root_z,root_qw,root_qx,root_qy,root_qz,HipR_z,HipR_y,HipR_x,KneeR_y", 0), 0u)
      << header;
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), 2 + model->mj->nq - 1);
  std::getline(lines, row);
  std::getline(lines, row);
  EXPECT_EQ(row.rfind("1,0.020000,", 0), 0u) << row;
  int rows = 1;
  while (std::getline(lines, row)) ++rows;
  EXPECT_EQ(rows, 5);
}

TEST_F(FitOutputTest, WritesThreeFilesWhoseNpyEqualsTheFit) {
  const std::string dir = test::makeTempDir() + "/out/nested";
  writeFitOutputs(dir, *model, motion.keypoints, fit, {{"given", "value"}});
  const NpyArray npy = readNpy(dir + "/qpos.npy");
  ASSERT_EQ(npy.shape, (std::vector<size_t>{6, static_cast<size_t>(model->mj->nq)}));
  for (int f = 0; f < 6; ++f) {
    for (int k = 0; k < model->mj->nq; ++k) EXPECT_EQ(npy.data[f * model->mj->nq + k], fit.qpos(f, k));
  }
  EXPECT_TRUE(std::filesystem::exists(dir + "/qpos.csv"));
  const auto json = nlohmann::json::parse(readText(dir + "/fit.json"));
  EXPECT_EQ(json["frames"].size(), 6u);
  EXPECT_EQ(json["options"]["given"], "value");
  EXPECT_EQ(json["kinefit_version"], KINEFIT_VERSION);
  EXPECT_EQ(json["totals"]["fitted_frames"], 6);
  EXPECT_LT(json["totals"]["mean_link_angle_deg"].get<double>(), 0.2);
  for (const auto& frame : json["frames"]) {
    EXPECT_TRUE(frame.contains("loss") && frame.contains("mean_link_angle_deg") && frame.contains("evaluations") &&
                frame.contains("status"));
  }
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << entry.path();
  }
}

TEST_F(FitOutputTest, OutputFolderThatCannotBeCreatedIsAnError) {
  const std::string file = test::makeTempDir() + "/a_file";
  std::ofstream(file) << "x";
  EXPECT_THROW(writeFitOutputs(file + "/sub", *model, motion.keypoints, fit, {}), Error);
}

TEST_F(FitOutputTest, SectionsBecomeTopLevelFields) {
  const nlohmann::json sections = {{"ground", {{"mode", "auto"}}}, {"physics", nullptr}};
  const nlohmann::json report = fitReport(*model, motion.keypoints, fit, {{"given", "value"}}, sections);
  EXPECT_EQ(report["ground"]["mode"], "auto");
  ASSERT_TRUE(report.contains("physics"));
  EXPECT_TRUE(report["physics"].is_null());
  EXPECT_EQ(report["options"]["given"], "value");
  EXPECT_EQ(report["frames"].size(), 6u);  // a section does not replace the report's own fields
}

}  // namespace
}  // namespace kinefit
