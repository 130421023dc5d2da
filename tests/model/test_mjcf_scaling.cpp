// Scaled MJCF copies: the copy compiles to exactly scaled geometry, a body not listed takes its
// parent's factor, includes/defaults/assets survive, and bad factors are clear errors.
#include <cmath>
#include <filesystem>
#include <fstream>

#include "kinefit/error.hpp"
#include "model/layout.hpp"
#include "model/mjcf_scaling.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

using BodyScale = std::map<std::string, double>;

class MjcfScalingTest : public test::MujocoFixture {
 protected:
  void SetUp() override {
    test::MujocoFixture::SetUp();
    layout = readLayout(test::repoPath("models/h36m17.xml"));
    dir = test::makeTempDir();
  }

  // Writes the scaled copy of a shipped MJCF and loads it with the layout.
  std::shared_ptr<const Model> scaled(const std::string& mjcf, const BodyScale& scale) {
    const std::string path = dir + "/scaled_" + std::to_string(count++) + ".xml";
    writeScaledMjcf(test::repoPath(mjcf), scale, path);
    return loadModel(path, layout);
  }

  Layout layout;
  std::string dir;
  int count = 0;
};

TEST_F(MjcfScalingTest, UniformScaleScalesTheCompiledModelExactly) {
  const double s = 1.3;
  const auto base = loadModel(test::repoPath("mjcf/humanoid.xml"), layout);
  const auto big = scaled("mjcf/humanoid.xml", uniformBodyScale(*base, s));
  const mjModel* a = base->mj.get();
  const mjModel* b = big->mj.get();
  ASSERT_EQ(a->nbody, b->nbody);
  ASSERT_EQ(a->ngeom, b->ngeom);
  const double tol = 1e-9;
  for (int i = 0; i < 3 * a->nbody; ++i) {
    EXPECT_NEAR(b->body_pos[i], s * a->body_pos[i], tol);
    EXPECT_NEAR(b->body_ipos[i], s * a->body_ipos[i], tol);
    EXPECT_NEAR(b->body_inertia[i], std::pow(s, 5) * a->body_inertia[i], 1e-9 * std::abs(b->body_inertia[i]) + 1e-15);
  }
  for (int i = 0; i < a->nbody; ++i) EXPECT_NEAR(b->body_mass[i], s * s * s * a->body_mass[i], 1e-9);
  for (int i = 0; i < 3 * a->ngeom; ++i) {
    EXPECT_NEAR(b->geom_size[i], s * a->geom_size[i], tol);
    EXPECT_NEAR(b->geom_pos[i], s * a->geom_pos[i], tol);
  }
  for (int i = 0; i < 3 * a->nsite; ++i) EXPECT_NEAR(b->site_pos[i], s * a->site_pos[i], tol);
  for (int i = 0; i < 2 * a->njnt; ++i) EXPECT_EQ(b->jnt_range[i], a->jnt_range[i]);
  for (int i = 0; i < a->nsite; ++i) EXPECT_EQ(b->site_size[3 * i], a->site_size[3 * i]);  // markers keep their size
}

TEST_F(MjcfScalingTest, ABodyNotListedTakesItsParentsFactor) {
  const auto base = loadModel(test::repoPath("mjcf/humanoid.xml"), layout);
  const auto leg = scaled("mjcf/humanoid.xml", {{"thigh_r", 1.1}});
  const mjModel* a = base->mj.get();
  const mjModel* b = leg->mj.get();
  auto id = [&](const char* name) { return mj_name2id(a, mjOBJ_BODY, name); };
  for (const char* child : {"shank_r", "foot_r", "sole_r", "toes_r"}) {
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(b->body_pos[3 * id(child) + k], 1.1 * a->body_pos[3 * id(child) + k], 1e-12);
  }
  for (const char* same : {"thigh_r", "thigh_l", "shank_l", "lumbar"}) {
    for (int k = 0; k < 3; ++k) EXPECT_EQ(b->body_pos[3 * id(same) + k], a->body_pos[3 * id(same) + k]) << same;
  }
}

TEST_F(MjcfScalingTest, SceneIncludeIsResolvedAndTheCopyLoadsFromAnotherFolder) {
  const std::string path = dir + "/elsewhere/model_scaled.xml";
  std::filesystem::create_directories(dir + "/elsewhere");
  writeScaledMjcf(test::repoPath("mjcf/scene.xml"), {{"pelvis", 0.9}}, path);
  const auto scene = loadMjcf(test::repoPath("mjcf/scene.xml"));
  const auto copy = loadMjcf(path);
  EXPECT_EQ(copy->nbody, scene->nbody);
  EXPECT_EQ(copy->ngeom, scene->ngeom);
  EXPECT_GE(mj_name2id(copy.get(), mjOBJ_GEOM, "floor"), 0);
  EXPECT_EQ(copy->nkey, scene->nkey);
}

TEST_F(MjcfScalingTest, DefaultClassSizesAreWrittenOntoScaledBodiesOnly) {
  const std::string original = dir + "/defaults.xml";
  std::ofstream(original) << R"(<mujoco model="d">
  <default>
    <geom size="0.02"/>
    <default class="limb">
      <geom type="capsule" fromto="0 0 0 0 0 -0.3" size="0.05"/>
      <site pos="0 0 -0.1"/>
      <joint pos="0 0 0.01"/>
    </default>
  </default>
  <worldbody>
    <body name="a" pos="0 0 1" childclass="limb">
      <freejoint/>
      <geom/>
      <site name="sa"/>
      <body name="b" pos="0 0 -0.3">
        <joint name="hb" type="hinge" axis="0 1 0"/>
        <geom class="main" type="sphere"/>
      </body>
    </body>
    <body name="c" pos="1 0 1" childclass="limb">
      <geom/>
    </body>
  </worldbody>
</mujoco>)";
  const std::string path = dir + "/defaults_scaled.xml";
  writeScaledMjcf(original, {{"a", 2.0}, {"c", 1.0}}, path);
  const auto before = loadMjcf(original);
  const auto after = loadMjcf(path);
  for (int g = 0; g < before->ngeom; ++g) {
    const bool in_c = before->geom_bodyid[g] == mj_name2id(before.get(), mjOBJ_BODY, "c");
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(after->geom_size[3 * g + k], (in_c ? 1.0 : 2.0) * before->geom_size[3 * g + k], 1e-12) << "geom " << g;
      EXPECT_NEAR(after->geom_pos[3 * g + k], (in_c ? 1.0 : 2.0) * before->geom_pos[3 * g + k], 1e-12) << "geom " << g;
    }
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(after->site_pos[k], 2 * before->site_pos[k], 1e-12);
    EXPECT_NEAR(after->jnt_pos[3 + k], 2 * before->jnt_pos[3 + k], 1e-12);  // hinge hb in b (inherits a's factor)
  }
}

// A binary STL tetrahedron, so a model can reference a mesh file by a relative path.
void writeTetrahedronStl(const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  const std::string header(80, ' ');
  out.write(header.data(), 80);
  const float v[4][3] = {{0, 0, 0}, {0.1f, 0, 0}, {0, 0.1f, 0}, {0, 0, 0.1f}};
  const int faces[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  const uint32_t count = 4;
  out.write(reinterpret_cast<const char*>(&count), 4);
  for (const auto& face : faces) {
    const float normal[3] = {0, 0, 0};
    out.write(reinterpret_cast<const char*>(normal), 12);
    for (int i : face) out.write(reinterpret_cast<const char*>(v[i]), 12);
    const uint16_t attribute = 0;
    out.write(reinterpret_cast<const char*>(&attribute), 2);
  }
}

TEST_F(MjcfScalingTest, RelativeMeshPathsStillResolveAndScaledMeshGeomsAreRefused) {
  std::filesystem::create_directories(dir + "/assets/meshes");
  writeTetrahedronStl(dir + "/assets/meshes/tet.stl");
  const std::string original = dir + "/assets/model.xml";
  std::ofstream(original) << R"(<mujoco model="m">
  <compiler meshdir="meshes"/>
  <asset><mesh name="tet" file="tet.stl"/></asset>
  <worldbody>
    <geom name="rock" type="mesh" mesh="tet"/>
    <body name="arm" pos="0 0 1"><freejoint/><geom type="capsule" fromto="0 0 0 0 0 -0.3" size="0.04"/></body>
  </worldbody>
</mujoco>)";
  writeScaledMjcf(original, {{"arm", 1.5}}, dir + "/model_scaled.xml");
  EXPECT_EQ(loadMjcf(dir + "/model_scaled.xml")->nmesh, 1);

  const std::string with_mesh_body = dir + "/assets/mesh_body.xml";
  std::ofstream(with_mesh_body) << R"(<mujoco model="m">
  <compiler meshdir="meshes"/>
  <asset><mesh name="tet" file="tet.stl"/></asset>
  <worldbody><body name="rock" pos="0 0 1"><freejoint/><geom type="mesh" mesh="tet"/></body></worldbody>
</mujoco>)";
  try {
    scaleMjcf(with_mesh_body, {{"rock", 1.5}});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("is a mesh"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(scaleMjcf(with_mesh_body, {{"rock", 1.0}}));
}

TEST_F(MjcfScalingTest, ZeroNegativeOrUnknownScalesAreClearErrors) {
  const std::string humanoid = test::repoPath("mjcf/humanoid.xml");
  for (double bad : {0.0, -1.0, std::nan("")}) {
    EXPECT_THROW(scaleMjcf(humanoid, {{"pelvis", bad}}), Error);
    EXPECT_THROW(uniformBodyScale(*loadModel(humanoid, layout), bad), Error);
  }
  try {
    scaleMjcf(humanoid, {{"femur", 1.1}});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("femur"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("thigh_r"), std::string::npos) << e.what();  // lists the real bodies
  }
}

}  // namespace
}  // namespace kinefit::internal
