// Reading OpenSim storage files (.mot, .sto): kinefit's own export read back, OpenSim's
// space-separated variant, and one clear line for every malformed file.
#include "io/storage_file.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "eval/synthetic.hpp"
#include "io/motion_export.hpp"
#include "kinefit/error.hpp"
#include "model/model.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

// The message of the kinefit::Error that parsing text throws, or "" when it parses.
std::string errorOf(const std::string& text) {
  try {
    parseStorageText(text, "bad.mot");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

const std::string kHeader = "name\nversion=1\ninDegrees=yes\nendheader\n";

class StorageFileTest : public test::MujocoFixture {};

TEST_F(StorageFileTest, ReadsKinefitsOwnMotExportBack) {
  const auto model = test::loadH36m17Model("mjcf/humanoid.xml");
  const SyntheticMotion motion = test::synthesize(*model, 7, 3);
  const StorageTable table = parseStorageText(motText(*model, motion.qpos, 30), "fit.mot");
  EXPECT_TRUE(table.in_degrees);
  EXPECT_TRUE(table.declares_units);
  ASSERT_EQ(table.rows(), 7);
  ASSERT_EQ(table.columns.front(), "time");
  EXPECT_NEAR(table.values(6, 0), 6 / 30.0, 1e-6);
  const int knee = table.column("knee_r_flexion");
  ASSERT_GE(knee, 0);
  const int address = model->mj->jnt_qposadr[mj_name2id(model->mj.get(), mjOBJ_JOINT, "knee_r_flexion")];
  for (int f = 0; f < 7; ++f) EXPECT_NEAR(table.values(f, knee), motion.qpos(f, address) * 180 / M_PI, 1e-9);
  EXPECT_EQ(table.column("no_such_column"), -1);
}

TEST(StorageFile, ReadsSpaceSeparatedStoWithNotesInItsHeader) {
  const StorageTable table = parseStorageText(
      "Coordinates\nversion=1\nnRows=2\nnColumns=3\n\nUnits are S.I. units (second, meters, Newtons, ...)\n"
      "If the header above contains a line with 'inDegrees', this indicates whether rotational values are in "
      "degrees (yes) or radians (no).\n\nendheader\n\n  time  knee_angle_r  hip_flexion_r \n 0.0 0.5 0.25\n"
      "0.01 0.6 -1e-3\n",
      "ik.sto");
  EXPECT_FALSE(table.in_degrees);
  EXPECT_FALSE(table.declares_units);
  ASSERT_EQ(table.columns, (std::vector<std::string>{"time", "knee_angle_r", "hip_flexion_r"}));
  ASSERT_EQ(table.rows(), 2);
  EXPECT_DOUBLE_EQ(table.values(1, 2), -1e-3);
}

TEST(StorageFile, TabsKeepALabelWithASpaceWhole) {
  const StorageTable table = parseStorageText(kHeader + "time\tknee angle\t\n0\t1\t\n", "t.mot");
  EXPECT_EQ(table.columns, (std::vector<std::string>{"time", "knee angle"}));
}

TEST(StorageFile, MalformedFilesAreOneClearLine) {
  EXPECT_NE(errorOf("time\tknee\n0\t1\n").find("no 'endheader' line"), std::string::npos);
  EXPECT_NE(errorOf(kHeader + "frame\tknee\n0\t1\n").find("bad.mot:5: the first column is 'frame'; expected 'time'"),
            std::string::npos);
  EXPECT_NE(errorOf(kHeader + "time\tknee\tknee\n0\t1\t2\n").find("bad.mot:5: column 'knee' appears twice"),
            std::string::npos);
  EXPECT_NE(errorOf(kHeader + "time\tknee\n0\t1\n0.1\n").find("bad.mot:7: 1 values; expected 2"), std::string::npos);
  EXPECT_NE(errorOf(kHeader + "time\tknee\n0\tx\n").find("bad.mot:6: column 'knee' holds 'x'; expected a finite number"),
            std::string::npos);
  EXPECT_NE(errorOf(kHeader + "time\tknee\n0\tnan\n").find("expected a finite number"), std::string::npos);
  EXPECT_NE(errorOf(kHeader + "time\tknee\n").find("no rows of numbers"), std::string::npos);
  EXPECT_NE(errorOf(kHeader).find("no column labels"), std::string::npos);
  EXPECT_NE(errorOf("nRows=3\nendheader\ntime\tknee\n0\t1\n").find("1 rows but the header says nRows 3"),
            std::string::npos);
  EXPECT_NE(errorOf("nColumns=3\nendheader\ntime\tknee\n0\t1\n").find("2 column labels but the header says nColumns 3"),
            std::string::npos);
  EXPECT_NE(errorOf("nRows=-1\nendheader\ntime\n0\n").find("bad.mot:1: nRows=-1 is not a count"), std::string::npos);
  EXPECT_NE(errorOf("inDegrees=maybe\nendheader\ntime\n0\n").find("inDegrees=maybe; expected yes or no"),
            std::string::npos);
}

TEST(StorageFile, AMissingFileIsAClearError) {
  try {
    readStorageFile("/nonexistent/ik.mot");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/ik.mot: cannot open"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace kinefit::internal
