// Properties of the shipped MJCF humanoid (mjcf/humanoid.xml) and its floor scene (mjcf/scene.xml):
// names, sizes, proportions, joint conventions, symmetry and contacts. Raw MuJoCo C API only.
#include <mujoco/mujoco.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "test_support.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kExact = 1e-9;  // [m] or [rad]; for quantities that are exact by construction

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

ModelPtr loadModel(const std::string& relative) {
  char error[1000] = "";
  const std::string path = kinefit::internal::test::repoPath(relative);
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof error);
  EXPECT_NE(m, nullptr) << "cannot load " << path << ": " << error;
  return ModelPtr(m);
}

const std::vector<std::string> kBodies = {
    "pelvis",     "lumbar",     "thorax",    "neck",      "head",      "clavicle_r", "clavicle_l",
    "upperarm_r", "upperarm_l", "forearm_r", "forearm_l", "hand_r",    "hand_l",     "thigh_r",
    "thigh_l",    "shank_r",    "shank_l",   "foot_r",    "foot_l",    "sole_r",     "sole_l",
    "toes_r",     "toes_l"};

const std::vector<std::string> kSites = {
    "pelvis",  "hip_r",   "knee_r",      "ankle_r",     "heel_r",     "big_toe_r",  "small_toe_r",
    "hip_l",   "knee_l",  "ankle_l",     "heel_l",      "big_toe_l",  "small_toe_l", "spine",
    "thorax",  "neck",    "nose",        "eye_r",       "eye_l",      "ear_r",      "ear_l",
    "head_top", "shoulder_r", "shoulder_l", "elbow_r",  "elbow_l",    "wrist_r",    "wrist_l",
    "hand_r",  "hand_l",  "finger_r",    "finger_l"};

// Joint-centre sites and the body whose origin (joint pivot) they must sit at.
const std::vector<std::pair<std::string, std::string>> kJointCentreSites = {
    {"pelvis", "pelvis"},         {"hip_r", "thigh_r"},       {"hip_l", "thigh_l"},
    {"knee_r", "shank_r"},        {"knee_l", "shank_l"},      {"ankle_r", "foot_r"},
    {"ankle_l", "foot_l"},        {"shoulder_r", "upperarm_r"}, {"shoulder_l", "upperarm_l"},
    {"elbow_r", "forearm_r"},     {"elbow_l", "forearm_l"},   {"wrist_r", "hand_r"},
    {"wrist_l", "hand_l"}};

// Every geom of the soles touches the floor at rest: heel spheres, sole capsules, toe capsules.
const std::vector<std::string> kFloorContactGeoms = {
    "heel_r_geom", "heel_l_geom", "sole_r_medial_geom", "sole_l_medial_geom", "sole_r_lateral_geom",
    "sole_l_lateral_geom", "toe_r_geom", "toe_l_geom"};

// The name with its side swapped ("knee_r" <-> "knee_l", "shoulder_r_flexion" <-> ...); empty if
// the name has no side.
std::string mirrorName(const std::string& name) {
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"_r", "_l"}, {"_l", "_r"}}) {
    if (name.size() >= 2 && name.compare(name.size() - 2, 2, from) == 0)
      return name.substr(0, name.size() - 2) + to;
    const size_t mid = name.find(from + "_");
    if (mid != std::string::npos) return name.substr(0, mid) + to + name.substr(mid + 2);
  }
  return "";
}

class HumanoidModel : public kinefit::internal::test::MujocoFixture {
 protected:
  void SetUp() override {
    MujocoFixture::SetUp();
    model_ = loadModel("mjcf/humanoid.xml");
    ASSERT_NE(model_, nullptr);
    data_ = DataPtr(mj_makeData(model_.get()));
    ASSERT_NE(data_, nullptr);
    m = model_.get();
    d = data_.get();
    mj_kinematics(m, d);
  }

  int id(mjtObj type, const std::string& name) const {
    const int i = mj_name2id(m, type, name.c_str());
    EXPECT_GE(i, 0) << "no object named " << name;
    return i;
  }
  int jointId(const std::string& name) const { return id(mjOBJ_JOINT, name); }
  int siteId(const std::string& name) const { return id(mjOBJ_SITE, name); }
  int bodyId(const std::string& name) const { return id(mjOBJ_BODY, name); }

  std::array<double, 3> site(const std::string& name) const {
    const int i = siteId(name);
    if (i < 0) return {NAN, NAN, NAN};
    return {d->site_xpos[3 * i], d->site_xpos[3 * i + 1], d->site_xpos[3 * i + 2]};
  }

  // Sets qpos to qpos0 plus the named hinge values [rad], then runs forward kinematics.
  void pose(const std::map<std::string, double>& hinges) {
    mju_copy(d->qpos, m->qpos0, m->nq);
    for (const auto& [name, value] : hinges) {
      const int j = jointId(name);
      if (j >= 0) d->qpos[m->jnt_qposadr[j]] = value;
    }
    mj_kinematics(m, d);
  }

  // Lowest z of a sphere or capsule geom, from its world pose.
  double lowestPoint(const std::string& geom) const {
    const int g = id(mjOBJ_GEOM, geom);
    if (g < 0) return NAN;
    const double* c = d->geom_xpos + 3 * g;
    const double r = m->geom_size[3 * g];
    if (m->geom_type[g] == mjGEOM_SPHERE) return c[2] - r;
    EXPECT_EQ(m->geom_type[g], mjGEOM_CAPSULE) << geom;
    const double half = m->geom_size[3 * g + 1];
    const double axis_z = d->geom_xmat[9 * g + 8];  // z component of the geom's local z axis
    return c[2] - std::fabs(axis_z) * half - r;
  }

  ModelPtr model_;
  DataPtr data_;
  mjModel* m = nullptr;
  mjData* d = nullptr;
};

double distance(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

TEST_F(HumanoidModel, LoadsWithFreeRootAndFortyThreeHinges) {
  EXPECT_EQ(m->nbody, 24);  // world + 21 segments + the two soles welded to the feet
  EXPECT_EQ(m->njnt, 44);
  EXPECT_EQ(m->nq, 7 + 43);
  EXPECT_EQ(m->nv, 6 + 43);
  int hinges = 0;
  for (int j = 0; j < m->njnt; ++j) hinges += m->jnt_type[j] == mjJNT_HINGE;
  EXPECT_EQ(hinges, 43);
  const int root = jointId("root");
  ASSERT_GE(root, 0);
  EXPECT_EQ(m->jnt_type[root], mjJNT_FREE);
  EXPECT_EQ(m->jnt_bodyid[root], bodyId("pelvis"));
  for (int b = 1; b < m->nbody; ++b) {
    if (m->body_parentid[b] == 0) {
      EXPECT_EQ(b, bodyId("pelvis")) << "only the pelvis may hang from the world";
    }
  }
  EXPECT_GE(m->nconmax, 500);
}

TEST_F(HumanoidModel, HasEveryListedBodyAndSite) {
  for (const std::string& name : kBodies) EXPECT_GE(mj_name2id(m, mjOBJ_BODY, name.c_str()), 0) << name;
  for (const std::string& name : kSites) EXPECT_GE(mj_name2id(m, mjOBJ_SITE, name.c_str()), 0) << name;
  EXPECT_EQ(m->nbody - 1, static_cast<int>(kBodies.size()));
  // The keypoint sites of the head sit on the head body.
  for (const char* name : {"nose", "eye_r", "eye_l", "ear_r", "ear_l", "head_top"})
    EXPECT_EQ(m->site_bodyid[siteId(name)], bodyId("head")) << name;
  EXPECT_EQ(m->site_bodyid[siteId("thorax")], bodyId("thorax"));
  EXPECT_EQ(m->site_bodyid[siteId("neck")], bodyId("neck"));
}

TEST_F(HumanoidModel, EveryGeomIsNamedAndEveryMovingBodyHasMassAndInertia) {
  double total = 0;
  std::vector<int> rigid_geoms(m->nbody, 0);  // geoms of each body and the bodies welded to it
  for (int b = 1; b < m->nbody; ++b) rigid_geoms[m->body_weldid[b]] += m->body_geomnum[b];
  for (int b = 1; b < m->nbody; ++b) {
    const char* name = mj_id2name(m, mjOBJ_BODY, b);
    EXPECT_GT(m->body_mass[b], 0) << name;
    for (int k = 0; k < 3; ++k) EXPECT_GT(m->body_inertia[3 * b + k], 0) << name;
    EXPECT_GE(rigid_geoms[m->body_weldid[b]], 1) << name << " moves without a collision geom";
    total += m->body_mass[b];
  }
  EXPECT_NEAR(total, 75.0, 1.0);
  // The foot (talus at the ankle, sole welded under it) keeps Winter's 0.95 kg of the foot
  // without the toes, its centre of mass 45 mm ahead of and 35 mm below the ankle.
  for (const char* side : {"r", "l"}) {
    const int foot = bodyId(std::string("foot_") + side), sole = bodyId(std::string("sole_") + side);
    EXPECT_NEAR(m->body_mass[foot] + m->body_mass[sole], 0.95, 1e-9) << side;
    const double* a = d->xipos + 3 * foot;
    const double* b = d->xipos + 3 * sole;
    const double* ankle = d->xpos + 3 * foot;
    const double wa = m->body_mass[foot] / 0.95, wb = m->body_mass[sole] / 0.95;
    EXPECT_NEAR(wa * a[0] + wb * b[0] - ankle[0], 0.045, 1e-3) << side;
    EXPECT_NEAR(wa * a[2] + wb * b[2] - ankle[2], -0.035, 1e-3) << side;
  }
  for (int g = 0; g < m->ngeom; ++g) EXPECT_NE(mj_id2name(m, mjOBJ_GEOM, g), nullptr) << "geom " << g;
}

// MuJoCo 2.2.2 and 3.x disagree on contacts with boxes (docs: MUJOCO-2.2.2 notes, issue 15);
// capsules, spheres and ellipsoids give the same penetration in both.
TEST(ShippedModels, HaveNoBoxGeoms) {
  for (const char* file : {"mjcf/humanoid.xml", "mjcf/scene.xml", "mjcf/kinepose_imvip22.xml"}) {
    ModelPtr model = loadModel(file);
    ASSERT_NE(model, nullptr) << file;
    for (int g = 0; g < model->ngeom; ++g) {
      const char* name = mj_id2name(model.get(), mjOBJ_GEOM, g);
      EXPECT_NE(model->geom_type[g], mjGEOM_BOX) << file << ": geom " << (name ? name : std::to_string(g));
    }
  }
}

// Heel and toe sites sit where shoe markers and 2D detectors put them, on the shoe above the sole.
TEST_F(HumanoidModel, HeelAndToeSitesSitOnTheShoeAboveTheSole) {
  EXPECT_NEAR(site("heel_r")[2], 0.045, kExact);
  EXPECT_NEAR(site("big_toe_r")[2], 0.030, kExact);
  EXPECT_NEAR(site("small_toe_r")[2], 0.030, kExact);
  // The toes joint is a spring: the fit holds it at springref unless the toe keypoints disagree.
  const int toes = jointId("toes_r_flexion");
  EXPECT_GT(m->jnt_stiffness[toes], 0);
  EXPECT_EQ(m->qpos_spring[m->jnt_qposadr[toes]], 0.0);
}

TEST_F(HumanoidModel, StandingHeightIs175cmWithSolesAtZeroAndWinterProportions) {
  double sole = 1e9;
  for (const std::string& geom : kFloorContactGeoms) {
    EXPECT_NEAR(lowestPoint(geom), 0.0, kExact) << geom << " must touch z = 0 at rest";
    sole = std::min(sole, lowestPoint(geom));
  }
  const double height = site("head_top")[2] - sole;
  EXPECT_NEAR(height, 1.75, 0.02);
  // Winter's fractions of H = 1.75 m; 1 cm tolerance for landmarks placed by judgement.
  EXPECT_NEAR(site("hip_r")[2], 0.530 * 1.75, 0.01);
  EXPECT_NEAR(site("knee_r")[2], 0.285 * 1.75, 0.01);
  EXPECT_NEAR(site("ankle_r")[2], 0.110, kExact);  // in shoes: Winter's 0.039 H plus the shoe (XML comment)
  EXPECT_NEAR(site("shoulder_r")[2], 0.818 * 1.75, 0.01);
  EXPECT_NEAR(site("eye_r")[2], 0.936 * 1.75, 0.01);
  EXPECT_NEAR(distance(site("shoulder_r"), site("elbow_r")), 0.186 * 1.75, 0.005);
  EXPECT_NEAR(distance(site("elbow_r"), site("wrist_r")), 0.146 * 1.75, 0.005);
  EXPECT_NEAR(distance(site("wrist_r"), site("finger_r")), 0.108 * 1.75, 0.005);
  EXPECT_NEAR(site("big_toe_r")[0] - site("heel_r")[0], 0.152 * 1.75, 0.005);
  // The pelvis site (and body origin) is the midpoint of the hip joint centres.
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(site("pelvis")[k], 0.5 * (site("hip_r")[k] + site("hip_l")[k]), kExact);
  // The thorax site is the midpoint of the shoulder centres; spine is halfway pelvis-thorax.
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(site("thorax")[k], 0.5 * (site("shoulder_r")[k] + site("shoulder_l")[k]), kExact);
    EXPECT_NEAR(site("spine")[k], 0.5 * (site("pelvis")[k] + site("thorax")[k]), 0.01);
  }
}

TEST_F(HumanoidModel, BodyFramesAreAlignedWithTheWorldAtRest) {
  for (int b = 1; b < m->nbody; ++b) {
    const char* name = mj_id2name(m, mjOBJ_BODY, b);
    EXPECT_NEAR(d->xquat[4 * b], 1.0, kExact) << name;
    for (int k = 1; k < 4; ++k) EXPECT_NEAR(d->xquat[4 * b + k], 0.0, kExact) << name;
  }
}

TEST_F(HumanoidModel, EveryHingeIsLimitedAndItsRangeContainsZero) {
  for (int j = 0; j < m->njnt; ++j) {
    if (m->jnt_type[j] != mjJNT_HINGE) continue;
    const char* name = mj_id2name(m, mjOBJ_JOINT, j);
    ASSERT_NE(name, nullptr) << "hinge " << j << " has no name";
    EXPECT_TRUE(m->jnt_limited[j]) << name;
    const double lo = m->jnt_range[2 * j], hi = m->jnt_range[2 * j + 1];
    EXPECT_LT(lo, hi) << name;
    EXPECT_LE(lo, 0.0) << name;
    EXPECT_GE(hi, 0.0) << name;
    EXPECT_LE(hi - lo, 2 * kPi + 1e-6) << name;
    EXPECT_EQ(m->qpos0[m->jnt_qposadr[j]], 0.0) << name;
  }
}

// Hinge axes are world axes; within a body they come flexion (y), then ab/adduction (x), then
// axial rotation (z). The wrist is the documented exception: with the palm facing the thigh,
// its flexion is about x and its deviation about y (flexion still first).
TEST_F(HumanoidModel, HingesAreWorldAxesInFlexionAbductionRotationOrder) {
  for (int b = 1; b < m->nbody; ++b) {
    const std::string body = mj_id2name(m, mjOBJ_BODY, b);
    const bool hand = body == "hand_r" || body == "hand_l";
    std::vector<int> order;
    for (int j = m->body_jntadr[b]; j < m->body_jntadr[b] + m->body_jntnum[b]; ++j) {
      if (m->jnt_type[j] != mjJNT_HINGE) continue;
      const double* a = m->jnt_axis + 3 * j;
      int axis = -1;
      for (int k = 0; k < 3; ++k)
        if (std::fabs(std::fabs(a[k]) - 1.0) < kExact) axis = k;
      ASSERT_GE(axis, 0) << mj_id2name(m, mjOBJ_JOINT, j) << " is not along a world axis";
      const int rank_y_x_z[3] = {1, 0, 2};  // x -> 1, y -> 0, z -> 2
      const int rank_x_y[3] = {0, 1, 2};
      order.push_back(hand ? rank_x_y[axis] : rank_y_x_z[axis]);
    }
    EXPECT_TRUE(std::is_sorted(order.begin(), order.end())) << body;
    EXPECT_EQ(std::set<int>(order.begin(), order.end()).size(), order.size()) << body;
  }
}

TEST_F(HumanoidModel, JointCentreSitesCoincideWithTheirBodyOrigins) {
  // At rest and in an arbitrary pose: the site is rigidly at the pivot.
  std::mt19937 rng(7);
  for (int trial = 0; trial < 2; ++trial) {
    mju_copy(d->qpos, m->qpos0, m->nq);
    if (trial == 1) {
      for (int j = 0; j < m->njnt; ++j) {
        if (m->jnt_type[j] != mjJNT_HINGE) continue;
        std::uniform_real_distribution<double> u(m->jnt_range[2 * j], m->jnt_range[2 * j + 1]);
        d->qpos[m->jnt_qposadr[j]] = u(rng);
      }
    }
    mj_kinematics(m, d);
    for (const auto& [site_name, body_name] : kJointCentreSites) {
      const int s = siteId(site_name), b = bodyId(body_name);
      ASSERT_GE(s, 0);
      ASSERT_GE(b, 0);
      EXPECT_EQ(m->site_bodyid[s], b) << site_name;
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(m->site_pos[3 * s + k], 0.0, kExact) << site_name;
        EXPECT_NEAR(d->site_xpos[3 * s + k], d->xpos[3 * b + k], kExact) << site_name;
      }
    }
  }
}

TEST_F(HumanoidModel, RestPoseHasNoSelfContacts) {
  mj_collision(m, d);
  for (int i = 0; i < d->ncon; ++i) {
    ADD_FAILURE() << mj_id2name(m, mjOBJ_GEOM, d->contact[i].geom1) << " touches "
                  << mj_id2name(m, mjOBJ_GEOM, d->contact[i].geom2) << ", dist "
                  << d->contact[i].dist;
  }
  EXPECT_EQ(d->ncon, 0);
}

TEST_F(HumanoidModel, LeftAndRightMirrorEachOther) {
  // Sites and bodies at rest.
  for (int s = 0; s < m->nsite; ++s) {
    const std::string name = mj_id2name(m, mjOBJ_SITE, s);
    const std::string twin = mirrorName(name);
    if (twin.empty()) {
      EXPECT_NEAR(d->site_xpos[3 * s + 1], 0.0, kExact) << name << " should be midsagittal";
      continue;
    }
    const auto a = site(name), b = site(twin);
    EXPECT_NEAR(a[0], b[0], kExact) << name;
    EXPECT_NEAR(a[1], -b[1], kExact) << name;
    EXPECT_NEAR(a[2], b[2], kExact) << name;
  }
  // Geoms: same type and size, mirrored position.
  for (int g = 0; g < m->ngeom; ++g) {
    const std::string name = mj_id2name(m, mjOBJ_GEOM, g);
    const std::string twin = mirrorName(name.substr(0, name.size() - 5));  // strip "_geom"
    if (twin.empty()) continue;
    const int h = id(mjOBJ_GEOM, twin + "_geom");
    ASSERT_GE(h, 0);
    EXPECT_EQ(m->geom_type[g], m->geom_type[h]) << name;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(m->geom_size[3 * g + k], m->geom_size[3 * h + k], kExact);
    EXPECT_NEAR(d->geom_xpos[3 * g], d->geom_xpos[3 * h], kExact) << name;
    EXPECT_NEAR(d->geom_xpos[3 * g + 1], -d->geom_xpos[3 * h + 1], kExact) << name;
    EXPECT_NEAR(d->geom_xpos[3 * g + 2], d->geom_xpos[3 * h + 2], kExact) << name;
  }
  // Joints: same range; axis mirrored (x and z flip, y stays) so that the same angle is the same
  // anatomical motion on both sides.
  for (int j = 0; j < m->njnt; ++j) {
    const std::string name = mj_id2name(m, mjOBJ_JOINT, j);
    const std::string twin = mirrorName(name);
    if (twin.empty()) continue;
    const int k = jointId(twin);
    ASSERT_GE(k, 0);
    EXPECT_EQ(m->jnt_range[2 * j], m->jnt_range[2 * k]) << name;
    EXPECT_EQ(m->jnt_range[2 * j + 1], m->jnt_range[2 * k + 1]) << name;
    EXPECT_EQ(m->jnt_axis[3 * j], -m->jnt_axis[3 * k]) << name;
    EXPECT_EQ(m->jnt_axis[3 * j + 1], m->jnt_axis[3 * k + 1]) << name;
    EXPECT_EQ(m->jnt_axis[3 * j + 2], -m->jnt_axis[3 * k + 2]) << name;
  }
  // The same random angles on both sides (trunk straight) give a mirrored pose.
  std::mt19937 rng(11);
  std::map<std::string, double> angles;
  for (int j = 0; j < m->njnt; ++j) {
    const std::string name = mj_id2name(m, mjOBJ_JOINT, j);
    if (m->jnt_type[j] != mjJNT_HINGE || name.find("_r_") == std::string::npos) continue;
    std::uniform_real_distribution<double> u(m->jnt_range[2 * j], m->jnt_range[2 * j + 1]);
    angles[name] = angles[mirrorName(name)] = u(rng);
  }
  pose(angles);
  for (const std::string& name : kSites) {
    const std::string twin = mirrorName(name);
    if (twin.empty()) continue;
    const auto a = site(name), b = site(twin);
    EXPECT_NEAR(a[0], b[0], kExact) << name;
    EXPECT_NEAR(a[1], -b[1], kExact) << name;
    EXPECT_NEAR(a[2], b[2], kExact) << name;
  }
}

TEST_F(HumanoidModel, KneeFlexionOf90DegreesPutsTheAnkleStraightBehindTheKnee) {
  const auto knee = site("knee_r"), ankle = site("ankle_r"), toe = site("big_toe_r");
  const double shank = knee[2] - ankle[2];  // the shank is vertical at rest
  pose({{"knee_r_flexion", kPi / 2}});
  const auto bent = site("ankle_r");
  EXPECT_NEAR(bent[0], knee[0] - shank, kExact);  // backward by the shank length
  EXPECT_NEAR(bent[1], knee[1], kExact);
  EXPECT_NEAR(bent[2], knee[2], kExact);          // at knee height
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(site("knee_r")[k], knee[k], kExact);  // the knee stays
  // The foot turns with the shank: (dx, dy, dz) from the ankle becomes (dz, dy, -dx), so the
  // toes point down.
  const auto toe_bent = site("big_toe_r");
  EXPECT_NEAR(toe_bent[0] - bent[0], toe[2] - ankle[2], kExact);
  EXPECT_NEAR(toe_bent[1] - bent[1], toe[1] - ankle[1], kExact);
  EXPECT_NEAR(toe_bent[2] - bent[2], -(toe[0] - ankle[0]), kExact);
}

TEST_F(HumanoidModel, HipFlexionAndElbowFlexionOf90DegreesPointTheLimbForward) {
  const auto hip = site("hip_l"), knee = site("knee_l");
  pose({{"hip_l_flexion", kPi / 2}});
  EXPECT_NEAR(site("knee_l")[0], hip[0] + (hip[2] - knee[2]), kExact);
  EXPECT_NEAR(site("knee_l")[1], hip[1], kExact);
  EXPECT_NEAR(site("knee_l")[2], hip[2], kExact);

  pose({});
  const auto elbow = site("elbow_r"), wrist = site("wrist_r");
  pose({{"elbow_r_flexion", kPi / 2}});
  EXPECT_NEAR(site("wrist_r")[0], elbow[0] + (elbow[2] - wrist[2]), kExact);
  EXPECT_NEAR(site("wrist_r")[1], elbow[1], kExact);
  EXPECT_NEAR(site("wrist_r")[2], elbow[2], kExact);
}

// For each hinge, a small positive step from a base pose moves a distal site in the direction
// the joint's name promises (world frame, right side; the left side mirrors y).
TEST_F(HumanoidModel, PositiveAnglesAreTheMotionsTheJointNamesSay) {
  struct Case {
    std::string joint, site;
    std::array<double, 3> direction;  // for the right side or a midline joint
    std::map<std::string, double> base;
  };
  const std::map<std::string, double> elbow_bent = {{"elbow_r_flexion", kPi / 2}};
  const std::map<std::string, double> wrist_bent = {{"wrist_r_flexion", 1.0}};
  const std::vector<Case> cases = {
      {"lumbar_flexion", "head_top", {1, 0, 0}, {}},
      {"lumbar_bending", "head_top", {0, 1, 0}, {}},
      {"lumbar_rotation", "nose", {0, 1, 0}, {}},
      {"thorax_flexion", "head_top", {1, 0, 0}, {}},
      {"thorax_bending", "head_top", {0, 1, 0}, {}},
      {"thorax_rotation", "nose", {0, 1, 0}, {}},
      {"neck_flexion", "head_top", {1, 0, 0}, {}},
      {"neck_bending", "head_top", {0, 1, 0}, {}},
      {"neck_rotation", "nose", {0, 1, 0}, {}},
      {"head_flexion", "head_top", {1, 0, 0}, {}},
      {"head_bending", "head_top", {0, 1, 0}, {}},
      {"clavicle_r_elevation", "shoulder_r", {0, 0, 1}, {}},
      {"clavicle_r_protraction", "shoulder_r", {1, 0, 0}, {}},
      {"shoulder_r_flexion", "elbow_r", {1, 0, 0}, {}},
      {"shoulder_r_abduction", "elbow_r", {0, -1, 0}, {}},
      {"shoulder_r_rotation", "wrist_r", {0, 1, 0}, elbow_bent},  // internal: hand to the belly
      {"elbow_r_flexion", "wrist_r", {1, 0, 0}, {}},
      {"forearm_r_pronation", "finger_r", {-1, 0, 0}, wrist_bent},  // palm turns backward
      {"wrist_r_flexion", "finger_r", {0, 1, 0}, {}},               // toward the palm (medial)
      {"wrist_r_radial_deviation", "finger_r", {1, 0, 0}, {}},      // toward the thumb
      {"hip_r_flexion", "knee_r", {1, 0, 0}, {}},
      {"hip_r_adduction", "knee_r", {0, 1, 0}, {}},
      {"hip_r_rotation", "big_toe_r", {0, 1, 0}, {}},  // internal: toes turn in
      {"knee_r_flexion", "ankle_r", {-1, 0, 0}, {}},
      {"ankle_r_dorsiflexion", "big_toe_r", {0, 0, 1}, {}},
      {"subtalar_r_inversion", "heel_r", {0, 1, 0}, {}},  // sole swings toward the midline
      {"toes_r_flexion", "big_toe_r", {0, 0, -1}, {}},
  };
  const double step = 0.05;  // [rad]
  for (const Case& c : cases) {
    for (int side = 0; side < 2; ++side) {
      const bool sided = c.joint.find("_r_") != std::string::npos;
      if (side == 1 && !sided) continue;
      const std::string joint = side ? mirrorName(c.joint) : c.joint;
      const std::string site_name = side ? mirrorName(c.site) : c.site;
      std::map<std::string, double> base;
      for (const auto& [name, value] : c.base) base[side ? mirrorName(name) : name] = value;
      std::array<double, 3> dir = c.direction;
      if (side) dir[1] = -dir[1];

      const int j = jointId(joint);
      ASSERT_GE(j, 0);
      const double start = base.count(joint) ? base[joint] : 0.0;
      ASSERT_LE(start + step, m->jnt_range[2 * j + 1]) << joint;
      pose(base);
      const auto before = site(site_name);
      base[joint] = start + step;
      pose(base);
      const auto after = site(site_name);
      double moved[3], along = 0, length = 0;
      for (int k = 0; k < 3; ++k) {
        moved[k] = after[k] - before[k];
        along += moved[k] * dir[k];
        length += moved[k] * moved[k];
      }
      length = std::sqrt(length);
      EXPECT_GT(length, 1e-3) << joint << " does not move " << site_name;
      EXPECT_GT(along, 0.9 * length) << joint << " moves " << site_name << " by (" << moved[0]
                                     << ", " << moved[1] << ", " << moved[2] << ")";
    }
  }
}

TEST_F(HumanoidModel, RestKeyframeIsQpos0AndTposeRaisesTheArmsSideways) {
  const int rest = id(mjOBJ_KEY, "rest"), tpose = id(mjOBJ_KEY, "tpose");
  ASSERT_GE(rest, 0);
  ASSERT_GE(tpose, 0);
  for (int i = 0; i < m->nq; ++i) EXPECT_EQ(m->key_qpos[rest * m->nq + i], m->qpos0[i]) << "qpos " << i;

  const auto shoulder_r = site("shoulder_r"), shoulder_l = site("shoulder_l");
  const double arm = distance(site("shoulder_r"), site("finger_r"));
  mj_resetDataKeyframe(m, d, tpose);
  for (int j = 0; j < m->njnt; ++j) {
    if (m->jnt_type[j] != mjJNT_HINGE) continue;
    const double q = d->qpos[m->jnt_qposadr[j]];
    EXPECT_GE(q, m->jnt_range[2 * j]) << mj_id2name(m, mjOBJ_JOINT, j);
    EXPECT_LE(q, m->jnt_range[2 * j + 1]) << mj_id2name(m, mjOBJ_JOINT, j);
  }
  mj_kinematics(m, d);
  const auto finger_r = site("finger_r"), finger_l = site("finger_l");
  EXPECT_NEAR(finger_r[0], shoulder_r[0], kExact);
  EXPECT_NEAR(finger_r[1], shoulder_r[1] - arm, kExact);
  EXPECT_NEAR(finger_r[2], shoulder_r[2], kExact);
  EXPECT_NEAR(finger_l[1], shoulder_l[1] + arm, kExact);
  EXPECT_NEAR(finger_l[2], shoulder_l[2], kExact);
  mj_collision(m, d);
  EXPECT_EQ(d->ncon, 0);
}

TEST_F(HumanoidModel, ExcludedPairsCoverEveryParentChildPair) {
  std::set<std::pair<int, int>> excluded;
  for (int i = 0; i < m->nexclude; ++i) {
    const int b1 = (m->exclude_signature[i] >> 16) - 1, b2 = (m->exclude_signature[i] & 0xFFFF) - 1;
    excluded.insert({std::min(b1, b2), std::max(b1, b2)});
  }
  for (int b = 2; b < m->nbody; ++b) {
    const int p = m->body_parentid[b];
    EXPECT_TRUE(excluded.count({std::min(p, b), std::max(p, b)}))
        << mj_id2name(m, mjOBJ_BODY, p) << " - " << mj_id2name(m, mjOBJ_BODY, b);
  }
}

// Uniform samples inside the box of joint ranges include many poses no person can take (arms
// through the head, legs through each other), so some self-contact is expected; what must never
// happen is contact between excluded (neighbouring) bodies. Bounds are measured values plus a
// margin: full ranges 0.55, half ranges 0.20 (seed 2024, 500 poses, libstdc++); with 4000 poses
// of another seed 0.53 and 0.19.
TEST_F(HumanoidModel, RandomPosesInsideTheRangesSelfCollideAtAMeasuredRate) {
  std::set<std::pair<int, int>> excluded;
  for (int i = 0; i < m->nexclude; ++i) {
    const int b1 = (m->exclude_signature[i] >> 16) - 1, b2 = (m->exclude_signature[i] & 0xFFFF) - 1;
    excluded.insert({std::min(b1, b2), std::max(b1, b2)});
  }
  struct Run {
    double scale;  // samples uniform in [scale * lo, scale * hi]
    double bound;
  };
  for (const Run run : {Run{1.0, 0.62}, Run{0.5, 0.26}}) {
    std::mt19937 rng(2024);
    const int samples = 500;
    int colliding = 0;
    std::map<std::string, int> pairs;
    for (int s = 0; s < samples; ++s) {
      mju_copy(d->qpos, m->qpos0, m->nq);
      for (int j = 0; j < m->njnt; ++j) {
        if (m->jnt_type[j] != mjJNT_HINGE) continue;
        std::uniform_real_distribution<double> u(run.scale * m->jnt_range[2 * j],
                                                 run.scale * m->jnt_range[2 * j + 1]);
        d->qpos[m->jnt_qposadr[j]] = u(rng);
      }
      mj_kinematics(m, d);
      mj_collision(m, d);
      colliding += d->ncon > 0;
      std::set<std::string> seen;
      for (int i = 0; i < d->ncon; ++i) {
        int b1 = m->geom_bodyid[d->contact[i].geom1], b2 = m->geom_bodyid[d->contact[i].geom2];
        if (b1 > b2) std::swap(b1, b2);
        EXPECT_FALSE(excluded.count({b1, b2})) << "excluded pair in contact";
        EXPECT_NE(m->body_parentid[b2], b1) << "parent-child pair in contact";
        seen.insert(std::string(mj_id2name(m, mjOBJ_BODY, b1)) + "-" + mj_id2name(m, mjOBJ_BODY, b2));
      }
      for (const std::string& pair : seen) ++pairs[pair];
    }
    const double fraction = static_cast<double>(colliding) / samples;
    std::vector<std::pair<int, std::string>> ranked;
    for (const auto& [pair, count] : pairs) ranked.push_back({count, pair});
    std::sort(ranked.rbegin(), ranked.rend());
    std::cout << "[ humanoid ] range scale " << run.scale << ": " << colliding << "/" << samples
              << " random poses have self-contacts (" << fraction << "); most frequent pairs:";
    for (size_t i = 0; i < ranked.size() && i < 6; ++i)
      std::cout << " " << ranked[i].second << " " << ranked[i].first;
    std::cout << "\n";
    RecordProperty(run.scale == 1.0 ? "self_contact_fraction_full" : "self_contact_fraction_half",
                   std::to_string(fraction));
    EXPECT_LT(fraction, run.bound) << "range scale " << run.scale;
  }
}

class HumanoidScene : public kinefit::internal::test::MujocoFixture {};

TEST_F(HumanoidScene, LoadsTheHumanoidOnceWithAFloorAndOffscreenBuffer) {
  ModelPtr scene = loadModel("mjcf/scene.xml");
  ModelPtr humanoid = loadModel("mjcf/humanoid.xml");
  ASSERT_NE(scene, nullptr);
  ASSERT_NE(humanoid, nullptr);
  EXPECT_EQ(scene->nq, humanoid->nq);
  EXPECT_EQ(scene->nbody, humanoid->nbody);
  EXPECT_EQ(scene->ngeom, humanoid->ngeom + 1);
  EXPECT_EQ(scene->nkey, humanoid->nkey);
  EXPECT_EQ(scene->nexclude, humanoid->nexclude);
  EXPECT_EQ(scene->nconmax, humanoid->nconmax);
  EXPECT_EQ(scene->vis.global.offwidth, 1280);
  EXPECT_EQ(scene->vis.global.offheight, 720);
  const int floor = mj_name2id(scene.get(), mjOBJ_GEOM, "floor");
  ASSERT_GE(floor, 0);
  EXPECT_EQ(scene->geom_type[floor], mjGEOM_PLANE);
  EXPECT_EQ(scene->geom_bodyid[floor], 0);
  EXPECT_STREQ(scene->names, "kinefit_scene");
}

TEST_F(HumanoidScene, AtRestOnlyTheSoleGeomsTouchTheFloor) {
  ModelPtr scene = loadModel("mjcf/scene.xml");
  ASSERT_NE(scene, nullptr);
  DataPtr data(mj_makeData(scene.get()));
  mj_kinematics(scene.get(), data.get());
  mj_collision(scene.get(), data.get());
  const int floor = mj_name2id(scene.get(), mjOBJ_GEOM, "floor");
  std::set<std::string> touching;
  for (int i = 0; i < data->ncon; ++i) {
    const mjContact& c = data->contact[i];
    const int other = c.geom1 == floor ? c.geom2 : c.geom1;
    EXPECT_TRUE(c.geom1 == floor || c.geom2 == floor)
        << mj_id2name(scene.get(), mjOBJ_GEOM, c.geom1) << " touches "
        << mj_id2name(scene.get(), mjOBJ_GEOM, c.geom2);
    const std::string name = mj_id2name(scene.get(), mjOBJ_GEOM, other);
    EXPECT_TRUE(std::find(kFloorContactGeoms.begin(), kFloorContactGeoms.end(), name) !=
                kFloorContactGeoms.end())
        << name << " touches the floor";
    EXPECT_LT(std::fabs(c.dist), 1e-3) << name;
    touching.insert(name);
  }
  for (const std::string& name : kFloorContactGeoms)
    EXPECT_TRUE(touching.count(name)) << name << " does not touch the floor at rest";
}

}  // namespace
