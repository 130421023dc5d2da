// The paper's synthetic protocol: speeds, phases, boundary cases, ranges, reproducibility and the
// files it writes.
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "kinefit/error.hpp"
#include "model/layout.hpp"
#include "util/npy.hpp"
#include "eval/protocol.hpp"
#include "eval/score.hpp"
#include "model/so3.hpp"
#include "test_support.hpp"
#include "model/workspace.hpp"

namespace kinefit::internal {
namespace {
namespace fs = std::filesystem;

// The protocol takes a few seconds to synthesise; share one run between the tests that only read.
class ProtocolTest : public test::MujocoFixture {
 protected:
  static void SetUpTestSuite() {
    model_ = test::loadH36m17Model("mjcf/kinepose_imvip22.xml");
    sequences_ = new std::vector<ProtocolSequence>(kineposeProtocol(*model_, ProtocolOptions()));
  }
  static void TearDownTestSuite() {
    delete sequences_;
    sequences_ = nullptr;
    model_.reset();
  }
  static std::shared_ptr<const Model> model_;
  static std::vector<ProtocolSequence>* sequences_;

  const ProtocolSequence& find(const std::string& name) {
    for (const auto& s : *sequences_) {
      if (s.name == name) return s;
    }
    throw std::runtime_error("no sequence " + name);
  }
};
std::shared_ptr<const Model> ProtocolTest::model_;
std::vector<ProtocolSequence>* ProtocolTest::sequences_ = nullptr;

// Equal element by element, NaN (an unmapped keypoint) matching NaN.
bool sameValues(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (!(a[i] == b[i] || (std::isnan(a[i]) && std::isnan(b[i])))) return false;
  }
  return true;
}

double rootStepAngle(const Model& model, const QposTrajectory& qpos, Eigen::Index f) {
  const Eigen::Quaterniond a = quaternionFromWxyz(qpos.row(f - 1).data() + model.root_qpos + 3);
  const Eigen::Quaterniond b = quaternionFromWxyz(qpos.row(f).data() + model.root_qpos + 3);
  return rotationAngle(a.toRotationMatrix(), b.toRotationMatrix());
}

TEST(ProtocolPattern, ExtendedPhasesAreThreeNineSixNineThreeOnThirtyFrames) {
  const std::vector<char> pattern = extendedPhasePattern(30);
  std::string text;
  for (char e : pattern) text += e ? 'E' : 'b';
  EXPECT_EQ(text, "EEEbbbbbbbbbEEEEEEbbbbbbbbbEEE");
}

TEST(ProtocolPattern, PatternScalesWithTheSequenceLength) {
  const std::vector<char> pattern = extendedPhasePattern(60);
  int extended = 0;
  for (char e : pattern) extended += e;
  EXPECT_EQ(extended, 24);  // 12 of 30, doubled
  EXPECT_TRUE(pattern[0] && pattern[5] && !pattern[6] && pattern[24] && pattern[35] && !pattern[36] && pattern[59]);
}

TEST(ProtocolPattern, ALongerOpeningReplacesTheFirstThreeExtendedFrames) {
  std::string text;
  for (char e : extendedPhasePattern(30, 9)) text += e ? 'E' : 'b';
  EXPECT_EQ(text, "EEEEEEEEEbbbEEEEEEbbbbbbbbbEEE");
  int extended = 0;
  for (char e : extendedPhasePattern(60, 6)) extended += e;
  EXPECT_EQ(extended, 30);  // 6 + 6 + 3 of 30, doubled
}

TEST(ProtocolPattern, SpeedsAreThePapersLimits) {
  EXPECT_DOUBLE_EQ(protocolMaxStep('a'), M_PI / 500);
  EXPECT_DOUBLE_EQ(protocolMaxStep('b'), M_PI / 200);
  EXPECT_DOUBLE_EQ(protocolMaxStep('c'), M_PI / 70);
  EXPECT_THROW(protocolMaxStep('d'), Error);
}

TEST_F(ProtocolTest, DefaultsGiveTwentyFourMainSequencesAndSixBoundaryCases) {
  ASSERT_EQ(sequences_->size(), 30u);
  int main_bent = 0, main_extbent = 0, boundary[3] = {0, 0, 0};
  for (const auto& s : *sequences_) {
    if (s.boundary_case == 0) {
      EXPECT_EQ(s.motion.qpos.rows(), 30) << s.name;
      (s.extended_phases ? main_extbent : main_bent)++;
    } else {
      EXPECT_EQ(s.motion.qpos.rows(), 15) << s.name;
      boundary[s.boundary_case]++;
    }
    EXPECT_EQ(s.motion.keypoints.frames, s.motion.qpos.rows()) << s.name;
    EXPECT_EQ(s.extended.size(), static_cast<size_t>(s.motion.qpos.rows())) << s.name;
  }
  EXPECT_EQ(main_bent, 12);
  EXPECT_EQ(main_extbent, 12);
  EXPECT_EQ(boundary[1], 3);
  EXPECT_EQ(boundary[2], 3);
  EXPECT_EQ(find("b_extbent_2").speed, 'b');
  EXPECT_EQ(find("boundary2_c").boundary_case, 2);
}

TEST_F(ProtocolTest, BaseMotionsReachTheirSpeedLimitWithinOnePercent) {
  for (const auto& s : *sequences_) {
    if (s.extended_phases) continue;
    const double step = largestJointStep(*model_, s.motion.qpos);
    EXPECT_NEAR(step / s.max_step, 1.0, 0.01) << s.name;
  }
}

TEST_F(ProtocolTest, BoundaryBaseMotionsReachTheirSpeedLimitInTheirBentFrames) {
  // Boundary sequences carry their phases; their bent frames are the base motion, so the step
  // between two bent frames is bounded by the limit and somewhere reaches most of it.
  for (const auto& s : *sequences_) {
    if (s.boundary_case == 0) continue;
    double largest = 0;
    for (Eigen::Index f = 1; f < s.motion.qpos.rows(); ++f) {
      if (s.extended[f] || s.extended[f - 1]) continue;
      for (const ScalarJoint& sj : model_->scalar_joints) {
        if (s.boundary_case == 1 && f >= 11 && sj.bend) continue;  // the halfway frame
        largest = std::max(largest, std::abs(s.motion.qpos(f, sj.qpos) - s.motion.qpos(f - 1, sj.qpos)));
      }
    }
    EXPECT_LE(largest, s.max_step * 1.001) << s.name;
    EXPECT_GT(largest, s.max_step * 0.3) << s.name;
  }
}

TEST_F(ProtocolTest, RootTurnsNoFasterThanTheSpeedLimitButDoesTurn) {
  for (const auto& s : *sequences_) {
    double largest = 0, total = 0;
    for (Eigen::Index f = 1; f < s.motion.qpos.rows(); ++f) {
      const double angle = rootStepAngle(*model_, s.motion.qpos, f);
      largest = std::max(largest, angle);
      total += angle;
    }
    EXPECT_LE(largest, s.max_step) << s.name;
    EXPECT_GT(total, 0.2 * s.max_step * (s.motion.qpos.rows() - 1)) << s.name;
  }
}

TEST_F(ProtocolTest, EveryJointStaysInsideItsRangeAndBentFramesKeepMinBend) {
  const double min_bend = SyntheticOptions().min_bend;
  for (const auto& s : *sequences_) {
    for (Eigen::Index f = 0; f < s.motion.qpos.rows(); ++f) {
      const bool halfway = s.boundary_case == 1 && !s.extended[f] && f == 11;
      for (const ScalarJoint& sj : model_->scalar_joints) {
        const double q = s.motion.qpos(f, sj.qpos);
        EXPECT_GE(q, sj.lower) << s.name << " frame " << f << " " << model_->jointName(sj.joint);
        EXPECT_LE(q, sj.upper) << s.name << " frame " << f << " " << model_->jointName(sj.joint);
        if (!sj.bend) continue;
        if (s.extended[f]) {
          EXPECT_EQ(q, 0.0) << s.name << " frame " << f << " " << model_->jointName(sj.joint);
        } else if (halfway) {
          EXPECT_GE(std::abs(q), 0.5 * min_bend - 1e-12) << s.name << " frame " << f;
        } else {
          EXPECT_GE(std::abs(q), min_bend - 1e-12) << s.name << " frame " << f << " " << model_->jointName(sj.joint);
        }
      }
    }
  }
}

TEST_F(ProtocolTest, ExtbentEqualsBentExceptBendJointsInExtendedFrames) {
  const ProtocolSequence& bent = find("c_bent_3");
  const ProtocolSequence& extbent = find("c_extbent_3");
  ASSERT_EQ(bent.motion.qpos.rows(), extbent.motion.qpos.rows());
  EXPECT_EQ(extbent.extended, extendedPhasePattern(30));
  int bend_joints = 0;
  for (const ScalarJoint& sj : model_->scalar_joints) bend_joints += sj.bend;
  EXPECT_EQ(bend_joints, 4);  // two knees, two elbows
  for (Eigen::Index f = 0; f < bent.motion.qpos.rows(); ++f) {
    for (Eigen::Index k = 0; k < bent.motion.qpos.cols(); ++k) {
      bool bend = false;
      for (const ScalarJoint& sj : model_->scalar_joints) bend |= sj.qpos == k && sj.bend;
      if (bend && extbent.extended[f]) {
        EXPECT_EQ(extbent.motion.qpos(f, k), 0.0);
        EXPECT_NE(bent.motion.qpos(f, k), 0.0);
      } else {
        EXPECT_EQ(extbent.motion.qpos(f, k), bent.motion.qpos(f, k)) << "frame " << f << " column " << k;
      }
    }
  }
}

TEST_F(ProtocolTest, KeypointsAreTheMappedSitesOfTheTruth) {
  Workspace ws(*model_);
  for (const std::string name : {"a_extbent_1", "boundary1_b", "boundary2_c"}) {
    const ProtocolSequence& s = find(name);
    std::vector<double> xyz(3 * s.motion.keypoints.keypoints);
    for (int f = 0; f < s.motion.keypoints.frames; ++f) {
      keypointsAt(*model_, ws, s.motion.qpos.row(f).transpose(), xyz.data());
      for (int k = 0; k < s.motion.keypoints.keypoints; ++k) {
        if (!s.motion.keypoints.present(f, k)) continue;
        const Eigen::Vector3d expected(xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]);
        EXPECT_LT((s.motion.keypoints.point(f, k) - expected).norm(), 1e-12) << name << " frame " << f;
      }
    }
  }
}

TEST_F(ProtocolTest, BoundaryCasesFollowTheSupplementsFramePattern) {
  std::string one, two;
  for (char e : find("boundary1_a").extended) one += e ? 'E' : 'b';
  for (char e : find("boundary2_a").extended) two += e ? 'E' : 'b';
  EXPECT_EQ(one, "bbbbbbbbbbbbEEE");  // frame 12 (1-based) is halfway, not extended
  EXPECT_EQ(two, "EEEbbbbbbbbbbbb");
  // The halfway frame of case 1 bends every bend joint half as far as the base motion would
  // have: between its (bent) neighbour's value and zero.
  const ProtocolSequence& s = find("boundary1_a");
  for (const ScalarJoint& sj : model_->scalar_joints) {
    if (!sj.bend) continue;
    EXPECT_GT(std::abs(s.motion.qpos(11, sj.qpos)), 0);
    EXPECT_LT(std::abs(s.motion.qpos(11, sj.qpos)), std::abs(s.motion.qpos(10, sj.qpos)));
  }
}

TEST_F(ProtocolTest, SameSeedSameSequencesOtherSeedOtherSequences) {
  ProtocolOptions options;
  options.sequences_per_speed = 1;
  const auto a = kineposeProtocol(*model_, options);
  options.seed = 2;
  const auto c = kineposeProtocol(*model_, options);
  // The default run used the same seed 1, so its first sequences must be identical.
  ASSERT_EQ(a.size(), 12u);
  EXPECT_EQ(a[0].name, (*sequences_)[0].name);
  EXPECT_EQ((a[0].motion.qpos - (*sequences_)[0].motion.qpos).norm(), 0.0);
  EXPECT_TRUE(sameValues(a[0].motion.keypoints.xyz, (*sequences_)[0].motion.keypoints.xyz));
  EXPECT_EQ((a.back().motion.qpos - sequences_->back().motion.qpos).norm(), 0.0);
  EXPECT_GT((a[0].motion.qpos - c[0].motion.qpos).norm(), 0.1);
}

TEST_F(ProtocolTest, RetimingReachesTheLimitForOtherSeedsAndTheHumanoid) {
  const auto humanoid = loadModel(test::repoPath("mjcf/humanoid.xml"), model_->layout);
  for (uint64_t seed : {2, 3, 4}) {
    ProtocolOptions options;
    options.seed = seed;
    options.sequences_per_speed = 2;
    for (const Model* model : {model_.get(), humanoid.get()}) {
      for (const auto& s : kineposeProtocol(*model, options)) {
        if (s.extended_phases) continue;
        EXPECT_NEAR(largestJointStep(*model, s.motion.qpos) / s.max_step, 1.0, 1e-3) << model->name << " " << s.name;
      }
    }
  }
}

TEST_F(ProtocolTest, SequencesOfOneSpeedDiffer) {
  EXPECT_GT((find("b_bent_1").motion.qpos - find("b_bent_2").motion.qpos).norm(), 0.1);
}

TEST_F(ProtocolTest, TooShortSequencesAreAnError) {
  ProtocolOptions options;
  options.frames = 1;
  EXPECT_THROW(kineposeProtocol(*model_, options), Error);
}

TEST_F(ProtocolTest, AnOpeningOfNineFramesExtendsTheLimbsOfEveryExtbentSequenceFromTheStart) {
  ProtocolOptions options;
  options.sequences_per_speed = 1;
  options.opening_frames = 9;
  for (const ProtocolSequence& s : kineposeProtocol(*model_, options)) {
    if (!s.extended_phases || s.boundary_case != 0) continue;
    EXPECT_EQ(s.extended, extendedPhasePattern(30, 9)) << s.name;
  }
  for (int bad : {0, 12}) {
    options.opening_frames = bad;
    try {
      kineposeProtocol(*model_, options);
      ADD_FAILURE() << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("opening extended phase must be 1-11"), std::string::npos) << e.what();
    }
  }
}

TEST_F(ProtocolTest, WriteProtocolWritesKeypointsTruthAndManifestSeparately) {
  const std::string dir = test::makeTempDir();
  std::vector<ProtocolSequence> two = {find("a_bent_1"), find("boundary2_b")};
  writeProtocol(dir, *model_, two, "npy");
  const mjModel* m = model_->mj.get();
  for (const auto& s : two) {
    const NpyArray keypoints = readNpy(dir + "/keypoints/" + s.name + ".npy");
    EXPECT_EQ(keypoints.shape, (std::vector<size_t>{static_cast<size_t>(s.motion.keypoints.frames), 17, 3}));
    const NpyArray qpos = readNpy(dir + "/truth/" + s.name + "_qpos.npy");
    EXPECT_EQ(qpos.shape, (std::vector<size_t>{static_cast<size_t>(s.motion.qpos.rows()), static_cast<size_t>(m->nq)}));
    EXPECT_EQ(qpos.data, std::vector<double>(s.motion.qpos.data(), s.motion.qpos.data() + s.motion.qpos.size()));
    const NpyArray rotations = readNpy(dir + "/truth/" + s.name + "_rotations.npy");
    EXPECT_EQ(rotations.shape,
              (std::vector<size_t>{static_cast<size_t>(s.motion.qpos.rows()), static_cast<size_t>(m->nbody - 1), 3, 3}));
    EXPECT_EQ(rotations.data, bodyRotations(*model_, s.motion.qpos).data);
  }
  EXPECT_FALSE(fs::exists(dir + "/keypoints/a_bent_1_qpos.npy"));  // truth kept out of the inputs
  std::ifstream in(dir + "/manifest.json");
  const nlohmann::json manifest = nlohmann::json::parse(in);
  EXPECT_EQ(manifest["model"], "kinepose_imvip22");
  EXPECT_EQ(manifest["layout"], "h36m17");
  EXPECT_EQ(manifest["seed"], 1);
  EXPECT_EQ(manifest["bodies"].size(), static_cast<size_t>(m->nbody - 1));
  EXPECT_EQ(manifest["bodies"][0], "Pelvis");
  ASSERT_EQ(manifest["sequences"].size(), 2u);
  const auto& b2 = manifest["sequences"][1];
  EXPECT_EQ(b2["name"], "boundary2_b");
  EXPECT_EQ(b2["speed"], "b");
  EXPECT_EQ(b2["boundary_case"], 2);
  EXPECT_EQ(b2["frames"], 15);
  EXPECT_EQ(b2["extended_frames"], (nlohmann::json{0, 1, 2}));
  EXPECT_EQ(b2["keypoints"], "keypoints/boundary2_b.npy");
  EXPECT_DOUBLE_EQ(b2["max_step"].get<double>(), M_PI / 200);
  for (const auto& entry : fs::directory_iterator(dir + "/truth")) {
    EXPECT_EQ(entry.path().string().find(".tmp"), std::string::npos) << entry.path();
  }
}

TEST_F(ProtocolTest, UnknownFormatIsAnErrorNamingTheChoices) {
  try {
    writeProtocol(test::makeTempDir(), *model_, {find("a_bent_1")}, "bvh");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("csv, npy or txt"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace kinefit::internal
