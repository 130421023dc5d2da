// compare's --map files: the shipped OpenSim map against the humanoid, and one clear line for
// every bad map.
#include "io/coordinate_map.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "kinefit/error.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

class CoordinateMapTest : public test::MujocoFixture {
 protected:
  std::shared_ptr<const Model> humanoid() const { return test::loadH36m17Model("mjcf/humanoid.xml"); }
  std::string write(const std::string& text) const {
    const std::string path = test::makeTempDir() + "/map.csv";
    std::ofstream(path) << text;
    return path;
  }
  std::string errorOf(const std::string& text) const {
    const std::string path = write(text);
    try {
      readCoordinateMap(path, *humanoid());
    } catch (const Error& e) {
      return std::string(e.what()).substr(path.size());
    }
    return "";
  }
};

TEST_F(CoordinateMapTest, TheShippedOpenSimMapNamesHingeJointsOfTheHumanoid) {
  const auto model = humanoid();
  const std::vector<CoordinateMatch> map = readCoordinateMap(test::repoPath("models/opensim_coordinates.csv"), *model);
  ASSERT_EQ(map.size(), 16u);
  for (const CoordinateMatch& match : map) {
    const int id = mj_name2id(model->mj.get(), mjOBJ_JOINT, match.joint.c_str());
    ASSERT_GE(id, 0) << match.joint;
    EXPECT_EQ(match.qpos, model->mj->jnt_qposadr[id]);
  }
  EXPECT_EQ(map[2].reference, "knee_angle_r");
  EXPECT_EQ(map[2].joint, "knee_r_flexion");
  EXPECT_EQ(map[2].sign, 1);
  EXPECT_EQ(map[6].reference, "arm_add_r");
  EXPECT_EQ(map[6].sign, -1);  // OpenSim counts adduction, the humanoid abduction
}

TEST_F(CoordinateMapTest, CommentsBlankLinesAndTheDefaultSign) {
  const auto model = humanoid();
  const std::vector<CoordinateMatch> map =
      readCoordinateMap(write("# header\n\nknee_angle_r, knee_r_flexion  # knee\nelbow,elbow_l_flexion,-1\n"), *model);
  ASSERT_EQ(map.size(), 2u);
  EXPECT_EQ(map[0].joint, "knee_r_flexion");
  EXPECT_EQ(map[0].sign, 1);
  EXPECT_EQ(map[1].reference, "elbow");
  EXPECT_EQ(map[1].sign, -1);
}

TEST_F(CoordinateMapTest, BadMapsAreOneClearLine) {
  EXPECT_EQ(errorOf("knee,no_such_joint\n"), ":1: model kinefit_humanoid has no joint 'no_such_joint'");
  EXPECT_EQ(errorOf("# c\nroot,root\n"), ":2: joint 'root' of model kinefit_humanoid is not a hinge; compare takes hinge joints");
  EXPECT_EQ(errorOf("knee,knee_r_flexion,2\n"), ":1: sign '2'; expected 1 or -1");
  EXPECT_EQ(errorOf("knee,knee_r_flexion\nknee,knee_l_flexion\n"), ":2: 'knee' is mapped already (line 1)");
  EXPECT_EQ(errorOf("a,knee_r_flexion\nb,knee_r_flexion\n"), ":2: joint 'knee_r_flexion' is mapped already (line 1)");
  EXPECT_EQ(errorOf("knee_r_flexion\n"), ":1: expected 'reference,joint' or 'reference,joint,sign', got 'knee_r_flexion'");
  EXPECT_EQ(errorOf("# only a comment\n"), ": no 'reference,joint[,sign]' line");
  EXPECT_THROW(readCoordinateMap("/nonexistent/map.csv", *humanoid()), Error);
}

TEST_F(CoordinateMapTest, JointsMatchByNameWithoutAMap) {
  const auto model = humanoid();
  const std::vector<CoordinateMatch> matches =
      matchJointsByName(*model, {"time", "elbow_r_flexion", "root_tx", "knee_l_flexion"});
  ASSERT_EQ(matches.size(), 2u);
  EXPECT_EQ(matches[0].joint, "elbow_r_flexion");  // MuJoCo's joint order, not the labels'
  EXPECT_EQ(matches[1].joint, "knee_l_flexion");
}

}  // namespace
}  // namespace kinefit::internal
