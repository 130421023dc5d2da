// The kinefit executable end to end: synth -> fit -> files, inspect, and every kind of bad input
// giving one clear error line, a non-zero exit and no output files.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "util/npy.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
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
  EXPECT_NE(fit.output.find("fit sequence: 20/20 frames"), std::string::npos) << fit.output;  // progress
  EXPECT_NE(fit.output.find("mean link-direction error"), std::string::npos) << fit.output;
  for (const char* file : {"qpos.csv", "qpos.npy", "fit.json"}) EXPECT_TRUE(fs::exists(dir + "/fit/" + file)) << file;
  const NpyArray qpos = readNpy(dir + "/fit/qpos.npy");
  EXPECT_EQ(qpos.shape[0], 20u);
}

TEST(CommandsTest, APose2SimTrcFitsWithTheShippedBody25LayoutAndWithLayoutAuto) {
  KINEFIT_REQUIRE_SHARED("data/pose2sim_demo_participant1_static_12f_body25b.trc");
  const std::string trc = test::sharedPath("data/pose2sim_demo_participant1_static_12f_body25b.trc");
  const std::string dir = test::makeTempDir();
  const CliRun body25 = kinefit("fit " + q(trc) + " --layout body25 --up y --out " + q(dir + "/body25"));
  ASSERT_EQ(body25.status, 0) << body25.output;
  const std::string note = "has no pelvis; derived it as pelvis = mean(hip_l, hip_r)";
  const size_t at = body25.output.find(note);
  EXPECT_NE(at, std::string::npos) << body25.output;
  EXPECT_EQ(body25.output.find(note, at + 1), std::string::npos) << "said once";
  std::ifstream json_file(dir + "/body25/fit.json");
  const nlohmann::json json = nlohmann::json::parse(json_file);
  EXPECT_EQ(json["derived_keypoints"], nlohmann::json::array({"pelvis = mean(hip_l, hip_r)"}));

  const CliRun automatic = kinefit("fit " + q(trc) + " --layout auto --up y --out " + q(dir + "/auto"));
  ASSERT_EQ(automatic.status, 0) << automatic.output;
  EXPECT_NE(automatic.output.find("layout auto: body25"), std::string::npos) << automatic.output;
  const CliRun quiet = kinefit("fit " + q(trc) + " --layout auto --up y --quiet --out " + q(dir + "/quiet"));
  EXPECT_EQ(quiet.output.find("layout auto"), std::string::npos) << quiet.output;
}

// Issue 15's feet that stand: on the Pose2Sim static trial (lab floor at y = 0, heel and toe
// markers on the shoes, the ankle keypoints 119 mm up) the lowest body geom rests 0-20 mm above
// the floor on average and never more than 10 mm below it, without --contacts: with --scale auto,
// in the OpenSim workflow (scale on the static trial, fit again with the scaled model) and with
// --ground auto, and unscaled with --ground 0 alone: there the legs are the model's, and the one
// shift that fits every keypoint (root_placement.hpp) lifts the body 15 mm where placing it by
// the root keypoint alone put it 5.1 mm into the floor (docs/decisions/2026-12-22-root-shift.md).
TEST(CommandsTest, ThePose2SimTrialStandsOnTheLabFloorInEveryWorkflow) {
  KINEFIT_REQUIRE_SHARED("data/pose2sim_demo_participant1_static_12f_body25b.trc");
  const std::string trc = test::sharedPath("data/pose2sim_demo_participant1_static_12f_body25b.trc");
  const std::string dir = test::makeTempDir();
  const std::string base = "fit " + q(trc) + " --layout body25b --up y --quiet ";
  const std::vector<std::pair<std::string, std::string>> workflows = {
      {"ground0", "--ground 0"},
      {"ground0_scaled", "--ground 0 --scale auto"},
      {"auto", ""},
      {"opensim", "--model " + q(dir + "/ground0_scaled/model_scaled.xml") + " --ground 0"}};
  for (const auto& [name, options] : workflows) {
    const CliRun run = kinefit(base + options + " --out " + q(dir + "/" + name));
    ASSERT_EQ(run.status, 0) << name << ": " << run.output;
    std::ifstream file(dir + "/" + name + "/fit.json");
    const nlohmann::json json = nlohmann::json::parse(file);
    auto frames = test::readCsvColumns(dir + "/" + name + "/frames.csv");  // the per-frame checks
    double sum = 0, lowest = 1e9;
    ASSERT_FALSE(frames["float_m"].empty()) << name;
    for (size_t f = 0; f < frames["float_m"].size(); ++f) {
      const double depth = std::stod(frames["floor_penetration_m"][f]);
      const double height = depth > 0 ? -depth : std::stod(frames["float_m"][f]);
      sum += height;
      lowest = std::min(lowest, height);
    }
    const double mean = sum / frames["float_m"].size();
    std::cout << name << ": lowest geom " << 1e3 * mean << " mm above the floor on average, " << 1e3 * lowest
              << " mm at the lowest; link error " << json["totals"]["mean_link_angle_deg"] << " deg\n";
    EXPECT_GE(mean, -1e-6) << name;  // --ground auto puts the floor at the fitted feet: 0 up to rounding
    EXPECT_LE(mean, 0.020) << name;
    EXPECT_GE(lowest, -0.010) << name;
    if (name == "auto") EXPECT_TRUE(json["ground"]["reliable"].get<bool>()) << json["ground"].dump();
  }
}

TEST(CommandsTest, SynthOpeningFramesNeedsTheProtocol) {
  const std::string dir = test::makeTempDir() + "/synth";
  const CliRun synth = kinefit("synth --out " + q(dir) + " --opening-frames 9 --quiet");
  EXPECT_EQ(synth.status, 2) << synth.output;
  EXPECT_NE(synth.output.find("--opening-frames shapes a protocol; give it with --protocol kinepose"), std::string::npos)
      << synth.output;
  EXPECT_FALSE(fs::exists(dir));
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
  EXPECT_FALSE(json.contains("frames")) << "per-frame detail is in frames.csv";
  EXPECT_EQ(test::readCsvColumns(dir + "/fit/frames.csv")["status"][2], "empty");
  // The default sequence fit reports the temporal terms it used: this input is too short for
  // autoTemporalTerms to measure the motion (no 5-frame stretch with every link), so the
  // fallbacks: lambda 1e-3, a quadratic term and no second differences; and with no bone length
  // to measure, the links that are not bones keep their weight.
  EXPECT_EQ(json["totals"]["temporal_lambda"].get<double>(), 1e-3);
  EXPECT_EQ(json["totals"]["temporal_threshold_rad"].get<double>(), 0.0);
  EXPECT_EQ(json["totals"]["temporal_penalty"], "quadratic");
  EXPECT_EQ(json["totals"]["temporal_acceleration"].get<double>(), 0.0);
  EXPECT_EQ(json["totals"]["unsteady_link_weight"].get<double>(), 1.0);
  // No noise measured either, so the bridges stay over missing keypoints.
  EXPECT_EQ(json["totals"]["keypoint_noise_rad"].get<double>(), 0.0);
  EXPECT_EQ(json["totals"]["bridges"], "missing");
  EXPECT_EQ(json["totals"]["limb_restarts"], 0);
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

// A synthetic sequence (CSV, z up, metres) with every keypoint lifted by lift metres.
std::string liftedSequence(const std::string& dir, double lift, int frames = 20) {
  const CliRun synth =
      kinefit("synth --out " + q(dir) + " --frames " + std::to_string(frames) + " --seed 3 --max-step 0.3 --quiet");
  EXPECT_EQ(synth.status, 0) << synth.output;
  std::ifstream in(dir + "/keypoints.csv");
  std::string header, line, text;
  std::getline(in, header);
  std::vector<bool> is_z;
  {
    std::istringstream cells(header);
    std::string cell;
    while (std::getline(cells, cell, ',')) is_z.push_back(cell.size() > 2 && cell.substr(cell.size() - 2) == "_z");
  }
  text = header + "\n";
  while (std::getline(in, line)) {
    std::istringstream cells(line);
    std::string cell;
    for (size_t c = 0; std::getline(cells, cell, ','); ++c) {
      char number[40];
      std::snprintf(number, sizeof number, "%.17g", std::stod(cell) + (is_z.at(c) ? lift : 0.0));
      text += (c ? "," : "") + std::string(number);
    }
    text += "\n";
  }
  const std::string path = dir + "/lifted.csv";
  writeText(path, text);
  return path;
}

nlohmann::json readJson(const std::string& path) { return nlohmann::json::parse(std::ifstream(path)); }

// Per frame, the height of the fitted body's lowest geom above the floor (negative: below it),
// from the per-frame table beside fit.json.
std::vector<double> lowestHeights(const std::string& fit_dir) {
  auto table = test::readCsvColumns(fit_dir + "/frames.csv");
  std::vector<double> heights;
  for (size_t f = 0; f < table.at("float_m").size(); ++f) {
    const std::string& above = table["float_m"][f];
    heights.push_back(above.empty() ? -std::stod(table["floor_penetration_m"][f]) : std::stod(above));
  }
  return heights;
}

TEST(CommandsTest, GroundAutoPutsLiftedFeetOnTheFloorAndNoneLeavesThemUp) {
  const std::string dir = test::makeTempDir();
  const std::string lifted = liftedSequence(dir, 1.0);
  const CliRun placed = kinefit("fit " + q(lifted) + " --out " + q(dir + "/auto"));
  ASSERT_EQ(placed.status, 0) << placed.output;
  EXPECT_NE(placed.output.find("ground: reliable"), std::string::npos) << placed.output;
  EXPECT_NE(placed.output.find("floor_penetration"), std::string::npos) << placed.output;  // the table
  const auto fit = readJson(dir + "/auto/fit.json");
  EXPECT_EQ(fit["ground"]["mode"], "auto");
  EXPECT_TRUE(fit["ground"]["applied"].get<bool>());
  EXPECT_TRUE(fit["ground"]["reliable"].get<bool>());
  EXPECT_LT(fit["ground"]["shift_m"].get<double>(), -0.9);
  const std::vector<double> heights = lowestHeights(dir + "/auto");
  EXPECT_EQ(heights.size(), 20u);
  for (double h : heights) EXPECT_NEAR(h, 0.0, 0.01);
  std::vector<std::string> names;
  for (const auto& check : fit["physics"]["checks"]) {
    names.push_back(check["name"]);
    for (const char* field : {"worst", "worst_frame", "mean", "threshold", "pass"}) EXPECT_TRUE(check.contains(field));
  }
  EXPECT_EQ(names, (std::vector<std::string>{"floor_penetration", "float", "self_penetration", "skating", "jitter",
                                              "joint_range", "link_angle"}));
  EXPECT_FALSE(fit["physics"].contains("per_frame")) << "per-frame values are in frames.csv";
  EXPECT_EQ(test::readCsvColumns(dir + "/auto/frames.csv")["link_angle_rad"].size(), 20u);

  const CliRun up = kinefit("fit " + q(lifted) + " --out " + q(dir + "/none") + " --ground none --quiet");
  ASSERT_EQ(up.status, 0) << up.output;
  EXPECT_EQ(up.output.find("floor_penetration  "), std::string::npos) << up.output;  // quiet: no table
  EXPECT_NE(up.output.find("physics: 1 of 7 checks FAIL"), std::string::npos) << up.output;  // float
  const auto raised = readJson(dir + "/none/fit.json");
  EXPECT_FALSE(raised["ground"]["applied"].get<bool>());
  for (double h : lowestHeights(dir + "/none")) EXPECT_GT(h, 0.9);
}

TEST(CommandsTest, GroundHeightIsInTheKeypointsFrame) {
  const std::string dir = test::makeTempDir();
  const std::string lifted = liftedSequence(dir, 1.0, 10);
  // The unlifted body's floor, 1 m up, moved to z = 0: the same as auto within the estimate.
  ASSERT_EQ(kinefit("fit " + q(lifted) + " --out " + q(dir + "/auto") + " --quiet").status, 0);
  ASSERT_EQ(kinefit("fit " + q(lifted) + " --out " + q(dir + "/none") + " --quiet --ground none").status, 0);
  ASSERT_EQ(kinefit("fit " + q(lifted) + " --out " + q(dir + "/height") + " --quiet --ground 1").status, 0);
  const auto height = readJson(dir + "/height/fit.json");
  const double scale = height["totals"]["root_scale"];
  EXPECT_NEAR(height["ground"]["shift_m"].get<double>(), -scale, 1e-12);
  const std::vector<double> none = lowestHeights(dir + "/none");
  const std::vector<double> given = lowestHeights(dir + "/height");
  // frames.csv has 9 significant digits.
  for (size_t f = 0; f < none.size(); ++f) EXPECT_NEAR(given[f], none[f] - scale, 1e-8);
}

// Worst per-frame value of a check in fit.json's physics section.
double worstOf(const nlohmann::json& fit, const std::string& name) {
  for (const auto& check : fit.at("physics").at("checks")) {
    if (check["name"] == name) return check["worst"].get<double>();
  }
  throw std::runtime_error("no check " + name);
}

double meanOf(const nlohmann::json& fit, const std::string& name) {
  for (const auto& check : fit.at("physics").at("checks")) {
    if (check["name"] == name) return check["mean"].get<double>();
  }
  throw std::runtime_error("no check " + name);
}

TEST(CommandsTest, ContactsKeepTheRealBaseballSwingOutOfTheFloorAndItself) {
  // Issue 5's acceptance on a real MotionBERT sequence: without --contacts the swing puts a toe
  // into the floor and the hands into each other; with it no frame penetrates by more than
  // 10 mm and the mean link-direction error grows by at most 1 degree.
  KINEFIT_REQUIRE_SHARED("data/motionbert_baseball_277f_h36m17.npy");
  const std::string dir = test::makeTempDir();
  const std::string input = q(test::sharedPath("data/motionbert_baseball_277f_h36m17.npy"));
  const CliRun plain = kinefit("fit " + input + " --up -y --quiet --algorithm frame --out " + q(dir + "/plain"));
  const CliRun contacts =
      kinefit("fit " + input + " --up -y --quiet --algorithm frame --contacts --out " + q(dir + "/contacts"));
  ASSERT_NE(plain.status, 2) << plain.output;
  ASSERT_NE(contacts.status, 2) << contacts.output;
  const auto before = readJson(dir + "/plain/fit.json");
  const auto after = readJson(dir + "/contacts/fit.json");
  EXPECT_TRUE(before["contacts"].is_null());
  EXPECT_GT(std::max(worstOf(before, "floor_penetration"), worstOf(before, "self_penetration")), 0.01);
  EXPECT_LE(worstOf(after, "floor_penetration"), 0.01);
  EXPECT_LE(worstOf(after, "self_penetration"), 0.01);
  EXPECT_LE(meanOf(after, "link_angle"), meanOf(before, "link_angle") + M_PI / 180);
  // The summary describes the output, not the fit before the stage.
  EXPECT_NEAR(after["totals"]["mean_link_angle_deg"].get<double>(), meanOf(after, "link_angle") * 180 / M_PI, 1e-9);
  EXPECT_GT(after["contacts"]["frames_refined"].get<int>(), 0);
  EXPECT_EQ(test::readCsvColumns(dir + "/contacts/frames.csv")["contact_iterations"].size(), 277u);
  EXPECT_TRUE(after["options"]["contacts"].get<bool>());
}

TEST(CommandsTest, TheAutomaticJitterCapMakesTheRealSwingNoRougherThanItsKeypoints) {
  // Issue 15, item 2: uncapped, the fit of the MotionBERT swing accelerates its sites about 13%
  // more than the keypoints (validate's jitter ratio). The lifter's bone lengths spread by 7%
  // with almost no noise, so the default (--jitter-cap auto) caps the ratio at 1 with a
  // stronger acceleration prior, for a small price in link-direction error, and validate agrees.
  KINEFIT_REQUIRE_SHARED("data/motionbert_baseball_277f_h36m17.npy");
  const std::string dir = test::makeTempDir();
  const std::string input = q(test::sharedPath("data/motionbert_baseball_277f_h36m17.npy"));
  const CliRun plain = kinefit("fit " + input + " --up -y --quiet --jitter-cap 0 --out " + q(dir + "/plain"));
  const CliRun capped = kinefit("fit " + input + " --up -y --out " + q(dir + "/capped"));
  ASSERT_NE(plain.status, 2) << plain.output;
  ASSERT_NE(capped.status, 2) << capped.output;
  const auto before = readJson(dir + "/plain/fit.json");
  const auto after = readJson(dir + "/capped/fit.json");
  EXPECT_TRUE(before["jitter_cap"].is_null());
  EXPECT_GT(worstOf(before, "jitter"), 0);
  const auto& cap = after["jitter_cap"];
  EXPECT_TRUE(cap["automatic"].get<bool>());
  EXPECT_EQ(cap["max_ratio"].get<double>(), 1.0);
  EXPECT_GT(cap["length_spread"].get<double>(), 2 * cap["length_spread_noise"].get<double>());
  EXPECT_GT(cap["before"].get<double>(), 1.05);
  EXPECT_LE(cap["after"].get<double>(), 1.0);
  EXPECT_GT(cap["acceleration"].get<double>(), before["totals"]["temporal_acceleration"].get<double>());
  EXPECT_EQ(after["totals"]["temporal_acceleration"], cap["acceleration"]);
  EXPECT_EQ(after["options"]["jitter_cap"].get<std::string>(), "auto");
  // It says so on stderr, with the progress of each capped run.
  EXPECT_NE(capped.output.find("jitter cap 1 (automatic: bone lengths spread 6.9% against noise 0.13%): jitter ratio 1.13"),
            std::string::npos) << capped.output;
  EXPECT_NE(capped.output.find("fit sequence, jitter cap: 277/277 frames"), std::string::npos) << capped.output;
  EXPECT_LE(meanOf(after, "link_angle"), meanOf(before, "link_angle") + 0.5 * M_PI / 180);
  const CliRun validate = kinefit("validate --model " + q(test::repoPath("mjcf/scene.xml")) + " --qpos " +
                                  q(dir + "/capped/qpos.npy") + " --keypoints " + input + " --up -y");
  EXPECT_NE(validate.output.find("keypoints' own"), std::string::npos) << validate.output;
  EXPECT_EQ(validate.output.find("FAIL jitter"), std::string::npos) << validate.output;
  expectFitError(test::sharedPath("data/motionbert_baseball_277f_h36m17.npy"), "--up -y --jitter-cap -1",
                 {"--jitter-cap '-1': expected auto, 0 (off) or a positive ratio"});
}

TEST(CommandsTest, TheContactAwareSwingWithAJitterCapPassesValidate) {
  // Issue 15, item 2: the contact stage adds roughness of its own (the swing's ratio goes from
  // about 1.13 to 1.27 with --contacts); under the automatic jitter cap the fit runs again
  // aiming below 1 by the stage's overshoot, and the written trajectory passes every check of
  // validate --keypoints: no floor or self penetration, no skating, no jitter the keypoints lack.
  KINEFIT_REQUIRE_SHARED("data/motionbert_baseball_277f_h36m17.npy");
  const std::string dir = test::makeTempDir();
  const std::string input = q(test::sharedPath("data/motionbert_baseball_277f_h36m17.npy"));
  const CliRun run = kinefit("fit " + input + " --up -y --quiet --contacts --out " + q(dir));
  ASSERT_EQ(run.status, 0) << run.output;
  const auto json = readJson(dir + "/fit.json");
  const auto& cap = json["jitter_cap"];
  EXPECT_GT(cap["refits"].get<int>(), 0) << cap.dump();
  EXPECT_LT(cap["fit_target"].get<double>(), 1.0);
  EXPECT_LE(cap["after_contacts"].get<double>(), 1.0);
  EXPECT_GT(json["contacts"]["sweeps"].get<int>(), 0);
  const CliRun validate = kinefit("validate --model " + q(test::repoPath("mjcf/scene.xml")) + " --qpos " +
                                  q(dir + "/qpos.npy") + " --keypoints " + input + " --up -y");
  EXPECT_EQ(validate.status, 0) << validate.output;
  EXPECT_NE(validate.output.find("all 7 checks pass"), std::string::npos) << validate.output;
}

TEST(CommandsTest, ContactSweepsCanBeTurnedOffAndANegativeCountIsAnError) {
  const std::string dir = test::makeTempDir();
  ASSERT_EQ(kinefit("synth --out " + q(dir) + " --frames 12 --quiet").status, 0);
  for (const int sweeps : {0, 3}) {
    const std::string out = dir + "/fit" + std::to_string(sweeps);
    const CliRun run = kinefit("fit " + q(dir + "/keypoints.csv") + " --contacts --contact-sweeps " +
                               std::to_string(sweeps) + " --quiet --out " + q(out));
    ASSERT_EQ(run.status == 2, false) << run.output;
    const auto json = readJson(out + "/fit.json");
    EXPECT_EQ(json["options"]["contact_sweeps"], sweeps);
    EXPECT_LE(json["contacts"]["sweeps"].get<int>(), sweeps);
    if (sweeps == 0) EXPECT_EQ(json["contacts"]["sweeps"], 0);
  }
  expectFitError(dir + "/keypoints.csv", "--contacts --contact-sweeps -1", {"--contact-sweeps must be 0 or more"});
}

TEST(CommandsTest, BadContactTermsAreAnError) {
  const std::string dir = test::makeTempDir();
  ASSERT_EQ(kinefit("synth --out " + q(dir) + " --frames 3 --quiet").status, 0);
  expectFitError(dir + "/keypoints.csv", "--contacts --contact-terms floor,walls",
                 {"--contact-terms", "'walls'", "floor, self and stance"});
}

TEST(CommandsTest, NoChecksLeavesPhysicsOut) {
  const std::string dir = test::makeTempDir();
  ASSERT_EQ(kinefit("synth --out " + q(dir) + " --frames 5 --quiet").status, 0);
  const CliRun fit = kinefit("fit " + q(dir + "/keypoints.csv") + " --out " + q(dir + "/fit") + " --no-checks --quiet");
  ASSERT_EQ(fit.status, 0) << fit.output;
  EXPECT_EQ(fit.output.find("physics:"), std::string::npos) << fit.output;
  EXPECT_TRUE(readJson(dir + "/fit/fit.json")["physics"].is_null());
}

TEST(CommandsTest, BadGroundScaleExportAndInitAreErrors) {
  const std::string dir = test::makeTempDir();
  ASSERT_EQ(kinefit("synth --out " + q(dir) + " --frames 3 --quiet").status, 0);
  const std::string input = dir + "/keypoints.csv";
  expectFitError(input, "--ground bogus", {"--ground 'bogus'", "auto, none or a height"});
  expectFitError(input, "--scale 0", {"scale", "positive", "0"});
  expectFitError(input, "--scale -1", {"scale", "positive", "-1"});
  expectFitError(input, "--export mot,bvh", {"unknown --export 'bvh'", "mot, poses, velocities or all"});
  expectFitError(input, "--init sitting", {"sitting", "keyframes are", "rest", "tpose"});
  expectFitError(input, "--keyframe 3", {"--keyframe 3", "3 frames"});
}

TEST(CommandsTest, ScaleAutoWritesTheScaledModel) {
  const std::string dir = test::makeTempDir();
  ASSERT_EQ(kinefit("synth --out " + q(dir) + " --frames 10 --quiet").status, 0);
  const CliRun fit = kinefit("fit " + q(dir + "/keypoints.csv") + " --out " + q(dir + "/fit") + " --scale auto --quiet");
  ASSERT_EQ(fit.status, 0) << fit.output;
  EXPECT_NE(fit.output.find("model_scaled.xml"), std::string::npos) << fit.output;
  ASSERT_TRUE(fs::exists(dir + "/fit/model_scaled.xml"));
  const CliRun inspect = kinefit("inspect " + q(dir + "/fit/model_scaled.xml"));
  EXPECT_EQ(inspect.status, 0) << inspect.output;
  EXPECT_TRUE(readJson(dir + "/fit/fit.json")["options"].contains("scaling"));
}

TEST(CommandsTest, ExportsAndAKeyframeThatInitRoundTrips) {
  const std::string dir = test::makeTempDir();
  ASSERT_EQ(kinefit("synth --out " + q(dir) + " --frames 12 --quiet").status, 0);
  const std::string input = dir + "/keypoints.csv";
  // Frame by frame (1b): a temporal mode's frame 2 also depends on frames 0 and 1, which the
  // second fit does not see.
  const CliRun fit =
      kinefit("fit " + q(input) + " --out " + q(dir + "/a") + " --algorithm 1b --export all --keyframe 2 --quiet");
  ASSERT_EQ(fit.status, 0) << fit.output;
  for (const char* file : {"joint_angles.mot", "body_poses_global.csv", "body_poses_local.csv", "body_velocities.csv",
                           "site_velocities.csv", "keyframe_2.xml"}) {
    EXPECT_TRUE(fs::exists(dir + "/a/" + file)) << file;
  }
  const NpyArray first = readNpy(dir + "/a/qpos.npy");
  const size_t nq = first.shape[1];
  const CliRun again = kinefit("fit " + q(input) + " --out " + q(dir + "/b") + " --algorithm 1b --frames 2: --quiet --init " +
                               q(dir + "/a/keyframe_2.xml"));
  ASSERT_EQ(again.status, 0) << again.output;
  const auto json = readJson(dir + "/b/fit.json");
  ASSERT_EQ(json["initial_qpos"].size(), nq);
  for (size_t i = 0; i < nq; ++i) EXPECT_NEAR(json["initial_qpos"][i].get<double>(), first.data[2 * nq + i], 1e-12) << i;
  // Started at the pose that was fitted to these keypoints, the fit stays there.
  const NpyArray second = readNpy(dir + "/b/qpos.npy");
  for (size_t i = 0; i < nq; ++i) EXPECT_NEAR(second.data[i], first.data[2 * nq + i], 2e-3) << i;
}

}  // namespace
}  // namespace kinefit::internal
