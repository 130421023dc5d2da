// kinefit::fitFile: a file fitted into a folder, whole when it is shorter than a chunk (bit for
// bit what fit + writeFitOutputs write) and a chunk at a time when longer (close to the whole
// fit, seams included; the checks, the floor and the tables as for the whole trajectory); bad
// input and stops leave nothing behind.
#include <csignal>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "eval/synthetic.hpp"
#include "io/qpos_file.hpp"
#include "kinefit/error.hpp"
#include "kinefit/fit_file.hpp"
#include "kinefit/interrupt.hpp"
#include "kinefit/keypoints.hpp"
#include "kinefit/option_text.hpp"
#include "kinefit/outputs.hpp"
#include "kinefit/validate.hpp"
#include "model/layout.hpp"
#include "physics/fit_physics.hpp"
#include "physics/ground.hpp"
#include "test_support.hpp"

namespace kinefit {
namespace {
namespace fs = std::filesystem;
using internal::test::readCsvColumns;

std::string fileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

std::vector<std::string> temporaryFiles(const std::string& dir) {
  std::vector<std::string> found;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.path().filename().string().find(".tmp-") != std::string::npos) found.push_back(entry.path().string());
  }
  return found;
}

class FitFileTest : public internal::test::MujocoFixture {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(internal::test::makeTempDir());
    const auto model = internal::test::loadH36m17Model("mjcf/humanoid.xml");
    internal::SyntheticOptions options;
    options.frames = 1200;
    options.seed = 7;
    options.max_step = 0.3 * M_PI / 180;  // slow enough that the feet dwell near their lowest: a floor to find
    internal::SyntheticMotion motion = internal::synthesizeMotion(*model, options);
    // Lifted 1 m, so that --ground auto has a floor to find and move.
    for (size_t i = 2; i < motion.keypoints.xyz.size(); i += 3) motion.keypoints.xyz[i] += 1.0;
    writeKeypoints(*dir_ + "/long.csv", motion.keypoints, model->layout.inputNames());
  }
  static void TearDownTestSuite() { delete dir_; }

  static FileFitOptions chunked() {
    FileFitOptions options;
    options.chunk_frames = 400;
    options.overlap_frames = 60;
    return options;
  }

  static std::string* dir_;
  Model model_ = Model::load("mjcf/humanoid.xml", "h36m17");
};
std::string* FitFileTest::dir_ = nullptr;

TEST_F(FitFileTest, ASequenceShorterThanAChunkIsFittedWholeBitForBit) {
  const std::string out = *dir_ + "/whole";
  FileFitOptions options;
  options.input.frames = parseFrameRange("100:400");
  const FileFit done = fitFile(model_, *dir_ + "/long.csv", out, options);
  EXPECT_EQ(done.chunks, 1);
  EXPECT_EQ(done.frames, 300);
  EXPECT_EQ(done.result.qpos.rows(), 300) << "a whole fit keeps its trajectory";
  // What the same fit in memory writes.
  const KeypointInput input = readKeypoints(model_, *dir_ + "/long.csv", options.input);
  FitOptions fit_options;
  fit_options.record["units_used"] = input.units;
  writeFitOutputs(*dir_ + "/memory", fit(model_, input.keypoints, fit_options));
  for (const char* file : {"/qpos.npy", "/qpos.csv", "/frames.csv"}) {
    EXPECT_TRUE(fileBytes(out + file) == fileBytes(*dir_ + "/memory" + file)) << file;
  }
}

TEST_F(FitFileTest, AChunkedFitIsCloseToTheWholeFitAndSmoothAcrossItsSeams) {
  const std::string out = *dir_ + "/chunked";
  const FileFit done = fitFile(model_, *dir_ + "/long.csv", out, chunked());
  EXPECT_EQ(done.chunks, 3);
  EXPECT_EQ(done.frames, 1200);
  EXPECT_EQ(done.result.qpos.rows(), 0) << "a chunked fit's trajectory is only in the folder";
  FileFitOptions whole;
  whole.chunk_frames = 0;
  fitFile(model_, *dir_ + "/long.csv", *dir_ + "/unchunked", whole);

  const QposFile a = readQpos(model_, out + "/qpos.npy"), b = readQpos(model_, *dir_ + "/unchunked/qpos.npy");
  ASSERT_EQ(a.qpos.rows(), 1200);
  ASSERT_EQ(a.qpos.cols(), b.qpos.cols());
  EXPECT_EQ(readQpos(model_, out + "/qpos.csv").qpos, a.qpos) << "qpos.csv and qpos.npy hold the same numbers";
  // The same fit: the same link error frame by frame, and the joints the keypoints see well (the
  // limbs' bends) the same. Joints they barely see (head roll, the trunk's twist) may settle
  // elsewhere in a fit with other context, as README "Method: the sequence mode" says.
  auto ta = readCsvColumns(out + "/frames.csv"), tb = readCsvColumns(*dir_ + "/unchunked/frames.csv");
  for (size_t f = 0; f < 1200; ++f) {
    ASSERT_NEAR(std::stod(ta["mean_link_angle_deg"][f]), std::stod(tb["mean_link_angle_deg"][f]), 0.05) << f;
  }
  const std::vector<std::string> names = model_.qposNames();
  for (size_t j = 0; j < names.size(); ++j) {
    if (names[j].find("knee") == std::string::npos && names[j].find("elbow") == std::string::npos) continue;
    EXPECT_LT((a.qpos.col(j) - b.qpos.col(j)).cwiseAbs().maxCoeff(), 0.01) << names[j];
  }
  const int joints = static_cast<int>(a.qpos.cols()) - 7;
  // At a seam (frames 400 and 800 start the second and third chunks) the trajectory moves no
  // more from one frame to the next than it does anywhere else.
  double typical = 0;
  for (int f = 1; f < 1200; ++f) {
    typical = std::max(typical, (a.qpos.row(f) - a.qpos.row(f - 1)).rightCols(joints).cwiseAbs().maxCoeff());
  }
  for (int seam : {400, 800}) {
    const double step = (a.qpos.row(seam) - a.qpos.row(seam - 1)).rightCols(joints).cwiseAbs().maxCoeff();
    EXPECT_LE(step, typical) << "seam " << seam;
    const double root_step = (a.qpos.row(seam) - a.qpos.row(seam - 1)).leftCols(3).norm();
    EXPECT_LT(root_step, 0.05) << "seam " << seam << ": the root moves on as before [m]";
  }
  const auto json = nlohmann::json::parse(fileBytes(out + "/fit.json"));
  EXPECT_EQ(json["totals"]["frames"], 1200);
  EXPECT_EQ(json["chunks"]["chunks"], 3);
  EXPECT_EQ(json["chunks"]["chunk_frames"], 400);
  EXPECT_EQ(json["chunks"]["overlap_frames"], 60);
  ASSERT_EQ(json["totals"]["root_shift_m"].size(), 3u) << "the first chunk's shift, used by every chunk";
  // The automatic jitter cap decides per chunk, and says so per chunk: the model's own motion is
  // a rigid skeleton's, so no chunk is capped.
  const auto& caps = json["jitter_cap"]["chunks"];
  ASSERT_EQ(caps.size(), 3u) << json["jitter_cap"].dump();
  int previous_first = -1;
  for (const auto& cap : caps) {
    EXPECT_TRUE(cap["automatic"].get<bool>());
    EXPECT_EQ(cap["max_ratio"].get<double>(), 0.0);
    EXPECT_LT(cap["length_spread"].get<double>(), 1e-6);
    EXPECT_GT(cap["first_frame"].get<int>(), previous_first);
    previous_first = cap["first_frame"].get<int>();
  }
  EXPECT_EQ(caps[0]["first_frame"].get<int>(), 0);
  EXPECT_EQ(readCsvColumns(out + "/frames.csv")["frame"].size(), 1200u);
  EXPECT_TRUE(temporaryFiles(out).empty());
}

TEST_F(FitFileTest, AChunkedFitsChecksAndFloorAreThoseOfItsWholeTrajectory) {
  const std::string out = *dir_ + "/checked";
  const FileFit done = fitFile(model_, *dir_ + "/long.csv", out, chunked());
  // The floor estimated chunk by chunk is the one under the whole written trajectory (shifted onto
  // z = 0 when the estimate was reliable).
  const GroundPlacement& ground = done.result.ground;
  ASSERT_TRUE(ground.estimated) << ground.reason;
  {
    internal::FitPhysics physics(done.result.model.shared());
    const GroundEstimate again =
        internal::groundFromSoles(internal::lowestFootPoints(physics, readQpos(model_, out + "/qpos.npy").qpos));
    EXPECT_NEAR(again.height, ground.estimate.height + ground.shift, 1e-9);
    EXPECT_EQ(again.contact_frames, ground.estimate.contact_frames);
    EXPECT_EQ(again.foot_frames, 1200);
  }
  // A given floor height moves every frame by the same amount.
  FileFitOptions lowered = chunked();
  lowered.fit.ground = parseGround("1.0");
  const FileFit placed = fitFile(model_, *dir_ + "/long.csv", *dir_ + "/height", lowered);
  FileFitOptions unplaced = chunked();
  unplaced.fit.ground = parseGround("none");
  fitFile(model_, *dir_ + "/long.csv", *dir_ + "/none", unplaced);
  const QposTrajectory h = readQpos(model_, *dir_ + "/height/qpos.npy").qpos, n = readQpos(model_, *dir_ + "/none/qpos.npy").qpos;
  const double scale = placed.result.report["totals"]["root_scale"];
  EXPECT_NEAR(placed.result.ground.shift, -scale, 1e-12);
  EXPECT_LT((h.col(2) - n.col(2) - Eigen::VectorXd::Constant(1200, -scale)).cwiseAbs().maxCoeff(), 1e-12);
  // validate on the written trajectory, with the keypoints, finds what the streamed checks found.
  const KeypointInput input = readKeypoints(model_, *dir_ + "/long.csv");
  const Validation whole = validate(model_, readQpos(model_, out + "/qpos.npy").qpos, &input.keypoints);
  ASSERT_EQ(whole.checks.size(), done.result.checks.size());
  for (size_t i = 0; i < whole.checks.size(); ++i) {
    const CheckSummary &w = whole.checks[i], &c = done.result.checks[i];
    EXPECT_EQ(c.name, w.name);
    EXPECT_NEAR(c.worst, w.worst, 1e-9) << c.name;
    EXPECT_NEAR(c.mean, w.mean, 1e-9) << c.name;
    // The jitter ratio compares with the keypoints at the first chunk's scale, validate at the
    // whole file's: the same to within the scales' difference.
    EXPECT_NEAR(c.value, w.value, c.name == "jitter" ? 0.02 * w.value : 1e-9) << c.name;
    EXPECT_EQ(c.pass, w.pass) << c.name;
    if (c.name != "link_angle") EXPECT_EQ(c.worst_frame, w.worst_frame) << c.name;
  }
  auto table = readCsvColumns(out + "/frames.csv");
  ASSERT_EQ(table["float_m"].size(), 1200u);
  EXPECT_EQ(table["jitter_m_s2"][0], "") << "not measured at the first frame";
  EXPECT_NE(table["jitter_m_s2"][400], "") << "measured across a seam";
  EXPECT_EQ(table["jitter_m_s2"][1199], "");
}

TEST_F(FitFileTest, ABadRowInTheLastChunkFailsBeforeAnyFittingAndWritesNothing) {
  std::ifstream in(*dir_ + "/long.csv");
  std::string text, line;
  for (int row = 0; std::getline(in, line); ++row) text += (row == 1150 ? line + ",oops" : line) + "\n";
  std::ofstream(*dir_ + "/broken.csv") << text;
  const std::string out = *dir_ + "/broken";
  std::ostringstream progress;
  const std::string message = errorOf([&] { fitFile(model_, *dir_ + "/broken.csv", out, chunked(), &progress); });
  EXPECT_TRUE(contains(message, *dir_ + "/broken.csv:1151: expected ")) << message;
  EXPECT_FALSE(contains(progress.str(), "fit:")) << "no chunk was fitted: " << progress.str();
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(FitFileTest, AChunkWithoutAnyFrameToFitKeepsThePoseBefore) {
  // Frames 340-859 without keypoints: the second chunk (fitted over 340-859) has nothing to fit.
  std::ifstream in(*dir_ + "/long.csv");
  std::string text, line;
  for (int row = -1; std::getline(in, line); ++row) {
    if (row >= 340 && row < 860) {
      const size_t commas = std::count(line.begin(), line.end(), ',');
      line = line.substr(0, line.find(',')) + std::string(commas, ',');
    }
    text += line + "\n";
  }
  std::ofstream(*dir_ + "/gap.csv") << text;
  const FileFit done = fitFile(model_, *dir_ + "/gap.csv", *dir_ + "/gap", chunked());
  EXPECT_EQ(done.chunks, 3);
  ASSERT_EQ(done.result.empty_frames.size(), 520u);
  EXPECT_EQ(done.result.empty_frames.front(), 340);
  EXPECT_EQ(done.result.empty_frames.back(), 859);
  const QposTrajectory qpos = readQpos(model_, *dir_ + "/gap/qpos.npy").qpos;
  EXPECT_EQ(qpos.row(340), qpos.row(700)) << "the empty chunk keeps the pose the chunk before had at its start";
  EXPECT_EQ(readCsvColumns(*dir_ + "/gap/frames.csv")["status"][600], "empty");
}

// A stream that asks for a stop as soon as anything is written to it: the first progress line.
class StopOnFirstLine : public std::streambuf {
 protected:
  int overflow(int c) override {
    requestStop(SIGINT);
    return c;
  }
};

TEST_F(FitFileTest, AStopDuringAChunkedFitWritesNothingAndLeavesNoScratchFile) {
  const std::string out = *dir_ + "/stopped";
  StopOnFirstLine buffer;
  std::ostream progress(&buffer);
  EXPECT_THROW(fitFile(model_, *dir_ + "/long.csv", out, chunked(), &progress), Interrupted);
  clearStopRequest();
  EXPECT_FALSE(fs::exists(out)) << "the folder it made is removed with its working files";
  fs::create_directories(out);
  std::ofstream(out + "/qpos.csv") << "an earlier result";
  EXPECT_THROW(fitFile(model_, *dir_ + "/long.csv", out, chunked(), &progress), Interrupted);
  clearStopRequest();
  EXPECT_EQ(fileBytes(out + "/qpos.csv"), "an earlier result");
  EXPECT_TRUE(temporaryFiles(out).empty());
}

}  // namespace
}  // namespace kinefit
