// fit.json's content as fitReport builds it: per-frame fields, totals, the options given, sections.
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

TEST_F(FitReportTest, TheReportHasEveryFrameTheOptionsAndTheTotals) {
  const nlohmann::json json = fitReport(*model, motion.keypoints, fit, {{"given", "value"}});
  EXPECT_EQ(json["frames"].size(), 6u);
  EXPECT_EQ(json["options"]["given"], "value");
  EXPECT_EQ(json["kinefit_version"], kinefit::version());
  EXPECT_EQ(json["fps"], 50);
  EXPECT_EQ(json["totals"]["fitted_frames"], 6);
  EXPECT_LT(json["totals"]["mean_link_angle_deg"].get<double>(), 0.2);
  for (const auto& frame : json["frames"]) {
    EXPECT_TRUE(frame.contains("loss") && frame.contains("mean_link_angle_deg") && frame.contains("evaluations") &&
                frame.contains("status"));
  }
}

TEST_F(FitReportTest, SectionsBecomeTopLevelFields) {
  const nlohmann::json sections = {{"ground", {{"mode", "auto"}}}, {"physics", nullptr}};
  const nlohmann::json report = fitReport(*model, motion.keypoints, fit, {{"given", "value"}}, sections);
  EXPECT_EQ(report["ground"]["mode"], "auto");
  ASSERT_TRUE(report.contains("physics"));
  EXPECT_TRUE(report["physics"].is_null());
  EXPECT_EQ(report["options"]["given"], "value");
  EXPECT_EQ(report["frames"].size(), 6u);  // a section does not replace the report's own fields
}

}  // namespace
}  // namespace kinefit::internal
