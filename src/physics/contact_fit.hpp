// The physics-aware stage of `kinefit fit --contacts`: after any fit mode (its result is the
// start and the reference), each frame is refined so that no body sinks into the floor, no two
// bodies the model lets collide overlap, and a foot that touched the floor in the previous frame
// keeps its horizontal place while it still touches, at the least cost to the link directions.
//
// Per frame, Levenberg-Marquardt over every dof (root rotation and translation, every scalar
// joint, within its range) on the least-squares sum of
//  - the fit's link-direction residuals (link_residuals.hpp), which make the data the priority;
//  - a pull of the correction (refined - fitted pose) towards zero and towards what the
//    neighbouring frames' corrections make smooth (their first and second differences): they
//    fix what the links leave open (the root's position, unseen joints) and make a correction
//    fade in and out over neighbouring frames instead of jumping;
//  - one floor term per body geom, sqrt(w_floor) * (d - clearance) while d < clearance, with d
//    the height of the geom's lowest surface point above the floor (geomLowestPoint, the same
//    distance the floor check measures) and gradient n^T J_body(point);
//  - one self term per MuJoCo contact between two moving bodies (found by mj_collision with
//    every geom's margin raised to `margin`, so exactly the pairs MuJoCo collides: contype,
//    conaffinity, <exclude>, the parent filter), sqrt(w_self) * (dist - clearance) while
//    dist < clearance, gradient n^T (J_body2(p) - J_body1(p)) at the contact point p with n from
//    geom1 to geom2 (measured to match finite differences, ../shared/MUJOCO-2.2.2.md);
//  - a stance term per foot geom within the contact tolerance of the floor in the refined
//    previous frame and at this frame's start: sqrt(w_stance) times the horizontal travel of
//    the geom's centre since the previous frame (the quantity the skating check measures).
// A forward pass in time order finds each frame's own least correction (the stance terms need
// the frame before); sweeps backwards and forwards in turn then solve each frame again between
// both neighbours, block Gauss-Seidel on the whole sequence's cost.
// The terms are one-sided penalties with stiff weights rather than hard constraints: a
// penetration that the data insist on costs as much as a link error of about a radian per
// centimetre, which keeps the solve one smooth least-squares problem.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <memory>
#include <ostream>
#include <vector>

#include "kinefit/keypoints.hpp"
#include "solve/link_residuals.hpp"
#include "model/model.hpp"
#include "physics/physics_checks.hpp"
#include "kinefit/trajectory.hpp"
#include "model/workspace.hpp"

namespace kinefit::internal {

struct ContactFitOptions {
  bool floor = true;               // floor terms
  bool self = true;                // self-penetration terms
  bool stance = true;              // stance terms
  double clearance = 0.001;        // distance the terms hold geoms apart [m]
  double margin = 0.005;           // contacts closer than this are looked at [m] (>= clearance)
  double floor_weight = 1e4;       // per m^2
  double self_weight = 1e4;        // per m^2
  double stance_weight = 1e3;      // per m^2 of horizontal travel
  double pose_weight = 1e-3;       // pull to the fitted joint angles and root rotation, per rad^2
  double position_weight = 1e-2;   // pull to the fitted root position, per m^2
  // The pulls that keep corrections smooth, relative to the pull to the fitted pose: towards a
  // neighbouring frame's correction (per neighbour), and of each second difference of the
  // corrections over three frames towards zero; the root position's are root_smoothing times
  // stronger, since no link sees it and a jerk of the root moves every site (on the MotionBERT
  // swing, whose lifter keeps the root still, it was most of what the stage added to the
  // sites' acceleration).
  double smooth_ratio = 4;
  double acceleration_ratio = 64;
  double root_smoothing = 3;
  // After the forward pass, sweeps backwards and forwards in turn solve each frame again
  // between both neighbours (block Gauss-Seidel on the whole sequence's cost: a correction then
  // fades in before the frame that needs it as well as out after it), until no correction moves
  // by sweep_tolerance (tangent-space norm [rad, m]) or after max_sweeps. A frame is solved
  // again only where a correction within two frames of it moved in the last sweep. With
  // max_sweeps 0 the forward pass pulls each frame towards the previous frame's correction
  // instead (first differences only), as the stage did before the sweeps.
  int max_sweeps = 16;
  double sweep_tolerance = 1e-4;
  int max_iterations = 30;
  // Relative cost decrease that ends a frame's iterations: a tighter one changes neither the
  // depths nor the link errors, only the time
  // (docs/decisions/2026-12-15-contact-stage-tolerance.md).
  double tolerance = 1e-3;
  // A frame is refined when a term is active at its start or the previous frame was moved by
  // more than this (tangent-space norm [rad, m]); others keep the fitted pose exactly.
  double changed = 1e-3;
};

// Everything the stage needs that does not change while it runs: the fitted model with every
// geom's margin raised to options.margin (so mj_collision reports near misses), its columns
// and the physics model's floor and geoms. Built once, shared.
struct ContactModel {
  ContactModel(std::shared_ptr<const Model> fitted, const PhysicsModel& physics, const ContactFitOptions& options);
  std::shared_ptr<const Model> model;  // the fitted model with raised geom margins
  ContactFitOptions options;
  FitColumns columns;                  // root rotation (3), root translation (3), every scalar joint
  FloorPlane floor;
  bool has_floor = false;
  std::vector<int> body_geoms;         // geoms checked against the floor
  std::vector<int> foot_geoms;         // geoms that can stand
  double foot_contact_tolerance = 0.005;
  Eigen::VectorXd prior;               // per column: weight of the pull to the fitted pose
};

// Per-thread scratch, allocated once.
struct ContactWorkspace {
  explicit ContactWorkspace(const ContactModel& model);
  Workspace ws;
  ResidualBuffers links;
  Eigen::VectorXd r;                   // contact residuals (rows used: rows)
  Eigen::MatrixXd J;                   // their Jacobian (rows x columns)
  int rows = 0;
  int floor_rows = 0, self_rows = 0, stance_rows = 0;
  RowJacobian jac;                     // 3 x nv, as mj_jac writes it
  Eigen::MatrixXd hessian, system;     // Gauss-Newton matrix; its damped copy of one attempt
  Eigen::LDLT<Eigen::MatrixXd> factor;
  Eigen::VectorXd gradient, rhs, step, change, trial;
  std::vector<char> held;
};

// What the terms of one frame refer to.
struct ContactFrame {
  const FrameTargets* targets = nullptr;
  const double* fitted = nullptr;      // the fit's qpos of this frame (the pull's reference)
  // What the correction (refined - fitted, per column) is pulled towards, from the neighbouring
  // frames' corrections, and how strongly (in units of the pull to the fitted pose; the root
  // position's times root_smoothing); null: no neighbour refined yet.
  const double* correction_target = nullptr;
  double correction_pull = 0;
  std::vector<int> stance_geoms;       // foot geoms held in place (a geom may appear per neighbour)
  std::vector<Eigen::Vector3d> stance_positions;  // their centres in the neighbouring frame
};

// The stage's cost at qpos: 0.5 |link residuals|^2 + the pulls + 0.5 |contact residuals|^2.
// With jacobians, fills cws.hessian (Gauss-Newton) and cws.gradient over the columns, and
// cws.r / cws.J with the contact rows (floor, then self, then stance).
double contactCost(const ContactModel& model, ContactWorkspace& cws, const ContactFrame& frame, const double* qpos,
                   bool jacobians);

struct ContactFitReport {
  int frames_refined = 0;
  long iterations = 0;
  int frames_with_floor_terms = 0, frames_with_self_terms = 0, frames_with_stance = 0;
  int sweeps = 0;                      // sweeps run after the forward pass
  double seconds = 0;
  std::vector<int> frame_iterations;   // 0 for frames kept as fitted
};

// Refines qpos (frames x nq, the fitted trajectory, already on the floor) in place; keypoints
// give the link targets (same frames, the model's layout). Progress on log unless quiet.
ContactFitReport refineContacts(const ContactModel& model, ContactWorkspace& cws, const KeypointSequence& keypoints,
                                QposTrajectory* qpos, bool quiet, std::ostream& log);

}  // namespace kinefit::internal
