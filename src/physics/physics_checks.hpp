// Layer physics/: what depends on the floor and on contacts: the ground estimate and
// placement, the contact stage and the physical checks. May include util/, model/, solve/ and
// include/kinefit/.
//
// Per-frame physical plausibility of a qpos trajectory: floor penetration and floating, self-
// penetration, foot contacts and skating, jitter, joint-range margins and (with keypoints) the
// link-direction error, plus a summary per check with a threshold. Only mj_kinematics and
// mj_collision run per frame, in a workspace allocated once.
//
// How depths are measured:
//  - floor: analytically, from each colliding geom's lowest surface point along the floor normal
//    (geomPlaneDistance in ground.hpp), against the model's plane geom (findFloorPlane) or, for a
//    model without one, a horizontal plane at a height the caller gives. This also gives the
//    height of geoms above the floor, which contacts (reported only within the margin) do not.
//  - self: MuJoCo's own contacts from mj_collision, so exactly the pairs MuJoCo would collide
//    (contype/conaffinity, <exclude>, the parent filter); depth = -dist of contacts with dist < 0,
//    contacts with a world-body geom (the floor, scenery) left out.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "physics/ground.hpp"
#include "kinefit/keypoints.hpp"
#include "kinefit/validate.hpp"
#include "solve/link_loss.hpp"
#include "model/model.hpp"
#include "kinefit/trajectory.hpp"
#include "model/workspace.hpp"

namespace kinefit::internal {

// What the checks measure against.
struct PhysicsCheckOptions {
  bool floor = true;                     // false: skip floor, float, foot-contact and skating checks
  bool use_model_floor = true;           // use the model's plane geom when it has one
  double floor_height = 0;               // otherwise a horizontal floor at this height [m]
  double foot_contact_tolerance = 0.005; // a foot geom within this of the floor touches it [m]
  // Foot geoms by name; empty = every colliding geom of the bodies that are lowest at qpos0
  // (within 1 cm of the lowest geom point) and of their descendants: heel, sole box and toes.
  std::vector<std::string> foot_geoms;
};

// The model with every id the checks need resolved once; immutable, shared by workspaces.
struct PhysicsModel {
  std::shared_ptr<const Model> model;
  bool has_floor = false;
  FloorPlane floor;                  // valid when has_floor
  std::vector<int> body_geoms;       // colliding geoms of moving bodies, checked against the floor
  std::vector<int> foot_geoms;       // subset of body_geoms
  std::vector<int> limited_joints;   // hinge, slide and ball joints with a range
  std::vector<int> jitter_sites;     // sites of moving bodies (jitter is measured on them)
  double foot_contact_tolerance = 0.005;
};

struct PhysicsWorkspace;

// Resolves floor, geoms, joints and sites once; throws kinefit::Error for an unknown foot geom
// name, listing the model's geoms. The rest-pose kinematics that finds the feet runs in
// scratch's mjData when given (overwriting it), else in a temporary one: an mjData of a model
// with a large njmax is slow to make (njmax 2500 zero-fills 50 MB, about 0.1 s).
PhysicsModel makePhysicsModel(std::shared_ptr<const Model> model, const PhysicsCheckOptions& options = {},
                              PhysicsWorkspace* scratch = nullptr);

constexpr double kNotMeasured = std::numeric_limits<double>::quiet_NaN();

// The checks of one frame. NaN = not measured (floor checks without a floor, jitter at the first
// and last frame, skating at the first, link angle without keypoints).
struct FrameChecks {
  double floor_penetration = kNotMeasured;  // depth of the deepest geom below the floor [m], >= 0
  int floor_geom = -1;                      // that geom; -1 when nothing is below the floor
  double float_height = kNotMeasured;       // height of the lowest geom above the floor [m], >= 0
  int lowest_geom = -1;                     // the lowest geom (penetrating or not)
  double self_penetration = 0;              // deepest contact between two moving bodies [m], >= 0
  int self_body1 = -1, self_body2 = -1;     // that pair; -1 when no pair penetrates
  int foot_contacts = 0;                    // foot geoms touching the floor
  double skating = kNotMeasured;            // horizontal travel since the previous frame of the
                                            // foot geom that moved most while touching in both [m/frame]
  int skating_geom = -1;
  double jitter = kNotMeasured;             // mean |second difference| of site positions [m/s^2]
  // With keypoints: the same over the keypoints present in this frame and both neighbours, of
  // their mapped sites and of the keypoints themselves at the model's scale [m/s^2].
  double site_jitter = kNotMeasured;
  double keypoint_jitter = kNotMeasured;
  double joint_margin = std::numeric_limits<double>::infinity();  // smallest distance to a range
                                            // end [rad, m for slides]; negative = outside
  int margin_joint = -1;                    // that joint; -1 when the model has no limited joint
  double link_angle = kNotMeasured;         // mean link-direction error [rad]
};

// Per-frame checks of a whole trajectory.
struct CheckSeries {
  double fps = 30;
  double keypoint_scale = 1;       // model metres per keypoint metre (estimateKeypointScale)
  std::vector<FrameChecks> frames;
  std::vector<char> foot_contact;  // (frames x foot_geoms) row-major: 1 = that foot geom touches
};

// Scratch for the checks: an mjData (inside a Workspace, which meanLinkAngle reads) and buffers
// that checkTrajectory sizes before its frame loop.
struct PhysicsWorkspace {
  explicit PhysicsWorkspace(const Model& model);

  Workspace ws;
  const mjModel* made_for;          // identity only: checkTrajectory refuses a workspace of another model
  Eigen::Matrix3Xd sites[3];        // site positions of the last three frames (3 x jitter_sites)
  Eigen::Matrix3Xd keypoint_sites[3];  // the same of every layout keypoint's site (3 x keypoints)
  Eigen::Matrix3Xd feet_previous;   // foot geom centres in the previous frame (3 x foot_geoms)
  std::vector<char> contact_previous;
  FrameTargets targets;
};

// The frame-local checks at ws's current kinematics and contacts (after mj_kinematics and
// mj_collision): floor, self-penetration, joint margins, and the foot contacts, one flag per
// model.foot_geoms entry written to contact (may be null). Does not allocate.
void checkFrame(const PhysicsModel& model, PhysicsWorkspace& ws, FrameChecks* checks, char* contact);

// Runs every check over qpos (frames x nq) at fps (> 0). With keypoints (same frame count, the
// model's layout, z up), also the mean link-direction error per frame. Throws kinefit::Error on
// mismatched sizes.
CheckSeries checkTrajectory(const PhysicsModel& model, PhysicsWorkspace& ws, const QposTrajectory& qpos,
                            double fps, const KeypointSequence* keypoints = nullptr, double keypoint_scale = 0);

// One summary per measured check (floor rows only with a floor, link_angle only with keypoints).
std::vector<CheckSummary> summarizeChecks(const PhysicsModel& model, const CheckSeries& series,
                                          const CheckThresholds& thresholds);

// The same summaries over frames that arrive a block at a time (a long fit's chunks), without
// keeping them: summarizeChecks adds a whole series frame by frame.
class CheckAccumulator {
 public:
  CheckAccumulator(const PhysicsModel& model, const CheckThresholds& thresholds, double fps);
  // The checks of frame number frame; frames come in increasing order.
  void add(const FrameChecks& checks, int frame);
  std::vector<CheckSummary> summaries() const;

 private:
  // floor penetration, float, self-penetration, skating, jitter, joint margin, link angle, the
  // mapped sites' jitter (with keypoints)
  static constexpr int kStatistics = 8;
  struct Statistic {
    double sum = 0;
    int count = 0;
    double worst = kNotMeasured;
    int worst_frame = -1;
    FrameChecks at_worst;  // names the geom, pair or joint of the worst frame
  };
  const PhysicsModel* model_;
  CheckThresholds thresholds_;
  double skating_limit_;  // [m/frame]
  Statistic statistics_[kStatistics];
  int skating_frames_ = 0;
  // With keypoints: the mapped sites' and the keypoints' jitter summed over the frames with both.
  double site_jitter_sum_ = 0, keypoint_jitter_sum_ = 0;
  int jitter_frames_ = 0;
};

}  // namespace kinefit::internal
