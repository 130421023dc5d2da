// `kinefit synth --protocol kinepose` and `kinefit score` as library calls: the files the protocol
// writes, a truth scoring zero against itself, and clear errors for bad input.
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "kinefit/error.hpp"
#include "kinefit/evaluation.hpp"
#include "io/qpos_file.hpp"
#include "model/layout.hpp"
#include "model/model.hpp"
#include "util/npy.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {
namespace fs = std::filesystem;

// One protocol written once for the whole suite (it takes about a second).
class EvaluationCommandsTest : public test::MujocoFixture {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(test::makeTempDir() + "/protocol");
    ProtocolSynthCommand command;
    command.out = *dir_;
    command.model = test::repoPath("mjcf/kinepose_imvip22.xml");
    command.quiet = true;
    std::ostringstream out, err;
    status_ = runProtocolSynth(command, out, err);
    summary_ = new std::string(out.str());
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete summary_;
  }
  static std::string* dir_;
  static std::string* summary_;
  static int status_;

  ScoreCommand scoreOf(const std::string& name) const {
    ScoreCommand command;
    command.model = test::repoPath("mjcf/kinepose_imvip22.xml");
    command.qpos = *dir_ + "/truth/" + name + "_qpos.npy";
    command.truth = *dir_ + "/truth/" + name + "_qpos.npy";
    return command;
  }
  std::string run(const ScoreCommand& command) const {
    std::ostringstream out, err;
    EXPECT_EQ(runScore(command, out, err), 0);
    return out.str();
  }
};
std::string* EvaluationCommandsTest::dir_ = nullptr;
std::string* EvaluationCommandsTest::summary_ = nullptr;
int EvaluationCommandsTest::status_ = -1;

TEST_F(EvaluationCommandsTest, ProtocolSynthWritesTwentyFourSequencesBoundaryCasesAndManifest) {
  ASSERT_EQ(status_, 0);
  EXPECT_TRUE(contains(*summary_, "wrote 30 sequences of model kinepose_imvip22")) << *summary_;
  std::ifstream in(*dir_ + "/manifest.json");
  const nlohmann::json manifest = nlohmann::json::parse(in);
  ASSERT_EQ(manifest["sequences"].size(), 30u);
  int main = 0, boundary = 0;
  for (const auto& s : manifest["sequences"]) {
    (s["boundary_case"].get<int>() == 0 ? main : boundary)++;
    EXPECT_TRUE(fs::exists(*dir_ + "/" + s["keypoints"].get<std::string>())) << s["name"];
    EXPECT_TRUE(fs::exists(*dir_ + "/" + s["truth_qpos"].get<std::string>())) << s["name"];
    EXPECT_TRUE(fs::exists(*dir_ + "/" + s["truth_rotations"].get<std::string>())) << s["name"];
  }
  EXPECT_EQ(main, 24);
  EXPECT_EQ(boundary, 6);
  EXPECT_TRUE(fs::exists(*dir_ + "/keypoints/b_extbent_2.csv"));
  EXPECT_TRUE(fs::exists(*dir_ + "/keypoints/boundary1_b.csv"));
  int keypoint_files = 0;
  for (const auto& entry : fs::directory_iterator(*dir_ + "/keypoints")) {
    keypoint_files++;
    EXPECT_EQ(entry.path().extension(), ".csv");  // nothing of the truth among the inputs
  }
  EXPECT_EQ(keypoint_files, 30);
}

TEST_F(EvaluationCommandsTest, SynthNoiseMovesTheKeypointsAndNotTheTruth) {
  const std::string dir = test::makeTempDir();
  auto synth = [&](const std::string& name, double noise) {
    SynthCommand command;
    command.out = dir + "/" + name;
    command.model = test::repoPath("mjcf/humanoid.xml");
    command.format = "npy";
    command.frames = 50;
    command.noise = noise;
    command.quiet = true;
    std::ostringstream out, err;
    EXPECT_EQ(runSynth(command, out, err), 0);
    return command.out;
  };
  const std::string clean = synth("clean", 0), noisy = synth("noisy", 0.01);
  const NpyArray a = readNpy(clean + "/keypoints.npy"), b = readNpy(noisy + "/keypoints.npy");
  ASSERT_EQ(a.data.size(), b.data.size());
  double sum = 0;
  size_t count = 0;
  for (size_t i = 0; i < a.data.size(); ++i) {
    if (!std::isfinite(a.data[i])) continue;
    sum += (b.data[i] - a.data[i]) * (b.data[i] - a.data[i]);
    ++count;
  }
  EXPECT_NEAR(std::sqrt(sum / count), 0.01, 0.001);  // the deviation asked for
  EXPECT_EQ(readNpy(clean + "/truth_qpos.npy").data, readNpy(noisy + "/truth_qpos.npy").data);
  SynthCommand negative;
  negative.out = dir + "/bad";
  negative.noise = -0.01;
  std::ostringstream out, err;
  EXPECT_THROW(runSynth(negative, out, err), Error);
  SynthCommand above_nyquist = negative;
  above_nyquist.noise = 0.01;
  above_nyquist.lowpass_hz = 15;  // half of the default 30 fps
  EXPECT_THROW(runSynth(above_nyquist, out, err), Error);
}

// --opening-frames 9: every extended-and-bent sequence opens with frames 0-8 extended (then 3
// bent... as extendedPhasePattern has it); outside 1-11 it is refused before anything is written.
TEST_F(EvaluationCommandsTest, ProtocolSynthOpensTheExtendedSequencesWithTheGivenFrames) {
  ProtocolSynthCommand command;
  command.out = test::makeTempDir() + "/opening";
  command.model = test::repoPath("mjcf/kinepose_imvip22.xml");
  command.opening_frames = 9;
  command.quiet = true;
  std::ostringstream out, err;
  ASSERT_EQ(runProtocolSynth(command, out, err), 0) << err.str();
  const nlohmann::json manifest = nlohmann::json::parse(std::ifstream(command.out + "/manifest.json"));
  int extbent = 0;
  for (const auto& s : manifest["sequences"]) {
    if (s["boundary_case"].get<int>() != 0 || !s["extended_phases"].get<bool>()) continue;
    ++extbent;
    const std::vector<int> frames = s["extended_frames"].get<std::vector<int>>();
    ASSERT_GE(frames.size(), 10u) << s["name"];
    for (int f = 0; f < 9; ++f) EXPECT_EQ(frames[f], f) << s["name"];
    EXPECT_GT(frames[9], 9) << s["name"];  // frame 9 is bent
  }
  EXPECT_EQ(extbent, 12);
  command.out = test::makeTempDir() + "/too_long";
  command.opening_frames = 12;
  EXPECT_TRUE(contains(errorOf([&] { runProtocolSynth(command, out, err); }), "must be 1-11 frames"));
  EXPECT_FALSE(fs::exists(command.out + "/manifest.json"));
}

TEST_F(EvaluationCommandsTest, ProtocolSynthRejectsAnUnknownFormatAndMissingOut) {
  ProtocolSynthCommand command;
  const std::string dir = test::makeTempDir();
  command.out = dir;
  command.format = "bvh";
  std::ostringstream out, err;
  EXPECT_TRUE(contains(errorOf([&] { runProtocolSynth(command, out, err); }), "expected csv, npy or txt"));
  command.out.clear();
  command.format = "csv";
  EXPECT_TRUE(contains(errorOf([&] { runProtocolSynth(command, out, err); }), "--out DIR is required"));
  EXPECT_TRUE(fs::is_empty(dir));  // the bad format was refused before anything was written
}

TEST_F(EvaluationCommandsTest, TruthScoredAgainstItselfIsZero) {
  ScoreCommand command = scoreOf("c_extbent_1");
  command.keypoints = *dir_ + "/keypoints/c_extbent_1.csv";
  command.json_out = test::makeTempDir() + "/score.json";
  const std::string table = run(command);
  EXPECT_TRUE(contains(table, "over 14 bodies and 30 frames")) << table;
  EXPECT_TRUE(contains(table, "| **overall** | **0.0000** | **0.00** |")) << table;
  EXPECT_TRUE(contains(table, "PA-MPJPE")) << table;
  std::ifstream in(command.json_out);
  const nlohmann::json json = nlohmann::json::parse(in);
  EXPECT_EQ(json["mpjas_rad"].get<double>(), 0.0);
  EXPECT_LT(json["positions"]["pa_mpjpe"].get<double>(), 1e-9);
  EXPECT_EQ(json["bodies"].size(), 14u);
  EXPECT_EQ(json["inputs"]["joints"], "rotating");
}

TEST_F(EvaluationCommandsTest, QposScoredAgainstTheRotationsFileIsZero) {
  ScoreCommand command = scoreOf("boundary2_a");
  command.truth.clear();
  command.truth_rotations = *dir_ + "/truth/boundary2_a_rotations.npy";
  command.joints = "all";
  command.frames = "0:3";
  const std::string table = run(command);
  EXPECT_TRUE(contains(table, "over 19 bodies and 3 frames")) << table;
  EXPECT_TRUE(contains(table, "| **overall** | **0.0000** |")) << table;
}

TEST_F(EvaluationCommandsTest, DifferentSequencesScoreAboveZero) {
  ScoreCommand command = scoreOf("a_bent_1");
  command.truth = *dir_ + "/truth/a_bent_2_qpos.npy";
  std::ostringstream out, err;
  runScore(command, out, err);
  EXPECT_FALSE(contains(out.str(), "| **overall** | **0.0000**")) << out.str();
}

TEST_F(EvaluationCommandsTest, MismatchedFrameCountsAreAClearError) {
  ScoreCommand command = scoreOf("a_bent_1");
  command.truth = *dir_ + "/truth/boundary1_a_qpos.npy";
  std::ostringstream out, err;
  const std::string error = errorOf([&] { runScore(command, out, err); });
  EXPECT_TRUE(contains(error, "a_bent_1_qpos.npy has 30 frames, the truth")) << error;
  EXPECT_TRUE(contains(error, "boundary1_a_qpos.npy has 15")) << error;

  command = scoreOf("a_bent_1");
  command.keypoints = *dir_ + "/keypoints/boundary1_a.csv";
  const std::string keypoint_error = errorOf([&] { runScore(command, out, err); });
  EXPECT_TRUE(contains(keypoint_error, "boundary1_a.csv has 15 frames")) << keypoint_error;
}

TEST_F(EvaluationCommandsTest, AGroundTruthOfAnotherModelIsAClearError) {
  const auto humanoid = test::loadH36m17Model("mjcf/humanoid.xml");
  const std::string dir = test::makeTempDir();
  const QposTrajectory q = QposTrajectory::Zero(30, humanoid->mj->nq);
  std::ofstream(dir + "/humanoid_qpos.csv") << qposCsv(*humanoid, q, 30);
  writeNpy(dir + "/humanoid_qpos.npy", {30, static_cast<size_t>(humanoid->mj->nq)},
           std::vector<double>(q.data(), q.data() + q.size()));
  writeNpy(dir + "/humanoid_rotations.npy", {30, static_cast<size_t>(humanoid->mj->nbody - 1), 3, 3},
           std::vector<double>(30 * (humanoid->mj->nbody - 1) * 9, 0.0));
  std::ostringstream out, err;

  ScoreCommand command = scoreOf("a_bent_1");
  command.truth = dir + "/humanoid_qpos.csv";
  std::string error = errorOf([&] { runScore(command, out, err); });
  EXPECT_TRUE(contains(error, "not qpos of model kinepose_imvip22")) << error;
  EXPECT_TRUE(contains(error, "another model")) << error;

  command.truth = dir + "/humanoid_qpos.npy";
  error = errorOf([&] { runScore(command, out, err); });
  EXPECT_TRUE(contains(error, "has " + std::to_string(humanoid->mj->nq) + " columns, model kinepose_imvip22 has nq 35"))
      << error;

  command.truth.clear();
  command.truth_rotations = dir + "/humanoid_rotations.npy";
  error = errorOf([&] { runScore(command, out, err); });
  EXPECT_TRUE(contains(error, "bodies per frame, model kinepose_imvip22 has 19")) << error;
}

TEST_F(EvaluationCommandsTest, AnUnknownJointSetIsAClearError) {
  ScoreCommand command = scoreOf("a_bent_1");
  command.joints = "lower_limbs";
  std::ostringstream out, err;
  const std::string error = errorOf([&] { runScore(command, out, err); });
  EXPECT_TRUE(contains(error, "no body 'lower_limbs'")) << error;
  EXPECT_TRUE(contains(error, "rotating, all, or a comma list of: Pelvis, HipR")) << error;
}

TEST_F(EvaluationCommandsTest, MissingOrDoubleTruthAndBadFramesAreClearErrors) {
  std::ostringstream out, err;
  ScoreCommand command = scoreOf("a_bent_1");
  command.truth_rotations = *dir_ + "/truth/a_bent_1_rotations.npy";
  EXPECT_TRUE(contains(errorOf([&] { runScore(command, out, err); }), "exactly one ground truth"));
  command = scoreOf("a_bent_1");
  command.qpos.clear();
  EXPECT_TRUE(contains(errorOf([&] { runScore(command, out, err); }), "--qpos FILE"));
  command = scoreOf("a_bent_1");
  command.frames = "20:40";
  EXPECT_TRUE(contains(errorOf([&] { runScore(command, out, err); }), "the sequence has 30 frames"));
}

}  // namespace
}  // namespace kinefit::internal
