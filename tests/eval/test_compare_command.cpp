// `kinefit compare` as a library call: a fit against its own .mot export and against known
// changes of it (an offset, a sign, OpenSim's names through the shipped map), and clear errors.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <fstream>
#include <sstream>

#include "eval/synthetic.hpp"
#include "io/motion_export.hpp"
#include "kinefit/error.hpp"
#include "kinefit/evaluation.hpp"
#include "kinefit/outputs.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

constexpr double kDegrees = 180 / M_PI;

// A synthetic motion of the humanoid written as qpos.npy and as joint_angles.mot.
class CompareCommandTest : public test::MujocoFixture {
 protected:
  void SetUp() override {
    test::MujocoFixture::SetUp();
    model_ = test::loadH36m17Model("mjcf/humanoid.xml");
    qpos_ = test::synthesize(*model_, 40, 5).qpos;
    dir_ = test::makeTempDir();
    writeQposNpy(dir_ + "/qpos.npy", qpos_);
    mot_ = motText(*model_, qpos_, 30);
    writeText("fit.mot", mot_);
  }
  void writeText(const std::string& name, const std::string& text) const { std::ofstream(dir_ + "/" + name) << text; }
  int qposOf(const char* joint) const {
    return model_->mj->jnt_qposadr[mj_name2id(model_->mj.get(), mjOBJ_JOINT, joint)];
  }
  CompareCommand against(const std::string& reference) const {
    CompareCommand command;
    command.model = test::repoPath("mjcf/humanoid.xml");
    command.qpos = dir_ + "/qpos.npy";
    command.reference = reference;
    command.json_out = dir_ + "/compare.json";
    return command;
  }
  // Runs the command; returns its JSON and sets *status (and *table, the Markdown).
  nlohmann::json run(const CompareCommand& command, int* status, std::string* table = nullptr) const {
    std::ostringstream out, err;
    *status = runCompare(command, out, err);
    if (table) *table = out.str();
    std::ifstream in(command.json_out);
    return nlohmann::json::parse(in);
  }
  const nlohmann::json& joint(const nlohmann::json& json, const std::string& name) const {
    for (const nlohmann::json& j : json["joints"]) {
      if (j["joint"] == name) return j;
    }
    ADD_FAILURE() << name << " not compared";
    return json;
  }
  std::string errorOf(const CompareCommand& command) const {
    std::ostringstream out, err;
    try {
      runCompare(command, out, err);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }

  std::shared_ptr<const Model> model_;
  QposTrajectory qpos_;
  std::string dir_, mot_;
};

TEST_F(CompareCommandTest, AFitAgreesWithItsOwnMotExport) {
  int status = -1;
  const nlohmann::json json = run(against(dir_ + "/fit.mot"), &status);
  EXPECT_EQ(status, 0);
  EXPECT_EQ(json["frames"], 40);
  ASSERT_GT(json["compared"].get<int>(), 10);  // the joints h36m17 moves; the flat ones are left out
  EXPECT_EQ(json["passed"], json["compared"]);
  for (const nlohmann::json& j : json["joints"]) {
    EXPECT_NEAR(j["r"].get<double>(), 1, 1e-9) << j["joint"];
    EXPECT_LT(j["offset_free_sd_deg"].get<double>(), 1e-8) << j["joint"];
  }
}

TEST_F(CompareCommandTest, AnOffsetIsReportedAndNotJudged) {
  QposTrajectory shifted = qpos_;
  shifted.col(qposOf("knee_r_flexion")).array() -= 10 / kDegrees;
  writeQposNpy(dir_ + "/truth.npy", shifted);
  int status = -1;
  CompareCommand command = against(dir_ + "/truth.npy");
  command.joints = "knee_r_flexion,elbow_l_flexion";
  const nlohmann::json json = run(command, &status);
  EXPECT_EQ(status, 0);
  ASSERT_EQ(json["compared"], 2);
  EXPECT_NEAR(joint(json, "knee_r_flexion")["offset_deg"].get<double>(), 10, 1e-9);
  EXPECT_NEAR(joint(json, "knee_r_flexion")["offset_free_sd_deg"].get<double>(), 0, 1e-9);
  EXPECT_NEAR(joint(json, "elbow_l_flexion")["offset_deg"].get<double>(), 0, 1e-12);
}

TEST_F(CompareCommandTest, OpenSimNamesThroughTheShippedMap) {
  // OpenSim's names for two of the joints, and its adduction for the humanoid's abduction.
  std::string mot = mot_;
  const size_t labels = mot.find("endheader\n") + 10;
  std::string label_line = mot.substr(labels, mot.find('\n', labels) - labels);
  auto rename = [&](const std::string& from, const std::string& to) {
    label_line.replace(label_line.find("\t" + from + "\t"), from.size() + 2, "\t" + to + "\t");
  };
  rename("knee_r_flexion", "knee_angle_r");
  rename("shoulder_r_abduction", "arm_add_r");
  mot.replace(labels, mot.find('\n', labels) - labels, label_line);
  writeText("ik.mot", mot);
  CompareCommand command = against(dir_ + "/ik.mot");
  command.map = test::repoPath("models/opensim_coordinates.csv");
  int status = -1;
  std::string table;
  const nlohmann::json json = run(command, &status, &table);
  EXPECT_EQ(json["compared"], 2) << table;
  EXPECT_NEAR(joint(json, "knee_r_flexion")["r"].get<double>(), 1, 1e-9);
  // Not negated in the file, so the map's sign makes it the mirror image: flagged, and failed.
  EXPECT_NEAR(joint(json, "shoulder_r_abduction")["r"].get<double>(), -1, 1e-9);
  EXPECT_FALSE(joint(json, "shoulder_r_abduction")["pass"].get<bool>());
  EXPECT_EQ(status, 1);
  EXPECT_NE(table.find("opposite sign?"), std::string::npos) << table;
}

TEST_F(CompareCommandTest, ThresholdsDecideThePass) {
  QposTrajectory noisy = qpos_;
  for (Eigen::Index f = 0; f < noisy.rows(); f += 2) noisy(f, qposOf("knee_l_flexion")) += 8 / kDegrees;
  writeQposNpy(dir_ + "/truth.npy", noisy);
  CompareCommand command = against(dir_ + "/truth.npy");
  command.joints = "knee_l_flexion";
  int status = -1;
  nlohmann::json json = run(command, &status);
  // Every other frame 8 deg off: the difference's SD is 4 deg.
  EXPECT_NEAR(joint(json, "knee_l_flexion")["offset_free_sd_deg"].get<double>(), 4, 1e-9);
  EXPECT_EQ(status, 0);
  command.max_sd_deg = 3;
  json = run(command, &status);
  EXPECT_EQ(status, 1);
  EXPECT_FALSE(joint(json, "knee_l_flexion")["pass"].get<bool>());
}

TEST_F(CompareCommandTest, BadInputIsAClearError) {
  writeQposNpy(dir_ + "/short.npy", qpos_.topRows(30));
  EXPECT_NE(errorOf(against(dir_ + "/short.npy")).find("has 40 frames, " + dir_ + "/short.npy has 30"), std::string::npos);
  CompareCommand unknown = against(dir_ + "/fit.mot");
  unknown.joints = "knee_r_flexion,kneee_l";
  EXPECT_NE(errorOf(unknown).find("--joints names 'kneee_l'"), std::string::npos);
  CompareCommand map_for_qpos = against(dir_ + "/qpos.npy");
  map_for_qpos.map = test::repoPath("models/opensim_coordinates.csv");
  EXPECT_NE(errorOf(map_for_qpos).find("--map is for a .mot or .sto reference"), std::string::npos);
  writeText("other.mot", "endheader\ntime\tpelvis_tilt\n0\t1\n");
  EXPECT_NE(errorOf(against(dir_ + "/other.mot")).find("give --map"), std::string::npos);
  CompareCommand bad_r = against(dir_ + "/fit.mot");
  bad_r.min_correlation = 2;
  EXPECT_NE(errorOf(bad_r).find("--min-r must lie in [-1, 1]"), std::string::npos);
  CompareCommand no_reference = against("");
  EXPECT_NE(errorOf(no_reference).find("--reference FILE"), std::string::npos);
}

TEST_F(CompareCommandTest, AFlatReferenceIsJudgedBySdAndAFlatFitFails) {
  QposTrajectory locked = qpos_;
  const int elbow = qposOf("elbow_r_flexion");
  locked.col(elbow).setConstant(qpos_.col(elbow).mean());
  writeQposNpy(dir_ + "/locked.npy", locked);
  CompareCommand flat_reference = against(dir_ + "/locked.npy");
  flat_reference.joints = "elbow_r_flexion";
  flat_reference.max_sd_deg = 90;
  int status = -1;
  nlohmann::json json = run(flat_reference, &status);
  EXPECT_TRUE(joint(json, "elbow_r_flexion")["r"].is_null());
  EXPECT_TRUE(joint(json, "elbow_r_flexion")["pass"].get<bool>());  // the elbow moves less than 90 deg
  EXPECT_EQ(status, 0);
  // The other way round: the fit locked, the reference moving.
  writeQposNpy(dir_ + "/moving.npy", qpos_);
  writeQposNpy(dir_ + "/qpos.npy", locked);
  CompareCommand flat_fit = flat_reference;
  flat_fit.reference = dir_ + "/moving.npy";
  std::string table;
  json = run(flat_fit, &status, &table);
  EXPECT_FALSE(joint(json, "elbow_r_flexion")["pass"].get<bool>());
  EXPECT_EQ(status, 1);
  EXPECT_NE(table.find("| fit flat |"), std::string::npos) << table;
}

TEST_F(CompareCommandTest, TheCommandLineExitsZeroOneAndTwo) {
  const std::string base = test::cliPath() + " compare --model " + test::repoPath("mjcf/humanoid.xml") + " --qpos " +
                           dir_ + "/qpos.npy --quiet --reference ";
  std::string output;
  EXPECT_EQ(test::runCommand(base + dir_ + "/fit.mot", &output), 0) << output;
  EXPECT_NE(output.find("joints pass."), std::string::npos) << output;
  EXPECT_EQ(test::runCommand(base + dir_ + "/fit.mot --max-sd -1", &output), 2) << output;
  EXPECT_EQ(test::runCommand(base + dir_ + "/missing.mot", &output), 2) << output;
  EXPECT_NE(output.find("kinefit: error: " + dir_ + "/missing.mot: cannot open"), std::string::npos) << output;
  QposTrajectory off = qpos_;
  off.col(qposOf("elbow_r_flexion")) *= -1;
  writeQposNpy(dir_ + "/off.npy", off);
  EXPECT_EQ(test::runCommand(base + dir_ + "/off.npy --joints elbow_r_flexion", &output), 1) << output;
}

}  // namespace
}  // namespace kinefit::internal
