// Loading an MJCF model and resolving a layout onto it (src/model.hpp).
#include <mujoco/mujoco.h>

#include <algorithm>
#include <iostream>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "kinefit/error.hpp"
#include "model/layout.hpp"
#include "model/model.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

std::string writeFile(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

Layout h36m17() { return readLayout(test::repoPath("models/h36m17.xml")); }

// A two-body model: a free root with a site and one hinge child with a site.
std::string tinyModel(const std::string& model_name, const std::string& root_joint) {
  return "<mujoco model=\"" + model_name +
         "\">\n"
         "  <compiler angle=\"radian\" autolimits=\"true\"/>\n"
         "  <worldbody>\n"
         "    <body name=\"base\">\n" +
         root_joint +
         "      <geom type=\"sphere\" size=\"0.1\"/>\n"
         "      <site name=\"sa\"/>\n"
         "      <body name=\"arm\" pos=\"0 0 0.3\">\n"
         "        <joint name=\"bend\" type=\"hinge\" axis=\"0 1 0\" range=\"-1 1\"/>\n"
         "        <geom type=\"capsule\" fromto=\"0 0 0 0 0 0.3\" size=\"0.05\"/>\n"
         "        <site name=\"sb\" pos=\"0 0 0.3\"/>\n"
         "      </body>\n"
         "    </body>\n"
         "  </worldbody>\n"
         "</mujoco>\n";
}

// A layout with keypoints a, b mapped onto sites sa, sb for model "tiny".
std::string tinyLayout() {
  return "<layout name=\"tiny\">\n"
         "  <keypoint name=\"a\"/>\n"
         "  <keypoint name=\"b\"/>\n"
         "  <mapping model=\"tiny\" root=\"a\">\n"
         "    <site keypoint=\"a\" site=\"sa\"/>\n"
         "    <site keypoint=\"b\" site=\"sb\"/>\n"
         "    <local from=\"a\" to=\"b\"/>\n"
         "  </mapping>\n"
         "</layout>\n";
}

class ModelTest : public test::MujocoFixture {};

TEST_F(ModelTest, Imvip22WithH36m17ResolvesItsOwnMapping) {
  const Layout layout = h36m17();
  const auto model = loadModel(test::repoPath("mjcf/kinepose_imvip22.xml"), layout);
  ASSERT_TRUE(model);
  EXPECT_EQ(model->name, "kinepose_imvip22");
  EXPECT_EQ(model->mapping.model, "kinepose_imvip22");
  EXPECT_EQ(model->root_keypoint, layout.keypointIndex("pelvis"));
  EXPECT_EQ(model->siteName(model->root_site), "Pelvis");
  EXPECT_EQ(model->bodyName(model->root_body), "Pelvis");
  EXPECT_EQ(model->jointName(model->root_joint), "root");
  EXPECT_EQ(model->root_qpos, 0);
  EXPECT_EQ(model->root_dof, 0);

  const LayoutMapping& mapping = layout.mappings[1];
  ASSERT_EQ(mapping.model, "kinepose_imvip22");
  EXPECT_EQ(model->layout_local_links, mapping.local_links.size());
  EXPECT_EQ(model->global_links.size(), mapping.global_links.size());
  for (size_t i = 0; i < model->layout_local_links; ++i) {
    EXPECT_EQ(model->siteName(model->local_links[i].site_from), mapping.local_links[i].site_from) << i;
    EXPECT_EQ(model->siteName(model->local_links[i].site_to), mapping.local_links[i].site_to) << i;
    EXPECT_EQ(model->local_links[i].keypoint_from, mapping.local_links[i].keypoint_from) << i;
    EXPECT_EQ(model->local_links[i].keypoint_to, mapping.local_links[i].keypoint_to) << i;
  }

  ASSERT_EQ(model->keypoint_site.size(), 17u);
  EXPECT_EQ(model->keypoint_site[layout.keypointIndex("nose")], -1) << "nose is not mapped on imvip22";
  EXPECT_EQ(model->siteName(model->keypoint_site[layout.keypointIndex("thorax")]), "Neck");
  // link_sites: distinct, and every link site is in it.
  for (size_t i = 0; i < model->link_sites.size(); ++i)
    for (size_t j = i + 1; j < model->link_sites.size(); ++j) EXPECT_NE(model->link_sites[i], model->link_sites[j]);
  for (const auto* links : {&model->local_links, &model->global_links})
    for (const SiteLink& link : *links)
      for (int site : {link.site_from, link.site_to})
        EXPECT_NE(std::find(model->link_sites.begin(), model->link_sites.end(), site), model->link_sites.end());
}

// After the layout's local links come the bridges: every two keypoints two or three bones apart
// in the keypoint tree that no link joins yet and whose sites lie along one chain of bodies, each
// counting only where all between them are missing.
TEST_F(ModelTest, BridgesJoinKeypointsTwoOrThreeBonesApart) {
  const Layout layout = h36m17();
  const auto model = loadModel(test::repoPath("mjcf/kinepose_imvip22.xml"), layout);
  std::vector<std::string> bridges;
  for (size_t i = model->layout_local_links; i < model->local_links.size(); ++i) {
    const SiteLink& link = model->local_links[i];
    ASSERT_TRUE(link.bridge()) << i;
    EXPECT_FALSE(link.bone) << i;
    EXPECT_EQ(link.site_from, model->keypoint_site[link.keypoint_from]);
    EXPECT_EQ(link.site_to, model->keypoint_site[link.keypoint_to]);
    std::string text = layout.keypoints[link.keypoint_from] + ">" + layout.keypoints[link.keypoint_to] + "/" +
                       layout.keypoints[link.over[0]];
    if (link.over[1] >= 0) text += "+" + layout.keypoints[link.over[1]];
    bridges.push_back(text);
  }
  for (size_t i = 0; i < model->layout_local_links; ++i) EXPECT_FALSE(model->local_links[i].bridge()) << i;
  std::sort(bridges.begin(), bridges.end());
  std::string all;
  for (const std::string& b : bridges) all += b + " ";
  std::cout << bridges.size() << " bridges: " << all << "\n";
  auto has = [&](const std::string& b) { return std::find(bridges.begin(), bridges.end(), b) != bridges.end(); };
  EXPECT_TRUE(has("hip_r>ankle_r/knee_r"));            // over the knee
  EXPECT_TRUE(has("pelvis>knee_l/hip_l"));             // over the hip
  EXPECT_TRUE(has("shoulder_l>wrist_l/elbow_l"));      // over the elbow
  EXPECT_TRUE(has("pelvis>ankle_l/hip_l+knee_l"));     // three bones apart
  EXPECT_TRUE(has("spine>wrist_r/shoulder_r+elbow_r"));
  EXPECT_TRUE(has("spine>head/thorax"));
  EXPECT_FALSE(has("pelvis>thorax/spine"));            // a global link joins them already
  EXPECT_FALSE(has("shoulder_l>shoulder_r/spine"));    // a local one does
  EXPECT_FALSE(has("hip_r>hip_l/pelvis"));             // the two hips are two branches of the body tree
  EXPECT_FALSE(has("knee_r>spine/hip_r+pelvis"));
  EXPECT_EQ(bridges.size(), 13u);
  for (const std::string& b : bridges) EXPECT_EQ(b.find("ankle_r>"), std::string::npos) << "the lower index first";
}

TEST_F(ModelTest, Imvip22QposNamesAreTheFreeJointThenTheHinges) {
  const auto model = loadModel(test::repoPath("mjcf/kinepose_imvip22.xml"), h36m17());
  const std::vector<std::string> names = model->qposNames();
  ASSERT_EQ(static_cast<int>(names.size()), model->mj->nq);
  ASSERT_EQ(names.size(), 35u);
  const std::vector<std::string> root = {"root_x", "root_y", "root_z", "root_qw", "root_qx", "root_qy", "root_qz"};
  for (size_t i = 0; i < root.size(); ++i) EXPECT_EQ(names[i], root[i]) << i;
  EXPECT_EQ(names[7], "HipR_z");
  EXPECT_EQ(names[8], "HipR_y");
  EXPECT_EQ(names[9], "HipR_x");
  EXPECT_EQ(names[10], "KneeR_y");
  EXPECT_EQ(names[34], "ElbowR_z");
  // Every hinge is a scalar joint with its range.
  ASSERT_EQ(model->scalar_joints.size(), 28u);
  EXPECT_EQ(model->variableCount(), 31);
  for (size_t i = 0; i < model->scalar_joints.size(); ++i) {
    const ScalarJoint& joint = model->scalar_joints[i];
    EXPECT_EQ(names[joint.qpos], model->jointName(joint.joint)) << i;
    EXPECT_LT(joint.lower, joint.upper) << i;
  }
  EXPECT_EQ(model->jointName(model->scalar_joints[3].joint), "KneeR_y");
  EXPECT_DOUBLE_EQ(model->scalar_joints[3].lower, 0.0);
  EXPECT_DOUBLE_EQ(model->scalar_joints[3].upper, 2.4);
}

TEST_F(ModelTest, AModelMujocoRejectsIsAnErrorWithMujocosMessage) {
  const std::string dir = test::makeTempDir();
  std::string text = tinyModel("tiny", "      <freejoint name=\"root\"/>\n");
  text.replace(text.find("autolimits=\"true\""), 17, "autolimits=\"false\"");  // range without limited
  const std::string path = writeFile(dir, "rejected.xml", text);
  EXPECT_THROW(loadMjcf(path), Error);
  const std::string message = errorOf([&] { loadModel(path, h36m17()); });
  EXPECT_TRUE(contains(message, path)) << message;
  EXPECT_TRUE(contains(message, "MuJoCo rejected")) << message;
  EXPECT_TRUE(contains(message, "has `range` but not `limited`")) << "MuJoCo's own text: " << message;
}

TEST_F(ModelTest, TheMessageForAModelMujocoRejectsIsOneLine) {
  const std::string dir = test::makeTempDir();
  std::string text = tinyModel("tiny", "      <freejoint name=\"root\"/>\n");
  text.replace(text.find("autolimits=\"true\""), 17, "autolimits=\"false\"");
  const std::string path = writeFile(dir, "rejected.xml", text);
  const std::string message = errorOf([&] { loadMjcf(path); });
  ASSERT_TRUE(contains(message, "MuJoCo rejected")) << message;
  // MuJoCo's message spans two lines ("...\nObject name = bend, id = 1, line = 9, ..."); error.hpp
  // promises a single-line message, so loadMjcf must join them (it once appended them unchanged).
  EXPECT_EQ(message.find('\n'), std::string::npos) << "multi-line message: " << message;
}

TEST_F(ModelTest, AMissingMjcfFileIsAnErrorNamingIt) {
  const std::string missing = test::makeTempDir() + "/no_such_model.xml";
  EXPECT_THROW(loadModel(missing, h36m17()), Error);
  const std::string message = errorOf([&] { loadMjcf(missing); });
  EXPECT_TRUE(contains(message, missing)) << message;
  EXPECT_TRUE(contains(message, "not found")) << message;
}

TEST_F(ModelTest, AMappingNamingSitesTheModelLacksListsThemAndTheModelsSites) {
  const std::string dir = test::makeTempDir();
  const std::string layout_path =
      writeFile(dir, "missing_site.xml",
                "<layout name=\"bad_sites\">\n"
                "  <keypoint name=\"pelvis\"/>\n"
                "  <keypoint name=\"hip_r\"/>\n"
                "  <mapping model=\"kinepose_imvip22\" root=\"pelvis\">\n"
                "    <site keypoint=\"pelvis\" site=\"Pelvis\"/>\n"
                "    <site keypoint=\"hip_r\" site=\"NoSuchSite\"/>\n"
                "    <local from=\"pelvis\" to=\"hip_r\"/>\n"
                "  </mapping>\n"
                "</layout>\n");
  const Layout layout = readLayout(layout_path);
  const std::string mjcf = test::repoPath("mjcf/kinepose_imvip22.xml");
  EXPECT_THROW(loadModel(mjcf, layout), Error);
  const std::string message = errorOf([&] { loadModel(mjcf, layout); });
  EXPECT_TRUE(contains(message, layout_path)) << message;
  EXPECT_TRUE(contains(message, "NoSuchSite")) << message;
  EXPECT_TRUE(contains(message, "HipR")) << "lists the model's sites: " << message;
  EXPECT_TRUE(contains(message, "WristL")) << "lists the model's sites: " << message;
  EXPECT_FALSE(contains(message, "lacks: Pelvis")) << "Pelvis exists: " << message;
}

TEST_F(ModelTest, AnOverriddenLinkSiteTheModelLacksIsAlsoReported) {
  const std::string dir = test::makeTempDir();
  const std::string layout_path =
      writeFile(dir, "missing_override.xml",
                "<layout name=\"bad_override\">\n"
                "  <keypoint name=\"pelvis\"/>\n"
                "  <keypoint name=\"hip_r\"/>\n"
                "  <mapping model=\"kinepose_imvip22\" root=\"pelvis\">\n"
                "    <site keypoint=\"pelvis\" site=\"Pelvis\"/>\n"
                "    <site keypoint=\"hip_r\" site=\"HipR\"/>\n"
                "    <local from=\"pelvis\" to=\"hip_r\" site_to=\"GhostSite\"/>\n"
                "  </mapping>\n"
                "</layout>\n");
  const std::string message =
      errorOf([&] { loadModel(test::repoPath("mjcf/kinepose_imvip22.xml"), readLayout(layout_path)); });
  EXPECT_TRUE(contains(message, "GhostSite")) << message;
}

TEST_F(ModelTest, AModelWithoutAFreeJointIsAnError) {
  const std::string dir = test::makeTempDir();
  const std::string mjcf = writeFile(dir, "fixed.xml", tinyModel("tiny", ""));
  const Layout layout = readLayout(writeFile(dir, "tiny_layout.xml", tinyLayout()));
  EXPECT_THROW(loadModel(mjcf, layout), Error);
  const std::string message = errorOf([&] { loadModel(mjcf, layout); });
  EXPECT_TRUE(contains(message, mjcf)) << message;
  EXPECT_TRUE(contains(message, "free joint")) << message;
}

TEST_F(ModelTest, ATinyModelWithAFreeJointLoads) {
  // The control for the test above: the same model with a free joint is fine.
  const std::string dir = test::makeTempDir();
  const std::string mjcf = writeFile(dir, "free.xml", tinyModel("tiny", "      <freejoint name=\"base_free\"/>\n"));
  const Layout layout = readLayout(writeFile(dir, "tiny_layout.xml", tinyLayout()));
  const auto model = loadModel(mjcf, layout);
  EXPECT_EQ(model->mapping.model, "tiny");
  EXPECT_EQ(model->scalar_joints.size(), 1u);
  EXPECT_EQ(model->qposNames(), (std::vector<std::string>{"base_free_x", "base_free_y", "base_free_z", "base_free_qw",
                                                          "base_free_qx", "base_free_qy", "base_free_qz", "bend"}));
  EXPECT_DOUBLE_EQ(model->scalar_joints[0].lower, -1.0);
  EXPECT_DOUBLE_EQ(model->scalar_joints[0].upper, 1.0);
}

TEST_F(ModelTest, ABallJointIsAnError) {
  const std::string dir = test::makeTempDir();
  std::string text = tinyModel("tiny", "      <freejoint name=\"root\"/>\n");
  text.replace(text.find("type=\"hinge\" axis=\"0 1 0\" range=\"-1 1\""), 38, "type=\"ball\"");
  const std::string mjcf = writeFile(dir, "ball.xml", text);
  const Layout layout = readLayout(writeFile(dir, "tiny_layout.xml", tinyLayout()));
  const std::string message = errorOf([&] { loadModel(mjcf, layout); });
  EXPECT_TRUE(contains(message, "ball joint")) << message;
  EXPECT_TRUE(contains(message, "'bend'")) << message;
}

TEST_F(ModelTest, AModelWhoseNameMatchesNoMappingUsesTheFirstMappingWhoseSitesFit) {
  // The scene includes the humanoid; MuJoCo names it "kinefit_scene", but its sites are the
  // humanoid's, so the kinefit_humanoid mapping is chosen.
  const auto model = loadModel(test::repoPath("mjcf/scene.xml"), h36m17());
  EXPECT_EQ(model->name, "kinefit_scene");
  EXPECT_EQ(model->mapping.model, "kinefit_humanoid");
  EXPECT_EQ(model->siteName(model->root_site), "pelvis");
  EXPECT_EQ(model->layout_local_links, 16u);
}

TEST_F(ModelTest, ARenamedModelWhoseSitesFitTheSecondMappingLoads) {
  // imvip22 renamed: the kinefit_humanoid mapping (first) does not fit, the imvip22 one does.
  std::ifstream in(test::repoPath("mjcf/kinepose_imvip22.xml"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t at = text.find("model=\"kinepose_imvip22\"");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 24, "model=\"renamed_chain\"");
  const std::string mjcf = writeFile(test::makeTempDir(), "renamed.xml", text);
  const auto model = loadModel(mjcf, h36m17());
  EXPECT_EQ(model->name, "renamed_chain");
  EXPECT_EQ(model->mapping.model, "kinepose_imvip22");
}

TEST_F(ModelTest, AModelNoMappingFitsIsAnErrorListingTheMappings) {
  const std::string dir = test::makeTempDir();
  const std::string mjcf = writeFile(dir, "other.xml", tinyModel("other", "      <freejoint name=\"root\"/>\n"));
  const std::string message = errorOf([&] { loadModel(mjcf, h36m17()); });
  EXPECT_TRUE(contains(message, "'other'")) << message;
  EXPECT_TRUE(contains(message, "kinefit_humanoid, kinepose_imvip22")) << message;
  EXPECT_TRUE(contains(message, "sa, sb")) << "lists the model's sites: " << message;
}

}  // namespace
}  // namespace kinefit::internal
