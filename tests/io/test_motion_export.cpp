// Motion exports: the .mot header and angles, body poses two ways, velocities exact for constant
// rates, and a keyframe that reads back bit for bit (with tinyxml2 and with MuJoCo).
#include <tinyxml2.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "kinefit/error.hpp"
#include "model/layout.hpp"
#include "io/motion_export.hpp"
#include "model/so3.hpp"
#include "eval/synthetic.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

constexpr double kExact = 1e-9;  // velocities of constant-rate motions are exact up to rounding

std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> splitCells(const std::string& line, char separator) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, separator)) cells.push_back(cell);
  return cells;
}

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class MotionExportTest : public test::MujocoFixture {
 protected:
  void SetUp() override {
    test::MujocoFixture::SetUp();
    model = test::loadH36m17Model("mjcf/humanoid.xml");
  }

  // frames x nq, every row the rest pose.
  QposTrajectory restTrajectory(int frames) const {
    const mjModel* m = model->mj.get();
    QposTrajectory qpos(frames, m->nq);
    for (int f = 0; f < frames; ++f) qpos.row(f) = Eigen::Map<const Eigen::RowVectorXd>(m->qpos0, m->nq);
    return qpos;
  }

  const ScalarJoint& joint(const std::string& name) const {
    const int id = mj_name2id(model->mj.get(), mjOBJ_JOINT, name.c_str());
    for (const ScalarJoint& sj : model->scalar_joints) {
      if (sj.joint == id) return sj;
    }
    throw Error("no joint " + name);
  }

  int body(const std::string& name) const { return mj_name2id(model->mj.get(), mjOBJ_BODY, name.c_str()); }

  std::shared_ptr<const Model> model;
};

TEST(CardanXyz, RoundTripsRandomRotationsAndGimbalLock) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Matrix3d r = expQuaternion(Eigen::Vector3d(angle(rng), angle(rng), angle(rng))).toRotationMatrix();
    const Eigen::Vector3d abc = cardanXyz(r);
    EXPECT_LE(std::abs(abc.y()), M_PI / 2);
    EXPECT_LT((rotationFromCardanXyz(abc) - r).norm(), 1e-12);
  }
  for (double b : {M_PI / 2, -M_PI / 2}) {
    const Eigen::Matrix3d r = rotationFromCardanXyz(Eigen::Vector3d(0.3, b, -0.5));
    const Eigen::Vector3d abc = cardanXyz(r);
    EXPECT_EQ(abc.z(), 0.0);
    EXPECT_LT((rotationFromCardanXyz(abc) - r).norm(), 1e-12);
  }
}

TEST(CardanXyz, AnglesOfSingleAxisRotationsAreThoseAngles) {
  const Eigen::Vector3d abc(0.1, -0.2, 0.3);
  EXPECT_LT((cardanXyz(rotationFromCardanXyz(abc)) - abc).norm(), 1e-14);
  EXPECT_NEAR(cardanXyz(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix()).z(), 0.4, 1e-15);
}

TEST_F(MotionExportTest, MotHasOpenSimHeaderAndOneColumnPerCoordinate) {
  const SyntheticMotion motion = test::synthesize(*model, 5);
  const std::vector<std::string> lines = splitLines(motText(*model, motion.qpos, 25.0, "baseball"));
  ASSERT_GE(lines.size(), 7u + 5u);
  EXPECT_EQ(lines[0], "baseball");
  EXPECT_EQ(lines[1], "version=1");
  EXPECT_EQ(lines[2], "nRows=5");
  const size_t columns = 1 + 6 + model->scalar_joints.size();
  EXPECT_EQ(lines[3], "nColumns=" + std::to_string(columns));
  EXPECT_EQ(lines[4], "inDegrees=yes");
  EXPECT_EQ(lines[5], "endheader");
  const std::vector<std::string> header = splitCells(lines[6], '\t');
  ASSERT_EQ(header.size(), columns);
  EXPECT_EQ(header[0], "time");
  EXPECT_EQ(header[1], "root_tx");
  EXPECT_EQ(header[4], "root_rx");
  EXPECT_EQ(header[6], "root_rz");
  EXPECT_EQ(header[7], "lumbar_flexion");
  EXPECT_EQ(lines.size(), 7u + 5u);

  // Row 3: time, translation in metres, hinges in degrees, root rotation from the Cardan angles.
  const std::vector<std::string> row = splitCells(lines[7 + 3], '\t');
  ASSERT_EQ(row.size(), columns);
  EXPECT_NEAR(std::stod(row[0]), 3 / 25.0, 1e-6);
  EXPECT_NEAR(std::stod(row[3]), motion.qpos(3, model->root_qpos + 2), 1e-11);
  for (size_t j = 0; j < model->scalar_joints.size(); ++j) {
    EXPECT_NEAR(std::stod(row[7 + j]), motion.qpos(3, model->scalar_joints[j].qpos) * 180 / M_PI, 1e-9) << header[7 + j];
  }
  const Eigen::Vector3d angles(std::stod(row[4]), std::stod(row[5]), std::stod(row[6]));
  const Eigen::Matrix3d expected = quaternionFromWxyz(motion.qpos.row(3).data() + model->root_qpos + 3).toRotationMatrix();
  EXPECT_LT((rotationFromCardanXyz(angles * M_PI / 180) - expected).norm(), 1e-9);
}

TEST_F(MotionExportTest, MotRootYawIsContinuousOverTwoTurns) {
  const int frames = 100;
  QposTrajectory qpos = restTrajectory(frames);
  for (int f = 0; f < frames; ++f) {
    quaternionToWxyz(expQuaternion(Eigen::Vector3d(0, 0, 4 * M_PI * f / (frames - 1))), qpos.row(f).data() + 3);
  }
  const std::vector<std::string> lines = splitLines(motText(*model, qpos, 30));
  double previous = 0;
  for (int f = 0; f < frames; ++f) {
    const double rz = std::stod(splitCells(lines[7 + f], '\t')[6]);
    if (f > 0) EXPECT_NEAR(rz - previous, 720.0 / (frames - 1), 1e-8) << "frame " << f;
    previous = rz;
  }
  EXPECT_NEAR(previous, 720.0, 1e-8);
}

TEST_F(MotionExportTest, GlobalPoseIsParentGlobalPoseComposedWithLocalPose) {
  const SyntheticMotion motion = test::synthesize(*model, 4);
  const BodyTrajectory poses = bodyTrajectory(*model, motion.qpos);
  const mjModel* m = model->mj.get();
  for (int f = 0; f < poses.frames; ++f) {
    for (int b = 1; b < m->nbody; ++b) {
      Eigen::Vector3d p;
      Eigen::Matrix3d r;
      localPose(*model, poses, f, b, &p, &r);
      const int parent = m->body_parentid[b];
      EXPECT_LT((poses.bodyRotation(f, parent) * r - poses.bodyRotation(f, b)).norm(), 1e-12);
      EXPECT_LT((poses.bodyPosition(f, parent) + poses.bodyRotation(f, parent) * p - poses.bodyPosition(f, b)).norm(),
                1e-12);
    }
  }
  EXPECT_THROW(localPose(*model, poses, 4, 1, nullptr, nullptr), Error);
  EXPECT_THROW(localPose(*model, poses, 0, 0, nullptr, nullptr), Error);
}

TEST_F(MotionExportTest, PosesCsvHasOneRowPerFrameAndBodyWithMatchingQuaternionAndMatrix) {
  const SyntheticMotion motion = test::synthesize(*model, 3);
  const BodyTrajectory poses = bodyTrajectory(*model, motion.qpos);
  const mjModel* m = model->mj.get();
  for (PoseFrame frame : {PoseFrame::Global, PoseFrame::Local}) {
    const std::vector<std::string> lines = splitLines(bodyPosesCsv(*model, poses, 30, frame));
    ASSERT_EQ(lines.size(), 1u + 3u * (m->nbody - 1));
    EXPECT_EQ(lines[0], "frame,time,body,parent,px,py,pz,qw,qx,qy,qz,r00,r01,r02,r10,r11,r12,r20,r21,r22");
    for (size_t i = 1; i < lines.size(); ++i) {
      const std::vector<std::string> cells = splitCells(lines[i], ',');
      ASSERT_EQ(cells.size(), 20u);
      const int f = std::stoi(cells[0]);
      const int b = mj_name2id(m, mjOBJ_BODY, cells[2].c_str());
      ASSERT_GE(b, 1) << cells[2];
      Eigen::Vector3d p = poses.bodyPosition(f, b);
      Eigen::Matrix3d r = poses.bodyRotation(f, b);
      if (frame == PoseFrame::Local) localPose(*model, poses, f, b, &p, &r);
      const Eigen::Quaterniond q(std::stod(cells[7]), std::stod(cells[8]), std::stod(cells[9]), std::stod(cells[10]));
      EXPECT_NEAR(q.norm(), 1.0, 1e-11);
      EXPECT_LT((q.toRotationMatrix() - r).norm(), 1e-10);
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(std::stod(cells[4 + k]), p[k], 1e-11);
      for (int k = 0; k < 9; ++k) EXPECT_NEAR(std::stod(cells[11 + k]), r(k / 3, k % 3), 1e-11);
    }
  }
}

TEST_F(MotionExportTest, HingeAtConstantRateGivesThatAngularVelocityAtEveryFrameIncludingTheEnds) {
  const double rate = 0.7, fps = 30;
  const int frames = 40;
  const ScalarJoint& knee = joint("knee_r_flexion");
  QposTrajectory qpos = restTrajectory(frames);
  for (int f = 0; f < frames; ++f) qpos(f, knee.qpos) = 0.2 + rate * f / fps;
  const BodyVelocities v = bodyVelocities(*model, bodyTrajectory(*model, qpos), fps);
  const mjModel* m = model->mj.get();
  const int shank = body("shank_r");
  const Eigen::Vector3d axis = Eigen::Map<const Eigen::Vector3d>(m->jnt_axis + 3 * knee.joint);
  const BodyTrajectory poses = bodyTrajectory(*model, qpos);
  for (int f = 0; f < frames; ++f) {
    const size_t i = static_cast<size_t>(f) * v.bodies + shank;
    EXPECT_LT((v.omega_joint[i] - rate * axis).norm(), kExact) << "frame " << f;
    EXPECT_LT((v.omega_body[i] - rate * axis).norm(), kExact) << "frame " << f;
    EXPECT_LT((v.omega_world[i] - rate * poses.bodyRotation(f, shank) * axis).norm(), kExact) << "frame " << f;
    // The thigh does not turn.
    EXPECT_LT(v.omega_world[static_cast<size_t>(f) * v.bodies + body("thigh_r")].norm(), kExact);
  }
}

TEST_F(MotionExportTest, RootTurningAndMovingAtConstantRatesGivesExactVelocities) {
  const double fps = 50;
  const int frames = 25;
  const Eigen::Vector3d omega(0.3, -1.1, 2.0);     // world frame [rad/s]
  const Eigen::Vector3d velocity(0.5, 0.2, -0.1);  // [m/s]
  const Eigen::Quaterniond start = expQuaternion(Eigen::Vector3d(0.2, 0.4, -0.3));
  QposTrajectory qpos = restTrajectory(frames);
  for (int f = 0; f < frames; ++f) {
    const double t = f / fps;
    quaternionToWxyz(expQuaternion(omega * t) * start, qpos.row(f).data() + 3);
    for (int k = 0; k < 3; ++k) qpos(f, k) += velocity[k] * t;
  }
  const BodyTrajectory poses = bodyTrajectory(*model, qpos);
  const BodyVelocities v = bodyVelocities(*model, poses, fps);
  const int pelvis = model->root_body, thorax = body("thorax");
  for (int f = 0; f < frames; ++f) {
    const size_t root = static_cast<size_t>(f) * v.bodies + pelvis;
    EXPECT_LT((v.omega_world[root] - omega).norm(), kExact) << "frame " << f;
    EXPECT_LT((v.omega_body[root] - poses.bodyRotation(f, pelvis).transpose() * omega).norm(), kExact);
    EXPECT_LT((v.linear[root] - velocity).norm(), kExact) << "frame " << f;
    // The trunk rides along rigidly: same angular velocity, no motion relative to its parent.
    const size_t trunk = static_cast<size_t>(f) * v.bodies + thorax;
    EXPECT_LT((v.omega_world[trunk] - omega).norm(), kExact);
    EXPECT_LT(v.omega_joint[trunk].norm(), kExact);
  }
}

TEST_F(MotionExportTest, SiteVelocityOfATranslatingBodyIsTheTranslationVelocity) {
  const double fps = 20;
  QposTrajectory qpos = restTrajectory(6);
  for (int f = 0; f < 6; ++f) qpos(f, 0) += 0.4 * f / fps;
  const BodyVelocities v = bodyVelocities(*model, bodyTrajectory(*model, qpos), fps);
  for (int f = 0; f < 6; ++f) {
    for (int s = 0; s < v.sites; ++s) {
      EXPECT_LT((v.site_linear[static_cast<size_t>(f) * v.sites + s] - Eigen::Vector3d(0.4, 0, 0)).norm(), kExact);
    }
  }
  const std::vector<std::string> lines = splitLines(siteVelocitiesCsv(*model, v, fps));
  EXPECT_EQ(lines[0], "frame,time,site,body,vx,vy,vz");
  EXPECT_EQ(lines.size(), 1u + 6u * v.sites);
  const std::vector<std::string> body_lines = splitLines(bodyVelocitiesCsv(*model, v, fps));
  EXPECT_EQ(body_lines[0], "frame,time,body,wx,wy,wz,bwx,bwy,bwz,jwx,jwy,jwz,vx,vy,vz");
  EXPECT_EQ(body_lines.size(), 1u + 6u * (v.bodies - 1));
  EXPECT_EQ(splitCells(body_lines[1], ',').size(), 15u);
}

TEST(Velocity, SingleFrameGivesZerosAndBadFpsIsAnError) {
  EXPECT_EQ(angularVelocity({Eigen::Matrix3d::Identity()}, 30)[0], Eigen::Vector3d::Zero());
  EXPECT_EQ(linearVelocity({Eigen::Vector3d::Ones()}, 30)[0], Eigen::Vector3d::Zero());
  EXPECT_THROW(linearVelocity({Eigen::Vector3d::Ones()}, 0), Error);
  EXPECT_THROW(angularVelocity({Eigen::Matrix3d::Identity()}, -5), Error);
}

TEST_F(MotionExportTest, KeyframeReadsBackBitForBitWithTinyxml2) {
  const SyntheticMotion motion = test::synthesize(*model, 8);
  const int frame = 5;
  const std::string xml = keyframeXml(*model, motion.qpos, frame);
  tinyxml2::XMLDocument document;
  ASSERT_EQ(document.Parse(xml.c_str()), tinyxml2::XML_SUCCESS);
  const tinyxml2::XMLElement* root = document.RootElement();
  ASSERT_STREQ(root->Name(), "mujoco");
  const tinyxml2::XMLElement* key = root->FirstChildElement("keyframe")->FirstChildElement("key");
  ASSERT_NE(key, nullptr);
  EXPECT_STREQ(key->Attribute("name"), "frame_5");
  std::istringstream values(key->Attribute("qpos"));
  std::vector<double> qpos;
  for (std::string token; values >> token;) qpos.push_back(std::strtod(token.c_str(), nullptr));
  ASSERT_EQ(qpos.size(), static_cast<size_t>(model->mj->nq));
  for (size_t k = 0; k < qpos.size(); ++k) EXPECT_EQ(qpos[k], motion.qpos(frame, k)) << "qpos[" << k << "]";
}

TEST_F(MotionExportTest, KeyframeIncludedInTheModelIsTheSameQposInMujoco) {
  const SyntheticMotion motion = test::synthesize(*model, 3);
  const std::string dir = test::makeTempDir();
  std::filesystem::copy_file(test::repoPath("mjcf/humanoid.xml"), dir + "/humanoid.xml");
  std::ofstream(dir + "/key.xml") << keyframeXml(*model, motion.qpos, 2);
  std::ofstream(dir + "/with_key.xml")
      << "<mujoco model=\"k\"><include file=\"humanoid.xml\"/><include file=\"key.xml\"/></mujoco>\n";
  const std::shared_ptr<const mjModel> m = loadMjcf(dir + "/with_key.xml");
  const int key = mj_name2id(m.get(), mjOBJ_KEY, "frame_2");
  ASSERT_GE(key, 0);
  mjData* d = mj_makeData(m.get());
  mj_resetDataKeyframe(m.get(), d, key);
  for (int k = 0; k < m->nq; ++k) EXPECT_EQ(d->qpos[k], motion.qpos(2, k)) << "qpos[" << k << "]";
  mj_deleteData(d);
}

TEST_F(MotionExportTest, BadFrameOrShapeIsAClearError) {
  const QposTrajectory qpos = restTrajectory(3);
  try {
    keyframeXml(*model, qpos, 3);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("outside the trajectory's frames 0..2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(keyframeXml(*model, qpos, -1), Error);
  const QposTrajectory narrow(3, 7);
  EXPECT_THROW(motText(*model, narrow, 30), Error);
  EXPECT_THROW(bodyTrajectory(*model, narrow), Error);
  EXPECT_THROW(motText(*model, qpos, 0), Error);
  EXPECT_THROW(bodyTrajectory(*model, QposTrajectory(0, model->mj->nq)), Error);
}

TEST_F(MotionExportTest, WriteMotionExportsWritesEveryFileOrNoneOnABadKeyframe) {
  const QposTrajectory qpos = restTrajectory(4);
  const std::string dir = test::makeTempDir() + "/out";
  ExportOptions options;
  options.mot = options.poses = options.velocities = true;
  options.keyframe = 9;
  EXPECT_THROW(writeMotionExports(dir, *model, qpos, 30, options), Error);
  EXPECT_FALSE(std::filesystem::exists(dir + "/joint_angles.mot"));
  options.keyframe = 1;
  writeMotionExports(dir, *model, qpos, 30, options);
  for (const char* name : {"joint_angles.mot", "body_poses_global.csv", "body_poses_local.csv",
                           "body_velocities.csv", "site_velocities.csv", "keyframe_1.xml"}) {
    EXPECT_TRUE(std::filesystem::is_regular_file(dir + "/" + name)) << name;
  }
  EXPECT_EQ(readText(dir + "/keyframe_1.xml"), keyframeXml(*model, qpos, 1));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator()), 6);
}

}  // namespace
}  // namespace kinefit::internal
