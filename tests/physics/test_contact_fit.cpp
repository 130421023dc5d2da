// The contact stage of `kinefit fit --contacts` (src/contact_fit.hpp): its rows against finite
// differences, and what it does to trajectories that sink into the floor, cross their legs or
// slide a planted foot.
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "physics/contact_fit.hpp"
#include "kinefit/error.hpp"
#include "solve/link_loss.hpp"
#include "model/model.hpp"
#include "physics/physics_checks.hpp"
#include "eval/synthetic.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

class ContactFitTest : public test::MujocoFixture {
 protected:
  void SetUp() override {
    test::MujocoFixture::SetUp();
    model_ = loadModelAndLayout(test::repoPath("mjcf/scene.xml"), "h36m17");
    physics_ws_ = std::make_unique<PhysicsWorkspace>(*model_);
    physics_ = makePhysicsModel(model_, {}, physics_ws_.get());
  }

  const mjModel* mj() const { return model_->mj.get(); }
  int qposOf(const char* joint) const {
    const int id = mj_name2id(mj(), mjOBJ_JOINT, joint);
    if (id < 0) throw std::runtime_error(std::string("no joint ") + joint);
    return mj()->jnt_qposadr[id];
  }

  Eigen::VectorXd rest() const { return Eigen::Map<const Eigen::VectorXd>(mj()->qpos0, mj()->nq); }

  // Keypoints of every frame of q, from the model's own sites.
  KeypointSequence keypointsOf(const QposTrajectory& q) const {
    KeypointSequence k;
    k.frames = static_cast<int>(q.rows());
    k.keypoints = static_cast<int>(model_->layout.keypoints.size());
    k.xyz.assign(static_cast<size_t>(k.frames) * k.keypoints * 3, 0);
    Workspace ws(*model_);
    for (int f = 0; f < k.frames; ++f) {
      keypointsAt(*model_, ws, q.row(f).transpose(), &k.xyz[static_cast<size_t>(f) * k.keypoints * 3]);
    }
    return k;
  }

  CheckSeries check(const QposTrajectory& q, const KeypointSequence* k = nullptr) {
    return checkTrajectory(physics_, *physics_ws_, q, 30, k);
  }

  static double worst(const CheckSeries& s, double FrameChecks::*field) {
    double w = 0;
    for (const FrameChecks& c : s.frames) {
      if (std::isfinite(c.*field)) w = std::max(w, c.*field);
    }
    return w;
  }

  std::string columnName(const ContactModel& cm, int c) const {
    for (int j = 0; j < mj()->njnt; ++j) {
      if (mj()->jnt_dofadr[j] <= cm.columns.dofs[c] && cm.columns.dofs[c] < mj()->jnt_dofadr[j] + 1 + 5 * (mj()->jnt_type[j] == mjJNT_FREE)) {
        return model_->jointName(j);
      }
    }
    return "?";
  }

  // The options with only the named terms on.
  static ContactFitOptions only(bool floor, bool self, bool stance) {
    ContactFitOptions options;
    options.floor = floor;
    options.self = self;
    options.stance = stance;
    return options;
  }

  // The same, for a frame whose only reference is q itself.
  void expectRowsMatchFiniteDifferences(const Eigen::VectorXd& q, const ContactFitOptions& options, int min_rows) {
    const ContactModel cm(model_, physics_, options);
    ContactFrame frame;
    frame.fitted = q.data();
    expectRowsMatchFiniteDifferences(cm, q, frame, min_rows);
  }

  // Central differences of the contact rows along every column, against their Jacobian.
  void expectRowsMatchFiniteDifferences(const ContactModel& cm, const Eigen::VectorXd& q, const ContactFrame& frame,
                                        int min_rows) {
    ContactWorkspace cws(cm);
    contactCost(cm, cws, frame, q.data(), true);
    const int rows = cws.rows;
    ASSERT_GE(rows, min_rows);
    const Eigen::VectorXd r0 = cws.r.head(rows);
    const Eigen::MatrixXd J = cws.J.topRows(rows);
    const double h = 1e-6;
    Eigen::VectorXd step = Eigen::VectorXd::Zero(cm.columns.size());
    for (int c = 0; c < cm.columns.size(); ++c) {
      Eigen::VectorXd plus = q, minus = q;
      step.setZero();
      step[c] = h;
      applyColumnStep(*cm.model, cm.columns, step.data(), plus.data());
      step[c] = -h;
      applyColumnStep(*cm.model, cm.columns, step.data(), minus.data());
      contactCost(cm, cws, frame, plus.data(), false);
      ASSERT_EQ(cws.rows, rows) << "column " << c;
      const Eigen::VectorXd rp = cws.r.head(rows);
      contactCost(cm, cws, frame, minus.data(), false);
      ASSERT_EQ(cws.rows, rows) << "column " << c;
      const Eigen::VectorXd fd = (rp - cws.r.head(rows)) / (2 * h);
      for (int i = 0; i < rows; ++i) {
        EXPECT_NEAR(J(i, c), fd[i], 1e-5 * std::max(1.0, std::abs(fd[i])))
            << "row " << i << " column " << c << " (" << columnName(cm, c) << ")";
      }
    }
  }

  std::shared_ptr<const Model> model_;
  std::unique_ptr<PhysicsWorkspace> physics_ws_;
  PhysicsModel physics_;
};

TEST_F(ContactFitTest, FloorRowsMatchFiniteDifferences) {
  Eigen::VectorXd q = rest();
  q[2] -= 0.02;  // 2 cm into the floor; every geom tilted, so that no face or edge lies flat on it
  std::mt19937 random(3);                   // (there the depth has a kink and only one-sided
  std::uniform_real_distribution<double> tilt(-0.08, 0.08);  // derivatives)
  for (const ScalarJoint& joint : model_->scalar_joints) q[joint.qpos] = std::clamp(tilt(random), joint.lower, joint.upper);
  expectRowsMatchFiniteDifferences(q, only(true, false, true), 4);
}

TEST_F(ContactFitTest, SelfRowsMatchFiniteDifferences) {
  Eigen::VectorXd q = rest();
  q[2] += 0.05;  // in the air: only the crossed legs meet, their axes skew (where two capsule
  q[qposOf("hip_r_adduction")] = 0.35;  // axes intersect the depth has a kink)
  q[qposOf("hip_l_adduction")] = 0.28;
  q[qposOf("hip_r_flexion")] = 0.15;
  q[qposOf("knee_r_flexion")] = 0.4;
  expectRowsMatchFiniteDifferences(q, only(false, true, true), 1);
}

TEST_F(ContactFitTest, StanceRowsMatchFiniteDifferences) {
  Eigen::VectorXd q = rest();
  q[qposOf("hip_r_flexion")] = 0.1;
  const ContactModel cm(model_, physics_, only(false, false, true));
  ContactFrame frame;
  frame.fitted = q.data();
  for (int g : cm.foot_geoms) {
    frame.stance_geoms.push_back(g);
    frame.stance_positions.push_back(Eigen::Vector3d(0.01 * g, -0.02, 0));
  }
  expectRowsMatchFiniteDifferences(cm, q, frame, 2);
}

TEST_F(ContactFitTest, StandingModelLoweredIntoTheFloorIsLiftedOut) {
  QposTrajectory q(6, mj()->nq);
  for (int f = 0; f < 6; ++f) q.row(f) = rest().transpose();
  const KeypointSequence keypoints = keypointsOf(q);
  for (int f = 0; f < 6; ++f) q(f, 2) -= 0.03;
  ASSERT_GT(worst(check(q), &FrameChecks::floor_penetration), 0.0295);
  const ContactModel cm(model_, physics_, ContactFitOptions());
  ContactWorkspace cws(cm);
  std::ostringstream log;
  const ContactFitReport report = refineContacts(cm, cws, keypoints, &q, true, log);
  EXPECT_EQ(report.frames_refined, 6);
  const CheckSeries after = check(q, &keypoints);
  EXPECT_LT(worst(after, &FrameChecks::floor_penetration), 0.5e-3);
  // Lifting the root is free for the link directions: the pose itself stays.
  EXPECT_LT(worst(after, &FrameChecks::link_angle), 1e-3);
  EXPECT_NEAR(q(3, 2), mj()->qpos0[2], 2e-3);
}

TEST_F(ContactFitTest, CrossedLegsAreSeparatedAndTheRestKept) {
  Eigen::VectorXd crossed = rest();
  crossed[2] += 0.05;
  crossed[qposOf("hip_r_adduction")] = 0.35;
  crossed[qposOf("hip_l_adduction")] = 0.35;
  QposTrajectory q(3, mj()->nq);
  for (int f = 0; f < 3; ++f) q.row(f) = crossed.transpose();
  const KeypointSequence keypoints = keypointsOf(q);
  ASSERT_GT(worst(check(q), &FrameChecks::self_penetration), 0.01);
  const ContactModel cm(model_, physics_, ContactFitOptions());
  ContactWorkspace cws(cm);
  std::ostringstream log;
  refineContacts(cm, cws, keypoints, &q, true, log);
  const CheckSeries after = check(q, &keypoints);
  EXPECT_LT(worst(after, &FrameChecks::self_penetration), 1e-3);
  // Mostly the hips move: the link directions change by little, the arms not at all.
  EXPECT_LT(worst(after, &FrameChecks::link_angle), 2 * M_PI / 180);
  for (const char* joint : {"shoulder_r_flexion", "shoulder_l_abduction", "elbow_l_flexion"}) {
    EXPECT_NEAR(q(1, qposOf(joint)), crossed[qposOf(joint)], 5e-3) << joint;
  }
}

TEST_F(ContactFitTest, FramesClearOfEverythingKeepTheFittedPoseExactly) {
  Eigen::VectorXd lifted = rest();
  lifted[2] += 0.1;
  lifted[qposOf("elbow_r_flexion")] = 1.0;
  QposTrajectory q(4, mj()->nq);
  for (int f = 0; f < 4; ++f) q.row(f) = lifted.transpose();
  const QposTrajectory before = q;
  const KeypointSequence keypoints = keypointsOf(q);
  const ContactModel cm(model_, physics_, ContactFitOptions());
  ContactWorkspace cws(cm);
  std::ostringstream log;
  const ContactFitReport report = refineContacts(cm, cws, keypoints, &q, true, log);
  EXPECT_EQ(report.frames_refined, 0);
  EXPECT_EQ(q, before);
}

TEST_F(ContactFitTest, APlantedFootThatSlidesIsHeldInPlace) {
  // Standing, with the whole body drifting 2 cm per frame sideways: both feet touch the floor in
  // every frame and skate. The stance term keeps them where they first stood; the root moves
  // back under them, which costs the link directions nothing.
  QposTrajectory q(8, mj()->nq);
  for (int f = 0; f < 8; ++f) {
    q.row(f) = rest().transpose();
    q(f, 1) += 0.02 * f;
  }
  const KeypointSequence keypoints = keypointsOf(q);
  const double skating_before = worst(check(q), &FrameChecks::skating);
  ASSERT_NEAR(skating_before, 0.02, 1e-6);
  const ContactModel cm(model_, physics_, ContactFitOptions());
  ContactWorkspace cws(cm);
  std::ostringstream log;
  refineContacts(cm, cws, keypoints, &q, true, log);
  const CheckSeries after = check(q, &keypoints);
  EXPECT_LT(worst(after, &FrameChecks::skating), 0.1 * skating_before);
  // What is left is the weak pull of the root towards the drifting fitted one.
  EXPECT_LT(worst(after, &FrameChecks::link_angle), 0.005);
}

TEST_F(ContactFitTest, ACorrectionFadesInBeforeTheFramesThatNeedItAndOutAfterThem) {
  // Standing 5 cm above the floor, the body dips smoothly 3 cm into it around frame 10. The
  // forward pass alone (no sweeps: each frame pulled towards the previous one's correction)
  // lifts the dip from the first frame in the floor on and lets the lift fade out slowly after
  // it; with the sweeps the lift fades in before the dip as it fades out after it, and the
  // root's largest jerk falls.
  const int frames = 21;
  QposTrajectory q(frames, mj()->nq);
  for (int f = 0; f < frames; ++f) {
    q.row(f) = rest().transpose();
    q(f, 2) += 0.05 - 0.08 * std::exp(-0.5 * std::pow((f - 10) / 2.0, 2));
  }
  const KeypointSequence keypoints = keypointsOf(q);
  auto refined = [&](int max_sweeps, ContactFitReport* report) {
    ContactFitOptions options;
    options.max_sweeps = max_sweeps;
    const ContactModel cm(model_, physics_, options);
    ContactWorkspace cws(cm);
    std::ostringstream log;
    QposTrajectory out = q;
    *report = refineContacts(cm, cws, keypoints, &out, true, log);
    EXPECT_LT(worst(check(out, &keypoints), &FrameChecks::floor_penetration), 0.5e-3) << max_sweeps;
    return out;
  };
  ContactFitReport forward_report, swept_report;
  auto lift = [&](const QposTrajectory& out, int f) { return out(f, 2) - q(f, 2); };
  const QposTrajectory forward = refined(0, &forward_report), swept = refined(16, &swept_report);
  EXPECT_EQ(forward_report.sweeps, 0);
  EXPECT_GE(swept_report.sweeps, 1);
  // The first frame in the floor (the dip reaches below -0.0 m from frame 8 to 12).
  int first = 0;
  while (q(first, 2) >= mj()->qpos0[2]) ++first;
  ASSERT_GT(first, 2);
  EXPECT_EQ(lift(forward, first - 1), 0.0);
  EXPECT_GT(lift(swept, first - 1), 0.002);
  const int last = 2 * 10 - first;  // the dip is symmetric
  EXPECT_NEAR(lift(swept, first - 1), lift(swept, last + 1), 0.3 * lift(swept, last + 1));
  auto largestJerk = [&](const QposTrajectory& out) {
    double largest = 0;
    for (int f = 1; f + 1 < frames; ++f) largest = std::max(largest, std::abs(out(f - 1, 2) - 2 * out(f, 2) + out(f + 1, 2)));
    return largest;
  };
  EXPECT_LT(largestJerk(swept), 0.7 * largestJerk(forward)) << largestJerk(swept) << " vs " << largestJerk(forward);
}

TEST_F(ContactFitTest, MismatchedFramesAreRefused) {
  QposTrajectory q(3, mj()->nq);
  for (int f = 0; f < 3; ++f) q.row(f) = rest().transpose();
  const KeypointSequence keypoints = keypointsOf(q.topRows(2));
  const ContactModel cm(model_, physics_, ContactFitOptions());
  ContactWorkspace cws(cm);
  std::ostringstream log;
  const std::string message = errorOf([&] { refineContacts(cm, cws, keypoints, &q, true, log); });
  EXPECT_TRUE(contains(message, "3 fitted frames but 2 keypoint frames")) << message;
}

}  // namespace
}  // namespace kinefit::internal
