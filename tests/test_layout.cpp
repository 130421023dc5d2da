// Layout files (src/layout.hpp): the shipped h36m17 layout, and the messages for malformed ones.
#include <fstream>
#include <string>
#include <vector>

#include "error.hpp"
#include "layout.hpp"
#include "test_support.hpp"

namespace kinefit {
namespace {

// what() of the kinefit::Error that f throws, or "" when it throws none.
template <typename F>
std::string errorOf(F f) {
  try {
    f();
  } catch (const Error& error) {
    return error.what();
  }
  return "";
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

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

}  // namespace
}  // namespace kinefit
