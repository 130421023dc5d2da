// Subject scaling: keypoints of scaled models give back every mapped segment length within 1%,
// the scaled MJCF compiles to exactly scaled geometry, includes/defaults/assets survive, and bad
// factors are clear errors.
#include <cstdint>
#include <filesystem>
#include <fstream>

#include "error.hpp"
#include "layout.hpp"
#include "model_scaling.hpp"
#include "synthetic.hpp"
#include "test_support.hpp"

namespace kinefit {
namespace {

constexpr double kSegmentTolerance = 0.01;  // the issue's acceptance: every segment within 1%

using BodyScale = std::map<std::string, double>;

class ModelScalingTest : public test::MujocoFixture {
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

  // Keypoints of the generating model's motion, the estimate on the unscaled model, the
  // re-scaled model: the largest relative difference of its local link lengths from the
  // generating model's.
  double recoveryError(const std::string& mjcf, const BodyScale& generating, bool truth_poses, uint64_t seed) {
    const auto generator = scaled(mjcf, generating);
    SyntheticOptions synth;
    synth.frames = 40;
    synth.seed = seed;
    const SyntheticMotion motion = synthesizeMotion(*generator, synth);
    const auto base = loadModel(test::repoPath(mjcf), layout);
    const ScaleEstimate estimate = truth_poses ? estimateSegmentScales(*base, motion.keypoints, motion.qpos)
                                               : estimateSegmentScales(*base, motion.keypoints);
    const auto rescaled = scaled(mjcf, estimate.body_scale);
    const std::vector<double> want = restLinkLengths(*generator), got = restLinkLengths(*rescaled);
    double worst = 0;
    for (size_t l = 0; l < want.size(); ++l) {
      const double error = std::abs(got[l] / want[l] - 1);
      const SiteLink& link = base->local_links[l];
      EXPECT_LT(error, kSegmentTolerance) << mjcf << ": " << base->siteName(link.site_from) << "-"
                                          << base->siteName(link.site_to);
      worst = std::max(worst, error);
    }
    return worst;
  }

  Layout layout;
  std::string dir;
  int count = 0;
};

const BodyScale kHumanoidLimbs = {{"thigh_r", 1.1}, {"thigh_l", 1.1}, {"upperarm_r", 0.9}, {"upperarm_l", 0.9}};
const BodyScale kKineposeLimbs = {{"HipR", 1.1}, {"HipL", 1.1}, {"ShoulderR", 0.9}, {"ShoulderL", 0.9}};

TEST_F(ModelScalingTest, HumanoidSegmentsComeBackWithin1PercentFromFittedPoses) {
  const auto base = loadModel(test::repoPath("mjcf/humanoid.xml"), layout);
  for (double factor : {0.8, 1.2}) {
    const double worst = recoveryError("mjcf/humanoid.xml", uniformBodyScale(*base, factor), false, 1);
    std::cout << "humanoid x" << factor << ": worst segment error " << worst * 100 << "%\n";
  }
  const double worst = recoveryError("mjcf/humanoid.xml", kHumanoidLimbs, false, 2);
  std::cout << "humanoid legs x1.1, arms x0.9: worst segment error " << worst * 100 << "%\n";
}

TEST_F(ModelScalingTest, KineposeSegmentsComeBackWithin1PercentFromFittedPoses) {
  const auto base = loadModel(test::repoPath("mjcf/kinepose_imvip22.xml"), layout);
  for (double factor : {0.8, 1.2}) {
    const double worst = recoveryError("mjcf/kinepose_imvip22.xml", uniformBodyScale(*base, factor), false, 3);
    std::cout << "kinepose x" << factor << ": worst segment error " << worst * 100 << "%\n";
  }
  const double worst = recoveryError("mjcf/kinepose_imvip22.xml", kKineposeLimbs, false, 4);
  std::cout << "kinepose legs x1.1, arms x0.9: worst segment error " << worst * 100 << "%\n";
}

// The trunk starts at the limbs' median factor; the fitted passes must move it to its own.
TEST_F(ModelScalingTest, ATrunkScaledUnlikeTheLimbsComesBackWithin1Percent) {
  const BodyScale humanoid = {{"pelvis", 1.1}, {"thigh_r", 1.0}, {"thigh_l", 1.0}, {"upperarm_r", 1.0}, {"upperarm_l", 1.0}};
  const BodyScale kinepose = {{"Pelvis", 1.1}, {"HipR", 1.0}, {"HipL", 1.0}, {"ShoulderR", 1.0}, {"ShoulderL", 1.0}};
  std::cout << "humanoid trunk x1.1, limbs x1: worst segment error "
            << 100 * recoveryError("mjcf/humanoid.xml", humanoid, false, 7) << "%\n";
  std::cout << "kinepose trunk x1.1, limbs x1: worst segment error "
            << 100 * recoveryError("mjcf/kinepose_imvip22.xml", kinepose, false, 8) << "%\n";
}

TEST_F(ModelScalingTest, WithTheTruePosesRecoveryIsExact) {
  EXPECT_LT(recoveryError("mjcf/humanoid.xml", kHumanoidLimbs, true, 5), 1e-9);
  EXPECT_LT(recoveryError("mjcf/kinepose_imvip22.xml", kKineposeLimbs, true, 6), 1e-9);
}

TEST_F(ModelScalingTest, RestLengthsAreExactForLimbsWhoseLengthDoesNotDependOnThePose) {
  const auto generator = scaled("mjcf/humanoid.xml", kHumanoidLimbs);
  const SyntheticMotion motion = synthesizeMotion(*generator, SyntheticOptions{});
  const auto base = loadModel(test::repoPath("mjcf/humanoid.xml"), layout);
  ScaleEstimateOptions options;
  options.model_lengths = ModelLengths::Rest;
  const ScaleEstimate estimate = estimateSegmentScales(*base, motion.keypoints, options);
  for (const SegmentScale& s : estimate.segments) {
    if (s.keypoint_from.rfind("hip", 0) == 0 || s.keypoint_from.rfind("knee", 0) == 0) EXPECT_NEAR(s.factor, 1.1, 1e-9);
    if (s.keypoint_from.rfind("elbow", 0) == 0) EXPECT_NEAR(s.factor, 0.9, 1e-9);
  }
  EXPECT_NEAR(estimate.body_scale.at("shank_r"), 1.1, 1e-9);
  EXPECT_NEAR(estimate.body_scale.at("foot_r"), 1.1, 1e-9);   // on no link: its parent's
  EXPECT_NEAR(estimate.body_scale.at("hand_l"), 0.9, 1e-9);
}

TEST_F(ModelScalingTest, MissingKeypointsAndOutlierFramesAreIgnored) {
  const auto base = loadModel(test::repoPath("mjcf/humanoid.xml"), layout);
  const auto generator = scaled("mjcf/humanoid.xml", uniformBodyScale(*base, 0.9));
  SyntheticOptions synth;
  synth.frames = 40;
  SyntheticMotion motion = synthesizeMotion(*generator, synth);
  KeypointSequence& kp = motion.keypoints;
  const int knee = layout.keypointIndex("knee_r"), ankle = layout.keypointIndex("ankle_r");
  for (int f = 0; f < kp.frames; f += 5) {
    kp.point(f, ankle) = kp.point(f, knee) + 3.0 * (kp.point(f, ankle) - kp.point(f, knee));  // implausible
  }
  kp.point(7, knee) = Eigen::Vector3d::Constant(std::nan(""));
  const ScaleEstimate estimate = estimateSegmentScales(*base, kp, motion.qpos);
  for (const SegmentScale& s : estimate.segments) {
    EXPECT_NEAR(s.ratio, 0.9, 1e-9) << s.keypoint_from << "-" << s.keypoint_to;
    if (s.keypoint_from == "knee_r" && s.keypoint_to == "ankle_r") {
      EXPECT_EQ(s.frames_rejected, 8);
      EXPECT_EQ(s.frames_used, 40 - 8 - 1);
    }
  }
}

TEST_F(ModelScalingTest, SymmetricSegmentsAreAveragedUnlessAskedNotTo) {
  const auto generator = scaled("mjcf/humanoid.xml", {{"thigh_r", 1.2}});
  const SyntheticMotion motion = synthesizeMotion(*generator, SyntheticOptions{});
  const auto base = loadModel(test::repoPath("mjcf/humanoid.xml"), layout);
  ScaleEstimateOptions options;
  const ScaleEstimate averaged = estimateSegmentScales(*base, motion.keypoints, motion.qpos, options);
  EXPECT_NEAR(averaged.body_scale.at("thigh_r"), 1.1, 1e-9);
  EXPECT_NEAR(averaged.body_scale.at("thigh_l"), 1.1, 1e-9);
  options.average_symmetric = false;
  const ScaleEstimate sided = estimateSegmentScales(*base, motion.keypoints, motion.qpos, options);
  EXPECT_NEAR(sided.body_scale.at("thigh_r"), 1.2, 1e-9);
  EXPECT_NEAR(sided.body_scale.at("thigh_l"), 1.0, 1e-9);
}

TEST_F(ModelScalingTest, KeypointsInTheWrongUnitsAreAClearError) {
  SyntheticMotion motion = synthesizeMotion(*loadModel(test::repoPath("mjcf/humanoid.xml"), layout), SyntheticOptions{});
  for (double& v : motion.keypoints.xyz) v *= 1000;  // millimetres
  const auto base = loadModel(test::repoPath("mjcf/humanoid.xml"), layout);
  try {
    estimateSegmentScales(*base, motion.keypoints, motion.qpos);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--units"), std::string::npos) << e.what();
  }
}

TEST_F(ModelScalingTest, UniformScaleScalesTheCompiledModelExactly) {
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

TEST_F(ModelScalingTest, ABodyNotListedTakesItsParentsFactor) {
  const auto base = loadModel(test::repoPath("mjcf/humanoid.xml"), layout);
  const auto leg = scaled("mjcf/humanoid.xml", {{"thigh_r", 1.1}});
  const mjModel* a = base->mj.get();
  const mjModel* b = leg->mj.get();
  auto id = [&](const char* name) { return mj_name2id(a, mjOBJ_BODY, name); };
  for (const char* child : {"shank_r", "foot_r", "toes_r"}) {
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(b->body_pos[3 * id(child) + k], 1.1 * a->body_pos[3 * id(child) + k], 1e-12);
  }
  for (const char* same : {"thigh_r", "thigh_l", "shank_l", "lumbar"}) {
    for (int k = 0; k < 3; ++k) EXPECT_EQ(b->body_pos[3 * id(same) + k], a->body_pos[3 * id(same) + k]) << same;
  }
}

TEST_F(ModelScalingTest, SceneIncludeIsResolvedAndTheCopyLoadsFromAnotherFolder) {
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

TEST_F(ModelScalingTest, DefaultClassSizesAreWrittenOntoScaledBodiesOnly) {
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

TEST_F(ModelScalingTest, RelativeMeshPathsStillResolveAndScaledMeshGeomsAreRefused) {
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

TEST_F(ModelScalingTest, ZeroNegativeOrUnknownScalesAreClearErrors) {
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

TEST(ParseScaleSpec, ReadsEveryFormAndRejectsBadFactors) {
  EXPECT_EQ(parseScaleSpec("none").mode, ScaleSpec::Mode::None);
  EXPECT_EQ(parseScaleSpec("AUTO").mode, ScaleSpec::Mode::Auto);
  const ScaleSpec uniform = parseScaleSpec("1.05");
  EXPECT_EQ(uniform.mode, ScaleSpec::Mode::Uniform);
  EXPECT_EQ(uniform.factor, 1.05);
  const ScaleSpec per_body = parseScaleSpec("thigh_r=1.1, upperarm_r = 0.9");
  EXPECT_EQ(per_body.mode, ScaleSpec::Mode::PerBody);
  EXPECT_EQ(per_body.bodies, (BodyScale{{"thigh_r", 1.1}, {"upperarm_r", 0.9}}));
  for (const char* bad : {"0", "-1", "-0.5", "abc", "1.1x", "", "thigh_r=0", "thigh_r=-2", "=1.1", "thigh_r",
                          "thigh_r=1,thigh_r=2", "thigh_r=nan"}) {
    EXPECT_THROW(parseScaleSpec(bad), Error) << "'" << bad << "'";
  }
  try {
    parseScaleSpec("0");
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("positive"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace kinefit
