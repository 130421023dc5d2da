// `kinefit validate` as a library call (src/validate.hpp).
#include <mujoco/mujoco.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "kinefit/error.hpp"
#include "io/qpos_file.hpp"
#include "kinefit/keypoints.hpp"
#include "model/layout.hpp"
#include "model/model.hpp"
#include "util/npy.hpp"
#include "physics/physics_checks.hpp"
#include "test_support.hpp"
#include "validate_command.hpp"

namespace kinefit::internal {
namespace {
using cli::runValidate;
using cli::ValidateCommand;

nlohmann::json readJson(const std::string& path) {
  std::ifstream file(path);
  return nlohmann::json::parse(file);
}

class ValidateTest : public test::MujocoFixture {
 protected:
  void SetUp() override {
    test::MujocoFixture::SetUp();
    const std::string path = test::repoPath("mjcf/scene.xml");
    scene_ = modelWithoutLayout(loadMjcf(path), path);
    dir_ = test::makeTempDir();
  }

  const mjModel* mj() const { return scene_->mj.get(); }
  int qposOf(const char* joint) const { return mj()->jnt_qposadr[mj_name2id(mj(), mjOBJ_JOINT, joint)]; }

  QposTrajectory rest(int frames) const {
    QposTrajectory q(frames, mj()->nq);
    for (int f = 0; f < frames; ++f) {
      for (int i = 0; i < mj()->nq; ++i) q(f, i) = mj()->qpos0[i];
    }
    return q;
  }

  std::string writeCsv(const std::string& name, const QposTrajectory& q) const {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path) << qposCsv(*scene_, q, 30);
    return path;
  }

  ValidateCommand command(const std::string& qpos) const {
    ValidateCommand c;
    c.model = test::repoPath("mjcf/scene.xml");
    c.qpos = qpos;
    c.out = dir_ + "/report";
    return c;
  }

  std::shared_ptr<const Model> scene_;
  std::string dir_;
};

TEST_F(ValidateTest, StandingRestPosePasses) {
  const ValidateCommand c = command(writeCsv("rest.csv", rest(20)));
  std::ostringstream out, err;
  EXPECT_EQ(runValidate(c, out, err), 0) << out.str();
  EXPECT_NE(out.str().find("all 6 checks pass"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("floor_penetration"), std::string::npos);
  const nlohmann::json report = readJson(dir_ + "/report/validation.json");
  EXPECT_TRUE(report["pass"].get<bool>());
  EXPECT_EQ(report["frames"].get<int>(), 20);
  EXPECT_EQ(report["per_frame"]["floor_penetration_m"].size(), 20u);
  EXPECT_EQ(report["per_frame"]["foot_contacts"][0].size(), 8u);  // every foot geom of the rest pose
  EXPECT_TRUE(report["per_frame"]["jitter_m_s2"][0].is_null());  // undefined at the first frame
}

TEST_F(ValidateTest, JointOutsideItsRangeFailsNamingJointAndFrame) {
  QposTrajectory q = rest(10);
  q(7, qposOf("elbow_l_flexion")) = 2.9;  // range -5 .. 150 deg
  const ValidateCommand c = command(writeCsv("bent.csv", q));
  std::ostringstream out, err;
  EXPECT_EQ(runValidate(c, out, err), 1) << out.str();
  EXPECT_NE(out.str().find("FAIL joint_range"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("at frame 7 (elbow_l_flexion)"), std::string::npos) << out.str();
  const nlohmann::json report = readJson(dir_ + "/report/validation.json");
  EXPECT_FALSE(report["pass"].get<bool>());
  EXPECT_EQ(report["per_frame"]["margin_joint"][7], "elbow_l_flexion");
}

TEST_F(ValidateTest, QposFileWithTheWrongColumnCountIsRefused) {
  const std::string path = dir_ + "/short.csv";
  {
    std::ofstream file(path);
    file << "frame,time";
    for (int i = 0; i < mj()->nq - 1; ++i) file << ",q" << i;
    file << "\n0,0";
    for (int i = 0; i < mj()->nq - 1; ++i) file << ",0";
    file << "\n";
  }
  const std::string message = errorOf([&] {
    std::ostringstream out, err;
    runValidate(command(path), out, err);
  });
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find("short.csv:1: has 49 qpos columns"), std::string::npos) << message;
  EXPECT_NE(message.find("has nq 50"), std::string::npos) << message;
}

TEST_F(ValidateTest, NpyOfTheWrongShapeIsRefused) {
  const std::string path = dir_ + "/wide.npy";
  writeNpy(path, {3, 52}, std::vector<double>(3 * 52, 0.0));
  const std::string message = errorOf([&] {
    std::ostringstream out, err;
    runValidate(command(path), out, err);
  });
  EXPECT_NE(message.find("shape (3 x 52) has 52 columns"), std::string::npos) << message;
  EXPECT_NE(message.find("has nq 50"), std::string::npos) << message;
}

TEST_F(ValidateTest, NpyTrajectoryIsCheckedLikeCsv) {
  QposTrajectory q = rest(5);
  q(2, 2) -= 0.03;  // 3 cm into the floor: fails the 10 mm limit
  const std::string path = dir_ + "/sunk.npy";
  writeNpy(path, {5, static_cast<size_t>(mj()->nq)}, std::vector<double>(q.data(), q.data() + q.size()));
  std::ostringstream out, err;
  EXPECT_EQ(runValidate(command(path), out, err), 1);
  EXPECT_NE(out.str().find("FAIL floor_penetration: worst 30.000 mm at frame 2"), std::string::npos) << out.str();
}

TEST_F(ValidateTest, ColumnsAreMatchedByName) {
  // The same trajectory with two columns swapped in header and rows reads identically.
  QposTrajectory q = rest(3);
  q(1, qposOf("knee_r_flexion")) = -0.5;  // out of range
  std::string text = qposCsv(*scene_, q, 30);
  std::vector<std::string> lines;
  std::stringstream stream(text);
  for (std::string line; std::getline(stream, line);) {
    std::vector<std::string> cells;
    std::stringstream cs(line);
    for (std::string cell; std::getline(cs, cell, ',');) cells.push_back(cell);
    std::swap(cells[2 + qposOf("knee_r_flexion")], cells[2 + qposOf("knee_l_flexion")]);
    std::string joined;
    for (size_t i = 0; i < cells.size(); ++i) joined += (i ? "," : "") + cells[i];
    lines.push_back(joined);
  }
  const std::string path = dir_ + "/swapped.csv";
  {
    std::ofstream file(path);
    for (const std::string& line : lines) file << line << "\n";
  }
  std::ostringstream out, err;
  EXPECT_EQ(runValidate(command(path), out, err), 1);
  EXPECT_NE(out.str().find("(knee_r_flexion)"), std::string::npos) << out.str();
}

TEST_F(ValidateTest, HumanoidWithoutFloorIsCheckedAgainstZeroOrTheGivenHeight) {
  const std::string path = writeCsv("rest.csv", rest(4));
  ValidateCommand c = command(path);
  c.model = test::repoPath("mjcf/humanoid.xml");
  std::ostringstream out, err;
  EXPECT_EQ(runValidate(c, out, err), 0) << out.str();
  EXPECT_NE(out.str().find("horizontal plane at z = 0.0000 m"), std::string::npos) << out.str();
  c.ground = "0.05";  // the floor 5 cm up: the feet are 50 mm into it
  std::ostringstream out2;
  EXPECT_EQ(runValidate(c, out2, err), 1);
  EXPECT_NE(out2.str().find("FAIL floor_penetration: worst 50.000 mm"), std::string::npos) << out2.str();
  c.ground = "none";
  std::ostringstream out3;
  EXPECT_EQ(runValidate(c, out3, err), 0);
  EXPECT_EQ(out3.str().find("floor_penetration"), std::string::npos) << out3.str();
}

TEST_F(ValidateTest, KeypointsAddTheLinkAngleCheck) {
  const auto model = test::loadH36m17Model("mjcf/scene.xml");
  const QposTrajectory q = rest(4);
  std::unique_ptr<mjData, void (*)(mjData*)> d(mj_makeData(mj()), mj_deleteData);
  mj_kinematics(mj(), d.get());
  KeypointSequence keypoints;
  keypoints.frames = 4;
  keypoints.keypoints = static_cast<int>(model->layout.keypoints.size());
  keypoints.xyz.resize(static_cast<size_t>(4 * keypoints.keypoints * 3));
  for (int f = 0; f < 4; ++f) {
    for (int k = 0; k < keypoints.keypoints; ++k) {
      // In millimetres: the unit must not matter for directions.
      keypoints.point(f, k) = 1000 * Eigen::Map<const Eigen::Vector3d>(d->site_xpos + 3 * model->keypoint_site[k]);
    }
  }
  const std::string keypoint_path = dir_ + "/keypoints.csv";
  writeKeypoints(keypoint_path, keypoints, model->layout.keypoints);
  ValidateCommand c = command(writeCsv("rest.csv", q));
  c.keypoints = keypoint_path;
  std::ostringstream out, err;
  EXPECT_EQ(runValidate(c, out, err), 0) << out.str();
  EXPECT_NE(out.str().find("link_angle"), std::string::npos) << out.str();
  const nlohmann::json report = readJson(dir_ + "/report/validation.json");
  EXPECT_NEAR(report["per_frame"]["link_angle_rad"][0].get<double>(), 0, 1e-6);

  // Keypoints of another length are refused.
  keypoints.frames = 3;
  keypoints.xyz.resize(static_cast<size_t>(3 * keypoints.keypoints * 3));
  writeKeypoints(keypoint_path, keypoints, model->layout.keypoints);
  EXPECT_NE(errorOf([&] { runValidate(c, out, err); }).find("has 3 frames"), std::string::npos);
}

TEST_F(ValidateTest, ReportGoesToAGivenJsonFileOrNextToTheQpos) {
  const std::string qpos = writeCsv("rest.csv", rest(3));
  ValidateCommand c = command(qpos);
  c.out = dir_ + "/nested/check.json";
  std::ostringstream out, err;
  runValidate(c, out, err);
  EXPECT_TRUE(std::filesystem::is_regular_file(c.out));
  c.out.clear();
  runValidate(c, out, err);
  EXPECT_TRUE(std::filesystem::is_regular_file(dir_ + "/validation.json"));
}

TEST_F(ValidateTest, MissingQposFileIsAnError) {
  const std::string message = errorOf([&] {
    std::ostringstream out, err;
    runValidate(command(dir_ + "/absent.csv"), out, err);
  });
  EXPECT_NE(message.find("absent.csv: no such file (expected a qpos .csv or .npy)"), std::string::npos) << message;
}

TEST_F(ValidateTest, NonNumericCellNamesItsLine) {
  std::string text = qposCsv(*scene_, rest(3), 30);
  const size_t third_line = text.find('\n', text.find('\n') + 1) + 1;
  text.replace(text.find(',', text.find(',', third_line) + 1) + 1, 1, "x");
  const std::string path = dir_ + "/bad.csv";
  std::ofstream(path) << text;
  const std::string message = errorOf([&] {
    std::ostringstream out, err;
    runValidate(command(path), out, err);
  });
  EXPECT_NE(message.find("bad.csv:3"), std::string::npos) << message;
}

}  // namespace
}  // namespace kinefit::internal
