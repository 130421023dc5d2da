// fit.json's content as fitReport builds it (totals, the options given, sections) and the
// per-frame table beside it.
#include <sstream>

#include "kinefit/error.hpp"
#include "api/reports.hpp"
#include "kinefit/kinefit.hpp"
#include "model/layout.hpp"
#include "eval/synthetic.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

class FitReportTest : public test::MujocoFixture {
 protected:
  void SetUp() override {
    test::MujocoFixture::SetUp();
    model = test::loadH36m17Model("mjcf/kinepose_imvip22.xml");
    motion = test::synthesize(*model, 6);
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

TEST_F(FitReportTest, TheReportHasTheOptionsAndTheTotalsAndNoPerFrameDetail) {
  const nlohmann::json json = fitReport(*model, motion.keypoints, fit, {{"given", "value"}});
  EXPECT_FALSE(json.contains("frames"));
  EXPECT_EQ(json["frame_table"], "frames.csv");
  EXPECT_EQ(json["options"]["given"], "value");
  EXPECT_EQ(json["kinefit_version"], kinefit::version());
  EXPECT_EQ(json["fps"], 50);
  EXPECT_EQ(json["totals"]["fitted_frames"], 6);
  EXPECT_LT(json["totals"]["mean_link_angle_deg"].get<double>(), 0.2);
  EXPECT_EQ(json["totals"]["frames"], 6);
}

TEST_F(FitReportTest, TheFrameTableHasOneRowPerFrame) {
  const std::string table = frameTable(fit, motion.keypoints.fps, nullptr, nullptr);
  std::istringstream lines(table);
  std::string header, row;
  std::getline(lines, header);
  EXPECT_EQ(header, "frame,time,status,links,evaluations,loss,mean_link_angle_deg");
  int rows = 0;
  while (std::getline(lines, row)) {
    EXPECT_EQ(row.rfind(std::to_string(rows) + ",", 0), 0u) << row;
    ++rows;
  }
  EXPECT_EQ(rows, 6);
  // 50 fps: frame 1 at 0.02 s.
  EXPECT_NE(table.find("\n1,0.020000,"), std::string::npos) << table;
}

TEST_F(FitReportTest, SectionsBecomeTopLevelFields) {
  const nlohmann::json sections = {{"ground", {{"mode", "auto"}}}, {"physics", nullptr}};
  const nlohmann::json report = fitReport(*model, motion.keypoints, fit, {{"given", "value"}}, sections);
  EXPECT_EQ(report["ground"]["mode"], "auto");
  ASSERT_TRUE(report.contains("physics"));
  EXPECT_TRUE(report["physics"].is_null());
  EXPECT_EQ(report["options"]["given"], "value");
  EXPECT_EQ(report["totals"]["frames"], 6);  // a section does not replace the report's own fields
}

}  // namespace
}  // namespace kinefit::internal
