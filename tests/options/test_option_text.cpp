// Option text as the CLI and the Python module take it: every form each parser reads, and a
// one-line error naming what it expected for anything else.
#include <gtest/gtest.h>

#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "kinefit/error.hpp"
#include "kinefit/option_text.hpp"
#include "test_support.hpp"

namespace kinefit {
namespace {

TEST(UpAxis, ParsesAllSignedAxes) {
  const std::vector<std::tuple<std::string, int, int>> cases = {
      {"x", 0, 1},   {"+x", 0, 1}, {"-x", 0, -1}, {"y", 1, 1},   {"+Y", 1, 1},
      {"-y", 1, -1}, {"z", 2, 1},  {"+z", 2, 1},  {"-Z", 2, -1}, {" -y ", 1, -1}};
  for (const auto& [text, axis, sign] : cases) {
    const UpAxis parsed = parseUpAxis(text);
    EXPECT_EQ(parsed.axis, axis) << text;
    EXPECT_EQ(parsed.sign, sign) << text;
  }
  for (const std::string bad : {"", "w", "xy", "+-x", "--y", "up", "2"}) {
    EXPECT_THROW(parseUpAxis(bad), Error) << bad;
  }
  try {
    parseUpAxis("w");
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("up axis 'w' is not supported; expected x, y or z"),
              std::string::npos)
        << error.what();
  }
}

TEST(Units, ParsesMetresCentimetresMillimetresAndAuto) {
  EXPECT_EQ(parseUnits("m"), 1.0);
  EXPECT_EQ(parseUnits("cm"), 0.01);
  EXPECT_EQ(parseUnits("mm"), 0.001);
  EXPECT_EQ(parseUnits("MM"), 0.001);
  EXPECT_EQ(parseUnits("auto"), 0.0);
  for (const std::string bad : {"", "in", "km", "metres", "0.01"})
    EXPECT_THROW(parseUnits(bad), Error) << bad;
  try {
    parseUnits("in");
    ADD_FAILURE() << "no exception";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("units 'in' are not supported; expected m, cm, mm or auto"),
              std::string::npos);
  }
}

TEST(ParseScale, ReadsEveryFormAndRejectsBadFactors) {
  EXPECT_EQ(parseScale("none").mode, ScaleSpec::Mode::None);
  EXPECT_EQ(parseScale("AUTO").mode, ScaleSpec::Mode::Auto);
  const ScaleSpec uniform = parseScale("1.05");
  EXPECT_EQ(uniform.mode, ScaleSpec::Mode::Uniform);
  EXPECT_EQ(uniform.factor, 1.05);
  const ScaleSpec per_body = parseScale("thigh_r=1.1, upperarm_r = 0.9");
  EXPECT_EQ(per_body.mode, ScaleSpec::Mode::PerBody);
  EXPECT_EQ(per_body.bodies, (std::map<std::string, double>{{"thigh_r", 1.1}, {"upperarm_r", 0.9}}));
  for (const char* bad : {"0", "-1", "-0.5", "abc", "1.1x", "", "thigh_r=0", "thigh_r=-2", "=1.1", "thigh_r",
                          "thigh_r=1,thigh_r=2", "thigh_r=nan"}) {
    EXPECT_THROW(parseScale(bad), Error) << "'" << bad << "'";
  }
  try {
    parseScale("0");
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("positive"), std::string::npos) << e.what();
  }
}

TEST(ParseGround, ReadsAutoNoneAndHeights) {
  EXPECT_EQ(parseGround("auto").mode, GroundSpec::Mode::Auto);
  EXPECT_EQ(parseGround("none").mode, GroundSpec::Mode::None);
  const GroundSpec low = parseGround("-0.02");
  EXPECT_EQ(low.mode, GroundSpec::Mode::Height);
  EXPECT_EQ(low.height, -0.02);
  EXPECT_NE(errorOf([] { parseGround("floor"); }).find("auto, none or a height"), std::string::npos);
  EXPECT_NE(errorOf([] { parseGround(""); }), "");
  EXPECT_NE(errorOf([] { parseGround("0.1m"); }), "");
}

TEST(ParseAlgorithm, ReadsEveryModeAndPatchSizes) {
  const std::vector<std::tuple<std::string, Algorithm, int>> cases = {
      {"sequence", Algorithm::FastSequence, 5}, {"frame", Algorithm::FastFrames, 5},
      {"1a", Algorithm::FromInitialPose, 5},    {"1b", Algorithm::FromPreviousFrame, 5},
      {"2_3", Algorithm::Patches, 3},           {"2_12", Algorithm::Patches, 12}};
  for (const auto& [text, algorithm, patch] : cases) {
    FitOptions options;
    parseAlgorithm(text, &options);
    EXPECT_EQ(options.algorithm, algorithm) << text;
    EXPECT_EQ(options.patch_frames, patch) << text;
    EXPECT_EQ(algorithmName(options.algorithm, options.patch_frames), text);
  }
  for (const char* bad : {"", "2_1", "2_", "3_3", "Sequence", "2_x", "1c"}) {
    FitOptions options;
    EXPECT_NE(errorOf([&] { parseAlgorithm(bad, &options); }).find("expected sequence, frame, 1a, 1b or 2_M"),
              std::string::npos)
        << bad;
  }
}

TEST(ParseFrameRange, ReadsBothEndsAsGivenAndRejectsAnythingElse) {
  EXPECT_FALSE(parseFrameRange("").begin);
  EXPECT_FALSE(parseFrameRange("").end);
  const FrameRange both = parseFrameRange(" -30 : +4 ");
  EXPECT_EQ(both.begin, -30);
  EXPECT_EQ(both.end, 4);
  EXPECT_EQ(parseFrameRange("5:").begin, 5);
  EXPECT_FALSE(parseFrameRange("5:").end);
  EXPECT_EQ(parseFrameRange(":7").end, 7);
  for (const char* bad : {"5", "1:2:3", "a:b", "1.5:3", "--1:", "12345678901:"}) {
    EXPECT_NE(errorOf([&] { parseFrameRange(bad); }).find("is not a frame range"), std::string::npos) << bad;
  }
}

TEST(ParseKeypointFormat, ReadsEveryFormat) {
  EXPECT_EQ(parseKeypointFormat("auto"), KeypointFormat::Auto);
  EXPECT_EQ(parseKeypointFormat("txt"), KeypointFormat::Text);
  EXPECT_EQ(parseKeypointFormat("text"), KeypointFormat::Text);
  EXPECT_EQ(parseKeypointFormat("npy"), KeypointFormat::Npy);
  EXPECT_EQ(parseKeypointFormat("csv"), KeypointFormat::Csv);
  EXPECT_EQ(parseKeypointFormat("trc"), KeypointFormat::Trc);
  EXPECT_NE(errorOf([] { parseKeypointFormat("bvh"); }).find("expected auto, txt, npy, csv or trc"), std::string::npos);
}

TEST(ParseContactTerms, ReadsAnySubsetAndRejectsOthers) {
  const ContactTerms floor = parseContactTerms("floor");
  EXPECT_TRUE(floor.floor);
  EXPECT_FALSE(floor.self);
  EXPECT_FALSE(floor.stance);
  const ContactTerms all = parseContactTerms("stance,self,floor");
  EXPECT_TRUE(all.floor && all.self && all.stance);
  EXPECT_NE(errorOf([] { parseContactTerms("floor,walls"); }).find("'walls'"), std::string::npos);
}

TEST(ParseExports, ReadsEachFileSetAndAll) {
  const ExportOptions none = parseExports("", -1);
  EXPECT_FALSE(none.mot || none.poses || none.velocities);
  const ExportOptions mot = parseExports("mot", 4);
  EXPECT_TRUE(mot.mot);
  EXPECT_FALSE(mot.poses || mot.velocities);
  EXPECT_EQ(mot.keyframe, 4);
  const ExportOptions all = parseExports("all", -1);
  EXPECT_TRUE(all.mot && all.poses && all.velocities);
  EXPECT_NE(errorOf([] { parseExports("mot,bvh", -1); }).find("unknown --export 'bvh'"), std::string::npos);
}

}  // namespace
}  // namespace kinefit
