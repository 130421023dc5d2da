// Layout files (src/layout.hpp): the shipped h36m17, coco17 and body25 layouts, virtual
// keypoints, aliases, and the messages for malformed ones.
#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <fstream>
#include <string>
#include <tuple>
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

const std::vector<std::string> kH36mOrder = {
    "pelvis", "hip_r", "knee_r", "ankle_r", "hip_l", "knee_l", "ankle_l", "spine", "thorax",
    "nose", "head", "shoulder_l", "elbow_l", "wrist_l", "shoulder_r", "elbow_r", "wrist_r"};

std::string shippedLayoutPath() { return test::repoPath("models/h36m17.xml"); }

TEST(LayoutTest, ShippedH36m17HasTheSeventeenKeypointsInHuman36mOrder) {
  const Layout layout = readLayout(shippedLayoutPath());
  EXPECT_EQ(layout.name, "h36m17");
  EXPECT_EQ(layout.path, shippedLayoutPath());
  EXPECT_EQ(layout.keypoints, kH36mOrder);
  for (size_t i = 0; i < kH36mOrder.size(); ++i) EXPECT_EQ(layout.keypointIndex(kH36mOrder[i]), static_cast<int>(i));
  EXPECT_EQ(layout.keypointIndex("neck"), -1);
}

TEST(LayoutTest, ShippedH36m17MapsOntoBothShippedModels) {
  const Layout layout = readLayout(shippedLayoutPath());
  ASSERT_EQ(layout.mappings.size(), 2u);
  EXPECT_EQ(layout.mappings[0].model, "kinefit_humanoid");
  EXPECT_EQ(layout.mappings[1].model, "kinepose_imvip22");
  for (const LayoutMapping& mapping : layout.mappings) {
    EXPECT_EQ(mapping.root_keypoint, "pelvis") << mapping.model;
    EXPECT_EQ(mapping.keypoint_site.size(), kH36mOrder.size()) << mapping.model;
    EXPECT_FALSE(mapping.local_links.empty()) << mapping.model;
    EXPECT_FALSE(mapping.global_links.empty()) << mapping.model;
  }
  const LayoutMapping& humanoid = layout.mappings[0];
  EXPECT_EQ(humanoid.keypoint_site[layout.keypointIndex("head")], "head_top");
  EXPECT_EQ(humanoid.local_links.size(), 16u);
  EXPECT_EQ(humanoid.global_links.size(), 8u);
  const LayoutMapping& imvip = layout.mappings[1];
  EXPECT_EQ(imvip.keypoint_site[layout.keypointIndex("nose")], "") << "imvip22 has no nose site";
  EXPECT_EQ(imvip.keypoint_site[layout.keypointIndex("thorax")], "Neck");
  EXPECT_EQ(imvip.local_links.size(), 16u);
  EXPECT_EQ(imvip.global_links.size(), 9u);
  // The first local link is pelvis -> hip_r, with the keypoints' own sites.
  const LayoutLink& first = imvip.local_links[0];
  EXPECT_EQ(first.keypoint_from, 0);
  EXPECT_EQ(first.keypoint_to, 1);
  EXPECT_EQ(first.site_from, "Pelvis");
  EXPECT_EQ(first.site_to, "HipR");
  EXPECT_GT(first.line, 0);
}

TEST(LayoutTest, SiteToOverridesTheKeypointsSiteForOneLink) {
  const Layout layout = readLayout(shippedLayoutPath());
  const LayoutMapping& imvip = layout.mappings[1];
  const int pelvis = layout.keypointIndex("pelvis");
  const int spine = layout.keypointIndex("spine");
  // <local from="pelvis" to="spine" site_to="SpineLow"/> but <global from="pelvis" to="spine"/>.
  bool found_local = false;
  for (const LayoutLink& link : imvip.local_links) {
    if (link.keypoint_from == pelvis && link.keypoint_to == spine) {
      found_local = true;
      EXPECT_EQ(link.site_from, "Pelvis");
      EXPECT_EQ(link.site_to, "SpineLow");
    }
  }
  EXPECT_TRUE(found_local);
  bool found_global = false;
  for (const LayoutLink& link : imvip.global_links) {
    if (link.keypoint_from == pelvis && link.keypoint_to == spine) {
      found_global = true;
      EXPECT_EQ(link.site_to, "SpineUp") << "without site_to the keypoint's own site is used";
    }
  }
  EXPECT_TRUE(found_global);
}

// A small layout: keypoints a, b, c; the mapping body is given by the caller.
std::string smallLayout(const std::string& mapping_body, const std::string& keypoints =
                                                             "  <keypoint name=\"a\"/>\n"
                                                             "  <keypoint name=\"b\"/>\n"
                                                             "  <keypoint name=\"c\"/>\n") {
  return "<layout name=\"small\">\n" + keypoints + "  <mapping model=\"m\" root=\"a\">\n" + mapping_body +
         "  </mapping>\n</layout>\n";
}

TEST(LayoutTest, ASmallValidLayoutReads) {
  const std::string dir = test::makeTempDir();
  const std::string path = writeFile(dir, "small.xml",
                                     smallLayout("    <site keypoint=\"a\" site=\"sa\"/>\n"
                                                 "    <site keypoint=\"b\" site=\"sb\"/>\n"
                                                 "    <local from=\"a\" to=\"b\"/>\n"
                                                 "    <global from=\"a\" to=\"c\" site_to=\"sc\"/>\n"));
  const Layout layout = readLayout(path);
  EXPECT_EQ(layout.name, "small");
  EXPECT_EQ(layout.keypoints, (std::vector<std::string>{"a", "b", "c"}));
  ASSERT_EQ(layout.mappings.size(), 1u);
  const LayoutMapping& mapping = layout.mappings[0];
  EXPECT_EQ(mapping.keypoint_site, (std::vector<std::string>{"sa", "sb", ""}));
  ASSERT_EQ(mapping.local_links.size(), 1u);
  EXPECT_EQ(mapping.local_links[0].line, 8);
  ASSERT_EQ(mapping.global_links.size(), 1u);
  EXPECT_EQ(mapping.global_links[0].site_from, "sa");
  EXPECT_EQ(mapping.global_links[0].site_to, "sc") << "site_to gives a site to an unmapped keypoint";
}

TEST(LayoutTest, SiteFromOverridesTheKeypointsSite) {
  const std::string dir = test::makeTempDir();
  const std::string path = writeFile(dir, "small.xml",
                                     smallLayout("    <site keypoint=\"a\" site=\"sa\"/>\n"
                                                 "    <site keypoint=\"b\" site=\"sb\"/>\n"
                                                 "    <local from=\"c\" to=\"b\" site_from=\"other\"/>\n"));
  const Layout layout = readLayout(path);
  ASSERT_EQ(layout.mappings.at(0).local_links.size(), 1u);
  EXPECT_EQ(layout.mappings[0].local_links[0].site_from, "other");
  EXPECT_EQ(layout.mappings[0].local_links[0].site_to, "sb");
}

TEST(LayoutTest, AMappingNamingAnUnknownKeypointIsAnErrorWithFileLineAndTheKnownKeypoints) {
  const std::string dir = test::makeTempDir();
  const std::string path = writeFile(dir, "unknown.xml",
                                     smallLayout("    <site keypoint=\"a\" site=\"sa\"/>\n"
                                                 "    <site keypoint=\"elbow\" site=\"se\"/>\n"
                                                 "    <local from=\"a\" to=\"b\"/>\n"));
  EXPECT_THROW(readLayout(path), Error);
  const std::string message = errorOf([&] { readLayout(path); });
  EXPECT_TRUE(contains(message, path)) << message;
  EXPECT_TRUE(contains(message, ":7:")) << "line of the bad <site>: " << message;
  EXPECT_TRUE(contains(message, "elbow")) << message;
  EXPECT_TRUE(contains(message, "a, b, c")) << "lists the known keypoints: " << message;
}

TEST(LayoutTest, AnUnknownKeypointInALinkNamesItsLine) {
  const std::string dir = test::makeTempDir();
  const std::string path = writeFile(dir, "unknown_link.xml",
                                     smallLayout("    <site keypoint=\"a\" site=\"sa\"/>\n"
                                                 "    <site keypoint=\"b\" site=\"sb\"/>\n"
                                                 "    <local from=\"a\" to=\"b\"/>\n"
                                                 "    <local from=\"a\" to=\"zz\"/>\n"));
  const std::string message = errorOf([&] { readLayout(path); });
  EXPECT_TRUE(contains(message, path + ":9:")) << message;
  EXPECT_TRUE(contains(message, "zz")) << message;
}

TEST(LayoutTest, ADuplicateKeypointIsAnError) {
  const std::string dir = test::makeTempDir();
  const std::string path =
      writeFile(dir, "duplicate.xml",
                smallLayout("    <site keypoint=\"a\" site=\"sa\"/>\n    <site keypoint=\"b\" site=\"sb\"/>\n"
                            "    <local from=\"a\" to=\"b\"/>\n",
                            "  <keypoint name=\"a\"/>\n  <keypoint name=\"b\"/>\n  <keypoint name=\"a\"/>\n"));
  EXPECT_THROW(readLayout(path), Error);
  const std::string message = errorOf([&] { readLayout(path); });
  EXPECT_TRUE(contains(message, path + ":4:")) << message;
  EXPECT_TRUE(contains(message, "'a'")) << message;
  EXPECT_TRUE(contains(message, "twice")) << message;
}

TEST(LayoutTest, AKeypointMappedTwiceIsAnError) {
  const std::string dir = test::makeTempDir();
  const std::string path = writeFile(dir, "twice.xml",
                                     smallLayout("    <site keypoint=\"a\" site=\"sa\"/>\n"
                                                 "    <site keypoint=\"a\" site=\"sb\"/>\n"
                                                 "    <local from=\"a\" to=\"b\" site_to=\"x\"/>\n"));
  const std::string message = errorOf([&] { readLayout(path); });
  EXPECT_TRUE(contains(message, path + ":7:")) << message;
  EXPECT_TRUE(contains(message, "mapped twice")) << message;
}

TEST(LayoutTest, AKeypointWithoutANameIsAnError) {
  const std::string dir = test::makeTempDir();
  const std::string path =
      writeFile(dir, "noname.xml",
                smallLayout("    <site keypoint=\"a\" site=\"sa\"/>\n    <site keypoint=\"b\" site=\"sb\"/>\n"
                            "    <local from=\"a\" to=\"b\"/>\n",
                            "  <keypoint name=\"a\"/>\n  <keypoint name=\"b\"/>\n  <keypoint label=\"c\"/>\n"));
  EXPECT_THROW(readLayout(path), Error);
  const std::string message = errorOf([&] { readLayout(path); });
  EXPECT_TRUE(contains(message, path + ":4:")) << message;
  EXPECT_TRUE(contains(message, "'name'")) << message;
}

TEST(LayoutTest, ALayoutWithoutANameIsAnError) {
  const std::string dir = test::makeTempDir();
  std::string text = smallLayout("    <site keypoint=\"a\" site=\"sa\"/>\n    <local from=\"a\" to=\"b\" site_to=\"x\"/>\n");
  text.replace(text.find(" name=\"small\""), 13, "");
  const std::string path = writeFile(dir, "nolayoutname.xml", text);
  const std::string message = errorOf([&] { readLayout(path); });
  EXPECT_TRUE(contains(message, path + ":1:")) << message;
  EXPECT_TRUE(contains(message, "'name'")) << message;
}

TEST(LayoutTest, ALinkUsingAnUnmappedKeypointWithoutSiteOverrideIsAnError) {
  const std::string dir = test::makeTempDir();
  const std::string path = writeFile(dir, "unmapped.xml",
                                     smallLayout("    <site keypoint=\"a\" site=\"sa\"/>\n"
                                                 "    <site keypoint=\"b\" site=\"sb\"/>\n"
                                                 "    <local from=\"a\" to=\"b\"/>\n"
                                                 "    <global from=\"a\" to=\"c\"/>\n"));
  EXPECT_THROW(readLayout(path), Error);
  const std::string message = errorOf([&] { readLayout(path); });
  EXPECT_TRUE(contains(message, path + ":9:")) << message;
  EXPECT_TRUE(contains(message, "a -> c")) << message;
  EXPECT_TRUE(contains(message, "site_from/site_to")) << "says how to fix it: " << message;
}

TEST(LayoutTest, TheUnmappedSideOfALinkMustBeOverridden) {
  // site_from does not help when the unmapped keypoint is the link's 'to' end.
  const std::string dir = test::makeTempDir();
  const std::string path = writeFile(dir, "wrong_override.xml",
                                     smallLayout("    <site keypoint=\"a\" site=\"sa\"/>\n"
                                                 "    <local from=\"a\" to=\"c\" site_from=\"s\"/>\n"));
  EXPECT_TRUE(contains(errorOf([&] { readLayout(path); }), path + ":7:"));
}

TEST(LayoutTest, MalformedXmlIsAnErrorNamingTheFile) {
  const std::string dir = test::makeTempDir();
  const std::string path = writeFile(dir, "broken.xml",
                                     "<layout name=\"x\">\n  <keypoint name=\"a\">\n</layout>\n");
  EXPECT_THROW(readLayout(path), Error);
  const std::string message = errorOf([&] { readLayout(path); });
  EXPECT_TRUE(contains(message, path)) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << "one line: " << message;
}

TEST(LayoutTest, AWrongRootElementIsAnError) {
  const std::string dir = test::makeTempDir();
  const std::string path = writeFile(dir, "mujoco.xml", "<mujoco model=\"m\"/>\n");
  const std::string message = errorOf([&] { readLayout(path); });
  EXPECT_TRUE(contains(message, path)) << message;
  EXPECT_TRUE(contains(message, "<layout>")) << message;
}

TEST(LayoutTest, FindLayoutResolvesAShippedName) {
  const Layout layout = findLayout("h36m17", test::repoPath("models"));
  EXPECT_EQ(layout.name, "h36m17");
  EXPECT_EQ(layout.keypoints.size(), 17u);
}

TEST(LayoutTest, FindLayoutOfAnUnknownNameListsTheShippedLayouts) {
  EXPECT_THROW(findLayout("nope", test::repoPath("models")), Error);
  const std::string message = errorOf([&] { findLayout("nope", test::repoPath("models")); });
  EXPECT_TRUE(contains(message, "'nope'")) << message;
  EXPECT_TRUE(contains(message, "h36m17")) << message;
}

TEST(LayoutTest, FindLayoutReadsAPath) {
  const Layout layout = findLayout(shippedLayoutPath(), "/nonexistent_models_dir");
  EXPECT_EQ(layout.name, "h36m17");
}

TEST(LayoutTest, FindLayoutOfAMissingPathNamesIt) {
  const std::string missing = test::makeTempDir() + "/missing_layout.xml";
  EXPECT_THROW(findLayout(missing, test::repoPath("models")), Error);
  const std::string message = errorOf([&] { findLayout(missing, test::repoPath("models")); });
  EXPECT_TRUE(contains(message, missing)) << message;
  EXPECT_TRUE(contains(message, "not found")) << message;
}

// ---- The h36m17 layout keeps its keypoints; aliases match Pose2Sim's marker names ----

// A layout whose keypoints a, b, c carry the given fallback attributes.
std::string fallbackLayout(const std::string& a, const std::string& b) {
  return "<layout name=\"f\">\n  <keypoint name=\"a\" " + a + "/>\n  <keypoint name=\"b\" " + b +
         "/>\n  <keypoint name=\"c\"/>\n  <mapping model=\"m\" root=\"a\">\n    <site keypoint=\"a\" site=\"sa\"/>\n"
         "    <site keypoint=\"b\" site=\"sb\"/>\n    <local from=\"a\" to=\"b\"/>\n  </mapping>\n</layout>\n";
}

TEST(LayoutTest, AFallbackNamesOtherInputKeypoints) {
  const std::string dir = test::makeTempDir();
  const Layout layout = readLayout(writeFile(dir, "f.xml", fallbackLayout("fallback=\"b c\"", "")));
  EXPECT_EQ(layout.fallback, (std::vector<std::vector<int>>{{1, 2}, {}, {}}));
  const auto error = [&](const std::string& a, const std::string& b) {
    return errorOf([&] { readLayout(writeFile(dir, "bad.xml", fallbackLayout(a, b))); });
  };
  EXPECT_TRUE(contains(error("fallback=\"x\"", ""), "bad.xml:2: fallback 'x' of keypoint 'a' must name another"));
  EXPECT_TRUE(contains(error("fallback=\"a b\"", ""), "fallback 'a' of keypoint 'a'"));
  EXPECT_TRUE(contains(error("fallback=\"b b\"", ""), "lists 'b' twice"));
  EXPECT_TRUE(contains(error("fallback=\"b\"", "fallback=\"c\""), "which has a fallback itself"));
}

TEST(LayoutTest, TheShippedPelvisFallsBackToTheHipMidpoint) {
  for (const char* name : {"h36m17", "body25"}) {
    const Layout layout = readLayout(test::repoPath(std::string("models/") + name + ".xml"));
    const int pelvis = layout.keypointIndex("pelvis");
    EXPECT_EQ(layout.fallback.at(pelvis),
              (std::vector<int>{layout.keypointIndex("hip_l"), layout.keypointIndex("hip_r")}))
        << name;
  }
}

TEST(LayoutTest, ShippedH36m17HasNoVirtualKeypointsAndPose2SimAliases) {
  const Layout layout = readLayout(shippedLayoutPath());
  EXPECT_EQ(layout.input_keypoints, 17);
  EXPECT_TRUE(layout.virtual_keypoints.empty());
  EXPECT_EQ(layout.inputNames(), kH36mOrder);
  ASSERT_EQ(layout.aliases.size(), 17u);
  ASSERT_EQ(layout.optional.size(), 17u);
  EXPECT_EQ(layout.aliases[layout.keypointIndex("hip_r")], std::vector<std::string>{"RHip"});
  EXPECT_EQ(layout.aliases[layout.keypointIndex("ankle_l")], (std::vector<std::string>{"LAnkle", "LFoot"}));
  // "Neck" would be ambiguous: Human3.6M calls keypoint 9 "Neck/Nose".
  EXPECT_TRUE(layout.aliases[layout.keypointIndex("thorax")].empty());
  EXPECT_TRUE(layout.aliases[layout.keypointIndex("nose")].empty());
  EXPECT_TRUE(layout.aliases[layout.keypointIndex("spine")].empty());
  for (size_t k = 0; k < 17; ++k) EXPECT_FALSE(layout.optional[k]) << kH36mOrder[k];
}

// ---- coco17 and body25 ----

const std::vector<std::string> kCocoOrder = {
    "nose",    "eye_l",   "eye_r",   "ear_l", "ear_r",  "shoulder_l", "shoulder_r", "elbow_l", "elbow_r",
    "wrist_l", "wrist_r", "hip_l",   "hip_r", "knee_l", "knee_r",     "ankle_l",    "ankle_r"};

const std::vector<std::string> kBody25Order = {
    "nose",   "thorax",    "shoulder_r",  "elbow_r",  "wrist_r", "shoulder_l", "elbow_l",
    "wrist_l", "pelvis",    "hip_r",       "knee_r",   "ankle_r", "hip_l",      "knee_l",
    "ankle_l", "eye_r",     "eye_l",       "ear_r",    "ear_l",   "big_toe_l",  "small_toe_l",
    "heel_l",  "big_toe_r", "small_toe_r", "heel_r"};

TEST(LayoutTest, ShippedCoco17ReadsSeventeenKeypointsInCocoOrderThenThreeVirtualOnes) {
  const Layout layout = findLayout("coco17", test::repoPath("models"));
  EXPECT_EQ(layout.name, "coco17");
  EXPECT_EQ(layout.input_keypoints, 17);
  EXPECT_EQ(layout.inputNames(), kCocoOrder);
  ASSERT_EQ(layout.keypoints.size(), 20u);
  EXPECT_EQ(layout.keypointIndex("pelvis"), 17);
  EXPECT_EQ(layout.keypointIndex("thorax"), 18);
  EXPECT_EQ(layout.keypointIndex("head_center"), 19);
  ASSERT_EQ(layout.virtual_keypoints.size(), 3u);
  const VirtualKeypoint& pelvis = layout.virtual_keypoints[0];
  EXPECT_EQ(pelvis.keypoint, 17);
  EXPECT_EQ(pelvis.sources, (std::vector<int>{layout.keypointIndex("hip_l"), layout.keypointIndex("hip_r")}));
  EXPECT_EQ(pelvis.weights, (std::vector<double>{0.5, 0.5}));
  EXPECT_GT(pelvis.line, 0);
  EXPECT_EQ(layout.virtual_keypoints[1].sources,
            (std::vector<int>{layout.keypointIndex("shoulder_l"), layout.keypointIndex("shoulder_r")}));
  // COCO's own names and OpenPose's are both accepted in files; only the face is optional.
  EXPECT_EQ(layout.aliases[layout.keypointIndex("eye_l")], (std::vector<std::string>{"left_eye", "LEye"}));
  EXPECT_EQ(layout.aliases[layout.keypointIndex("hip_r")], (std::vector<std::string>{"right_hip", "RHip"}));
  for (int k = 0; k < 17; ++k) EXPECT_EQ(layout.optional[k], k >= 1 && k <= 4) << kCocoOrder[k];
}

TEST(LayoutTest, ShippedBody25ReadsTwentyFiveKeypointsInOpenPoseOrder) {
  const Layout layout = findLayout("body25", test::repoPath("models"));
  EXPECT_EQ(layout.name, "body25");
  EXPECT_EQ(layout.input_keypoints, 25);
  EXPECT_EQ(layout.inputNames(), kBody25Order);
  ASSERT_EQ(layout.keypoints.size(), 26u);
  EXPECT_EQ(layout.keypointIndex("head_center"), 25);
  // OpenPose's Neck is the base of the neck, between the shoulders: the thorax.
  EXPECT_EQ(layout.aliases[1], std::vector<std::string>{"Neck"});
  EXPECT_EQ(layout.aliases[8], (std::vector<std::string>{"MidHip", "Hip", "mid_hip"}));
  for (const LayoutMapping& mapping : layout.mappings) EXPECT_EQ(mapping.root_keypoint, "pelvis") << mapping.model;
}

class ShippedLayoutOnModelTest : public test::MujocoFixture,
                                 public ::testing::WithParamInterface<std::tuple<std::string, std::string>> {};

// Every site a mapping names exists in its model, every link resolves, and the mapping chosen
// is the one written for that model.
TEST_P(ShippedLayoutOnModelTest, LoadsWithEveryNameResolving) {
  const auto& [layout_name, mjcf] = GetParam();
  const Layout layout = findLayout(layout_name, test::repoPath("models"));
  const auto model = loadModel(test::repoPath(mjcf), layout);
  ASSERT_TRUE(model);
  EXPECT_EQ(model->mapping.model, model->name);
  ASSERT_EQ(model->keypoint_site.size(), layout.keypoints.size());
  int mapped = 0;
  for (size_t k = 0; k < layout.keypoints.size(); ++k) {
    const std::string& site = model->mapping.keypoint_site[k];
    EXPECT_EQ(model->keypoint_site[k] >= 0, !site.empty()) << layout.keypoints[k];
    if (!site.empty()) {
      ++mapped;
      EXPECT_EQ(model->siteName(model->keypoint_site[k]), site);
    }
  }
  EXPECT_GE(mapped, 15);
  EXPECT_EQ(model->root_keypoint, layout.keypointIndex("pelvis"));
  EXPECT_EQ(model->layout_local_links, model->mapping.local_links.size());
  EXPECT_EQ(model->global_links.size(), model->mapping.global_links.size());
  EXPECT_GE(model->layout_local_links, 13u);
  EXPECT_GE(model->global_links.size(), 7u);
  for (const auto* links : {&model->local_links, &model->global_links}) {
    for (const SiteLink& link : *links) {
      EXPECT_GE(link.site_from, 0);
      EXPECT_GE(link.site_to, 0);
      EXPECT_NE(link.site_from, link.site_to);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(NewLayouts, ShippedLayoutOnModelTest,
                         ::testing::Combine(::testing::Values("coco17", "body25", "h36m17"),
                                            ::testing::Values("mjcf/humanoid.xml", "mjcf/kinepose_imvip22.xml")));

TEST_F(ShippedLayoutOnModelTest, KeypointsImvip22CannotRepresentStayUnmapped) {
  const auto model =
      loadModel(test::repoPath("mjcf/kinepose_imvip22.xml"), findLayout("body25", test::repoPath("models")));
  for (const char* name : {"nose", "eye_l", "eye_r", "ear_l", "ear_r", "big_toe_l", "heel_r"}) {
    EXPECT_EQ(model->keypoint_site[model->layout.keypointIndex(name)], -1) << name;
  }
  EXPECT_EQ(model->mapping.keypoint_site[model->layout.keypointIndex("head_center")], "Head");
  EXPECT_EQ(model->mapping.keypoint_site[model->layout.keypointIndex("thorax")], "Neck");
}

TEST_F(ShippedLayoutOnModelTest, OnTheHumanoidTheHipMidpointIsThePelvisSite) {
  // The virtual pelvis of coco17 is only right if the humanoid's pelvis site lies halfway
  // between its hip sites; check it in the rest pose.
  const auto model = loadModel(test::repoPath("mjcf/humanoid.xml"), findLayout("coco17", test::repoPath("models")));
  mjData* data = mj_makeData(model->mj.get());
  mj_kinematics(model->mj.get(), data);
  const auto site = [&](const char* name) {
    const int id = mj_name2id(model->mj.get(), mjOBJ_SITE, name);
    return Eigen::Vector3d(data->site_xpos[3 * id], data->site_xpos[3 * id + 1], data->site_xpos[3 * id + 2]);
  };
  EXPECT_LT((site("pelvis") - (site("hip_l") + site("hip_r")) / 2).norm(), 1e-9);
  EXPECT_LT((site("thorax") - (site("shoulder_l") + site("shoulder_r")) / 2).norm(), 1e-9);
  mj_deleteData(data);
}

// ---- Virtual keypoints, aliases and optional keypoints in small layouts ----

// A layout with keypoints a, b, c, extra children after them (virtual keypoints), and a mapping
// body; lines: 1 <layout>, 2-4 keypoints, 5.. the extras, then <mapping>.
std::string layoutWith(const std::string& extras, const std::string& mapping_body,
                       const std::string& root = "a") {
  return "<layout name=\"small\">\n"
         "  <keypoint name=\"a\"/>\n"
         "  <keypoint name=\"b\"/>\n"
         "  <keypoint name=\"c\"/>\n" +
         extras + "  <mapping model=\"m\" root=\"" + root + "\">\n" + mapping_body + "  </mapping>\n</layout>\n";
}

const char* kSmallMapping = "    <site keypoint=\"a\" site=\"sa\"/>\n    <site keypoint=\"b\" site=\"sb\"/>\n"
                            "    <local from=\"a\" to=\"b\"/>\n";

TEST(LayoutTest, VirtualKeypointsComeAfterTheInputKeypointsAndMappingsUseThem) {
  const std::string dir = test::makeTempDir();
  // Declared before a <keypoint> in the file, the virtual one still comes after all of them.
  const std::string path = writeFile(dir, "virtual.xml",
                                     "<layout name=\"v\">\n"
                                     "  <keypoint name=\"a\"/>\n"
                                     "  <virtual name=\"mid\" mean=\"a b\"/>\n"
                                     "  <keypoint name=\"b\"/>\n"
                                     "  <virtual name=\"w\" mean=\"a mid\" weights=\"1 3\"/>\n"
                                     "  <mapping model=\"m\" root=\"mid\">\n"
                                     "    <site keypoint=\"mid\" site=\"smid\"/>\n"
                                     "    <site keypoint=\"b\" site=\"sb\"/>\n"
                                     "    <local from=\"mid\" to=\"b\"/>\n"
                                     "    <global from=\"w\" to=\"b\" site_from=\"sw\"/>\n"
                                     "  </mapping>\n"
                                     "</layout>\n");
  const Layout layout = readLayout(path);
  EXPECT_EQ(layout.keypoints, (std::vector<std::string>{"a", "b", "mid", "w"}));
  EXPECT_EQ(layout.input_keypoints, 2);
  EXPECT_EQ(layout.inputNames(), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(layout.aliases.size(), 2u) << "aliases and optional flags are per input keypoint";
  EXPECT_EQ(layout.optional.size(), 2u);
  ASSERT_EQ(layout.virtual_keypoints.size(), 2u);
  EXPECT_EQ(layout.virtual_keypoints[0].keypoint, 2);
  EXPECT_EQ(layout.virtual_keypoints[0].line, 3);
  EXPECT_EQ(layout.virtual_keypoints[1].sources, (std::vector<int>{0, 2}));
  EXPECT_EQ(layout.virtual_keypoints[1].weights, (std::vector<double>{0.25, 0.75})) << "normalised by their sum";
  const LayoutMapping& mapping = layout.mappings.at(0);
  EXPECT_EQ(mapping.keypoint_site, (std::vector<std::string>{"", "sb", "smid", ""}));
  EXPECT_EQ(mapping.root_keypoint, "mid");
  EXPECT_EQ(mapping.local_links.at(0).keypoint_from, 2);
  EXPECT_EQ(mapping.global_links.at(0).site_from, "sw");
}

TEST(LayoutTest, AVirtualKeypointOfAnUnknownSourceIsAnErrorListingTheKnownKeypoints) {
  const std::string dir = test::makeTempDir();
  const std::string path =
      writeFile(dir, "unknown_source.xml", layoutWith("  <virtual name=\"mid\" mean=\"a elbow\"/>\n", kSmallMapping));
  EXPECT_THROW(readLayout(path), Error);
  const std::string message = errorOf([&] { readLayout(path); });
  EXPECT_TRUE(contains(message, path + ":5:")) << message;
  EXPECT_TRUE(contains(message, "'mid'")) << message;
  EXPECT_TRUE(contains(message, "'elbow'")) << message;
  EXPECT_TRUE(contains(message, "a, b, c")) << "lists what it may use: " << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

TEST(LayoutTest, AVirtualKeypointCannotUseOneDeclaredAfterIt) {
  const std::string dir = test::makeTempDir();
  const std::string path = writeFile(dir, "later.xml",
                                     layoutWith("  <virtual name=\"x\" mean=\"a y\"/>\n"
                                                "  <virtual name=\"y\" mean=\"b c\"/>\n",
                                                kSmallMapping));
  const std::string message = errorOf([&] { readLayout(path); });
  EXPECT_TRUE(contains(message, path + ":5:")) << message;
  EXPECT_TRUE(contains(message, "'y'")) << message;
}

TEST(LayoutTest, MalformedVirtualKeypointsAreErrorsNamingTheirLine) {
  const std::string dir = test::makeTempDir();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"  <virtual name=\"a\" mean=\"b c\"/>\n", "declared twice"},
      {"  <virtual name=\"m\" mean=\"b b\"/>\n", "lists 'b' twice"},
      {"  <virtual name=\"m\"/>\n", "'mean'"},
      {"  <virtual name=\"m\" mean=\"  \"/>\n", "needs keypoint names"},
      {"  <virtual mean=\"a b\"/>\n", "'name'"},
      {"  <virtual name=\"m\" mean=\"a b\" weights=\"1\"/>\n", "1 weights for 2 keypoints"},
      {"  <virtual name=\"m\" mean=\"a b\" weights=\"1 x\"/>\n", "weight 'x'"},
      {"  <virtual name=\"m\" mean=\"a b\" weights=\"1 -1\"/>\n", "sum to zero"},
      {"  <virtal name=\"m\" mean=\"a b\"/>\n", "unexpected <virtal>"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const std::string path = writeFile(dir, "bad" + std::to_string(i) + ".xml", layoutWith(cases[i].first, kSmallMapping));
    const std::string message = errorOf([&] { readLayout(path); });
    EXPECT_TRUE(contains(message, path + ":5:")) << cases[i].first << message;
    EXPECT_TRUE(contains(message, cases[i].second)) << cases[i].first << message;
  }
}

TEST(LayoutTest, NegativeWeightsExtrapolateAlongTheLine) {
  const std::string dir = test::makeTempDir();
  const std::string path = writeFile(
      dir, "extrapolate.xml", layoutWith("  <virtual name=\"m\" mean=\"a b\" weights=\"1.5 -0.5\"/>\n", kSmallMapping));
  EXPECT_EQ(readLayout(path).virtual_keypoints.at(0).weights, (std::vector<double>{1.5, -0.5}));
}

TEST(LayoutTest, AliasesAndOptionalFlagsAreReadPerKeypoint) {
  const std::string dir = test::makeTempDir();
  const std::string path = writeFile(dir, "alias.xml",
                                     "<layout name=\"alias\">\n"
                                     "  <keypoint name=\"hip_r\" alias=\"RHip  right_hip HIP_R\"/>\n"
                                     "  <keypoint name=\"ear_r\" alias=\"REar\" optional=\"true\"/>\n"
                                     "  <keypoint name=\"knee_r\" optional=\"false\"/>\n" +
                                         std::string("  <mapping model=\"m\" root=\"hip_r\">\n"
                                                     "    <site keypoint=\"hip_r\" site=\"s\"/>\n"
                                                     "    <local from=\"hip_r\" to=\"knee_r\" site_to=\"k\"/>\n"
                                                     "  </mapping>\n</layout>\n"));
  const Layout layout = readLayout(path);
  // HIP_R is the keypoint's own name in another case: matched anyway, so not kept as an alias.
  EXPECT_EQ(layout.aliases[0], (std::vector<std::string>{"RHip", "right_hip"}));
  EXPECT_EQ(layout.aliases[1], std::vector<std::string>{"REar"});
  EXPECT_TRUE(layout.aliases[2].empty());
  EXPECT_EQ(layout.optional, (std::vector<bool>{false, true, false}));
}

TEST(LayoutTest, AnAliasThatNamesAnotherKeypointIsAnError) {
  const std::string dir = test::makeTempDir();
  const std::string path = writeFile(dir, "clash.xml",
                                     "<layout name=\"clash\">\n"
                                     "  <keypoint name=\"hip_r\" alias=\"RHip\"/>\n"
                                     "  <keypoint name=\"hip_l\" alias=\"rhip\"/>\n"
                                     "  <mapping model=\"m\" root=\"hip_r\">\n"
                                     "    <site keypoint=\"hip_r\" site=\"s\"/>\n"
                                     "    <local from=\"hip_r\" to=\"hip_l\" site_to=\"k\"/>\n"
                                     "  </mapping>\n</layout>\n");
  const std::string message = errorOf([&] { readLayout(path); });
  EXPECT_TRUE(contains(message, path + ":3:")) << message;
  EXPECT_TRUE(contains(message, "'rhip'")) << message;
  EXPECT_TRUE(contains(message, "'hip_r'")) << message;
  EXPECT_TRUE(contains(message, "case-insensitively")) << message;
}

TEST(LayoutTest, AnOptionalFlagOtherThanTrueOrFalseIsAnError) {
  const std::string dir = test::makeTempDir();
  const std::string path = writeFile(
      dir, "optional.xml",
      smallLayout(kSmallMapping, "  <keypoint name=\"a\"/>\n  <keypoint name=\"b\" optional=\"maybe\"/>\n"
                                 "  <keypoint name=\"c\"/>\n"));
  const std::string message = errorOf([&] { readLayout(path); });
  EXPECT_TRUE(contains(message, path + ":3:")) << message;
  EXPECT_TRUE(contains(message, "maybe")) << message;
}

// A layout that loads (its XML is fine) but names a site the model lacks fails when it meets
// the model, with the model's sites listed.
TEST_F(ShippedLayoutOnModelTest, AMappingNamingASiteTheModelLacksIsAnErrorListingTheModelsSites) {
  const std::string dir = test::makeTempDir();
  const std::string path = writeFile(dir, "typo.xml",
                                     "<layout name=\"typo\">\n"
                                     "  <keypoint name=\"hip_l\"/>\n"
                                     "  <keypoint name=\"hip_r\"/>\n"
                                     "  <keypoint name=\"knee_r\"/>\n"
                                     "  <virtual name=\"pelvis\" mean=\"hip_l hip_r\"/>\n"
                                     "  <mapping model=\"kinefit_humanoid\" root=\"pelvis\">\n"
                                     "    <site keypoint=\"pelvis\" site=\"pelvis\"/>\n"
                                     "    <site keypoint=\"hip_r\" site=\"hip_r\"/>\n"
                                     "    <site keypoint=\"knee_r\" site=\"knee_right\"/>\n"
                                     "    <local from=\"pelvis\" to=\"hip_r\"/>\n"
                                     "    <local from=\"hip_r\" to=\"knee_r\"/>\n"
                                     "  </mapping>\n"
                                     "</layout>\n");
  const Layout layout = readLayout(path);
  EXPECT_THROW(loadModel(test::repoPath("mjcf/humanoid.xml"), layout), Error);
  const std::string message = errorOf([&] { loadModel(test::repoPath("mjcf/humanoid.xml"), layout); });
  EXPECT_TRUE(contains(message, path)) << message;
  EXPECT_TRUE(contains(message, "knee_right")) << message;
  EXPECT_TRUE(contains(message, "knee_r, ")) << "lists the model's sites: " << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

}  // namespace
}  // namespace kinefit::internal
