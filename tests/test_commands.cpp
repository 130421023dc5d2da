// The kinefit executable end to end: synth -> fit -> files, inspect, and every kind of bad input
// giving one clear error line, a non-zero exit and no output files.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "npy.hpp"
#include "test_support.hpp"

namespace kinefit {
namespace {
namespace fs = std::filesystem;

struct CliRun {
  int status;
  std::string output;
};

CliRun kinefit(const std::string& args) {
  CliRun run;
  run.status = test::runCommand(test::cliPath() + " " + args, &run.output);
  return run;
}

std::string q(const std::string& path) { return "'" + path + "'"; }

void writeText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// Lines of output that are kinefit errors.
int errorLines(const std::string& output) {
  std::istringstream in(output);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) n += line.rfind("kinefit: error:", 0) == 0;
  return n;
}

// Runs a fit expected to fail: exit non-zero, exactly one error line containing every expected
// fragment, and the output folder left without any file.
void expectFitError(const std::string& input, const std::string& extra, const std::vector<std::string>& fragments) {
  const std::string out = test::makeTempDir() + "/out";
  const CliRun run = kinefit("fit " + q(input) + " --out " + q(out) + " --quiet " + extra);
  EXPECT_NE(run.status, 0) << run.output;
  EXPECT_EQ(errorLines(run.output), 1) << run.output;
  for (const std::string& fragment : fragments) {
    EXPECT_NE(run.output.find(fragment), std::string::npos) << "missing '" << fragment << "' in: " << run.output;
  }
  EXPECT_FALSE(fs::exists(out + "/qpos.csv") || fs::exists(out + "/qpos.npy") || fs::exists(out + "/fit.json"));
}

std::string threeRows(int rows) {
  std::string text;
  for (int i = 0; i < rows; ++i) text += "0.1 0.2 " + std::to_string(i) + "\n";
  return text;
}

TEST(CommandsTest, SynthThenFitWritesTheThreeFilesAndASummary) {
  const std::string dir = test::makeTempDir();
  const CliRun synth = kinefit("synth --out " + q(dir) + " --frames 20 --seed 3 --quiet");
  ASSERT_EQ(synth.status, 0) << synth.output;
  const CliRun fit = kinefit("fit " + q(dir + "/keypoints.csv") + " --out " + q(dir + "/fit"));
  ASSERT_EQ(fit.status, 0) << fit.output;
  EXPECT_NE(fit.output.find("fit 1b: 20/20 frames"), std::string::npos) << fit.output;  // progress
  EXPECT_NE(fit.output.find("mean link-direction error"), std::string::npos) << fit.output;
  for (const char* file : {"qpos.csv", "qpos.npy", "fit.json"}) EXPECT_TRUE(fs::exists(dir + "/fit/" + file)) << file;
  const NpyArray qpos = readNpy(dir + "/fit/qpos.npy");
  EXPECT_EQ(qpos.shape[0], 20u);
}

TEST(CommandsTest, QuietFitPrintsNoProgress) {
  const std::string dir = test::makeTempDir();
  ASSERT_EQ(kinefit("synth --out " + q(dir) + " --frames 5 --format npy --quiet").status, 0);
  const CliRun fit = kinefit("fit " + q(dir + "/keypoints.npy") + " --out " + q(dir + "/fit") + " --quiet");
  ASSERT_EQ(fit.status, 0) << fit.output;
  EXPECT_EQ(fit.output.find("frames/s,"), std::string::npos) << fit.output;
}

TEST(CommandsTest, SingleEmptyFrameIsReportedNotAnError) {
  const std::string dir = test::makeTempDir();
  ASSERT_EQ(kinefit("synth --out " + q(dir) + " --frames 4 --format txt --quiet").status, 0);
  // Blank out frame 2 (rows 34..50) of the reference text layout.
  std::ifstream in(dir + "/keypoints.txt");
  std::string line, text;
  for (int row = 0; std::getline(in, line); ++row) text += (row >= 34 && row < 51 ? "nan nan nan" : line) + "\n";
  writeText(dir + "/holes.txt", text);
  const CliRun fit = kinefit("fit " + q(dir + "/holes.txt") + " --out " + q(dir + "/fit"));
  ASSERT_EQ(fit.status, 0) << fit.output;
  EXPECT_NE(fit.output.find("frame 2: no link vector"), std::string::npos) << fit.output;
  const auto json = nlohmann::json::parse(std::ifstream(dir + "/fit/fit.json"));
  EXPECT_EQ(json["totals"]["empty_frames"], nlohmann::json::array({2}));
  EXPECT_EQ(json["frames"][2]["status"], "empty");
}

TEST(CommandsTest, MissingInputFileIsNamed) {
  expectFitError("/nonexistent/keys.txt", "", {"/nonexistent/keys.txt"});
}

TEST(CommandsTest, RowCountNotAMultipleOfTheLayoutIsAnError) {
  const std::string file = test::makeTempDir() + "/short.txt";
  writeText(file, threeRows(16));
  expectFitError(file, "", {"short.txt", "16 rows", "17"});
}

TEST(CommandsTest, WrongNpyShapeIsAnError) {
  const std::string file = test::makeTempDir() + "/flat.npy";
  writeNpy(file, {4, 51}, std::vector<double>(204, 0.0));
  expectFitError(file, "", {"flat.npy", "(4, 51)"});
}

TEST(CommandsTest, IntegerNpyIsAnError) {
  const std::string file = test::makeTempDir() + "/ints.npy";
  std::string header = "{'descr': '<i4', 'fortran_order': False, 'shape': (1, 17, 3), }";
  header.append(128 - 10 - header.size() - 1, ' ');  // data starts at byte 128
  header += '\n';
  std::string bytes = std::string("\x93NUMPY\x01\x00", 8);
  bytes += static_cast<char>(header.size() & 0xff);
  bytes += static_cast<char>(header.size() >> 8);
  bytes += header;
  bytes += std::string(17 * 3 * 4, '\0');
  writeText(file, bytes);
  expectFitError(file, "", {"ints.npy", "<i4"});
}

TEST(CommandsTest, NoFrameWithKeypointsIsAnError) {
  const std::string file = test::makeTempDir() + "/nan.txt";
  std::string text;
  for (int i = 0; i < 34; ++i) text += "nan nan nan\n";
  writeText(file, text);
  expectFitError(file, "", {"nan.txt", "no frame has enough keypoints"});
}

TEST(CommandsTest, UnknownLayoutListsTheShippedOnes) {
  const std::string file = test::makeTempDir() + "/k.txt";
  writeText(file, threeRows(17));
  expectFitError(file, "--layout coco99", {"coco99", "h36m17"});
}

TEST(CommandsTest, MjcfThatMujocoRejectsShowsMujocosMessage) {
  const std::string dir = test::makeTempDir();
  writeText(dir + "/bad.xml",
            "<mujoco><worldbody><body><joint type='hinge' range='0 1'/><geom size='0.1'/></body></worldbody></mujoco>");
  writeText(dir + "/k.txt", threeRows(17));
  // MuJoCo 2.2.2 refuses a range without limited="true" (autolimits defaults to false).
  expectFitError(dir + "/k.txt", "--model " + q(dir + "/bad.xml"), {"bad.xml", "MuJoCo rejected", "limited"});
}

TEST(CommandsTest, LayoutNamingSitesTheModelLacksListsTheModelsSites) {
  const std::string dir = test::makeTempDir();
  writeText(dir + "/two.xml",
            "<layout name='two'><keypoint name='a'/><keypoint name='b'/>"
            "<mapping model='kinepose_imvip22' root='a'><site keypoint='a' site='Pelvis'/>"
            "<site keypoint='b' site='Nowhere'/><local from='a' to='b'/></mapping></layout>");
  writeText(dir + "/k.txt", threeRows(2));
  expectFitError(dir + "/k.txt", "--layout " + q(dir + "/two.xml") + " --model mjcf/kinepose_imvip22.xml",
                 {"Nowhere", "HipR"});
}

TEST(CommandsTest, BadUpAxisIsAnError) {
  const std::string file = test::makeTempDir() + "/k.txt";
  writeText(file, threeRows(17));
  expectFitError(file, "--up w", {"w"});
}

TEST(CommandsTest, InspectShowsJointsInDegreesAndTheLayoutCheck) {
  const CliRun run = kinefit("inspect mjcf/kinepose_imvip22.xml --layout h36m17");
  ASSERT_EQ(run.status, 0) << run.output;
  EXPECT_NE(run.output.find("nq 35, nv 34"), std::string::npos);
  EXPECT_NE(run.output.find("KneeR_y"), std::string::npos);
  EXPECT_NE(run.output.find("137.5"), std::string::npos);  // 2.4 rad
  EXPECT_NE(run.output.find("nose -> not mapped"), std::string::npos);
}

TEST(CommandsTest, FitsTheRealMotionBertSequences) {
  KINEFIT_REQUIRE_SHARED("data/motionbert_baseball_277f_h36m17.npy");
  const std::string dir = test::makeTempDir();
  const CliRun baseball = kinefit("fit " + q(test::sharedPath("data/motionbert_baseball_277f_h36m17.npy")) +
                               " --up -y --quiet --out " + q(dir + "/baseball"));
  EXPECT_EQ(baseball.status, 0) << baseball.output;
  EXPECT_NE(baseball.output.find("fitted 277 frames (0 empty)"), std::string::npos) << baseball.output;
  const CliRun cyclist = kinefit("fit " + q(test::sharedPath("data/motionbert_cyclist_fall_15f_h36m17.txt")) +
                              " --quiet --out " + q(dir + "/cyclist"));
  EXPECT_EQ(cyclist.status, 0) << cyclist.output;
  EXPECT_NE(cyclist.output.find("fitted 15 frames (0 empty)"), std::string::npos) << cyclist.output;
}

}  // namespace
}  // namespace kinefit
