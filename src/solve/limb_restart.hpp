// Getting a frame-by-frame fit out of the wrong basin of a limb. Each frame starts from the
// previous one, so a limb's twist is carried over; while the limb is extended its twist is
// invisible and may drift, and when the limb bends again the twist it needs can lie beyond a
// joint limit from where it is. The fit then stops in a local minimum that cannot match the
// keypoints, and the limb's links stay off in every bent frame that follows. A limb is
// recognised as stuck from its own link errors, and re-solved from several starts drawn inside
// its joint ranges (docs/decisions/2026-12-15-limb-restarts.md).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "solve/fast_fit.hpp"
#include "solve/link_loss.hpp"
#include "kinefit/keypoints.hpp"
#include "model/model.hpp"
#include "kinefit/trajectory.hpp"
#include "model/workspace.hpp"

namespace kinefit::internal {

// A limb: the body above a bend joint (ScalarJoint::bend: the thigh above a knee, the upper arm above
// an elbow) and everything below it.
struct Limb {
  std::string name;         // the limb's top body
  // Indices into model.scalar_joints of the limb's joints that the keypoints see
  // (Model::observable_joints). The others (a forearm's pronation, a wrist, an ankle without
  // keypoints beyond it) are left where they are: a start drawn for them would stay in the fit.
  std::vector<int> joints;
  std::vector<int> links;   // indices into model.local_links whose far site the limb carries
};

// The model's limbs in body order; none for a model without bend joints.
std::vector<Limb> findLimbs(const Model& model);

// Mean angle [rad] of the limb's present links at ws's kinematics (after updateSitePositions),
// 0 when none is present.
double limbLinkAngle(const Workspace& ws, const Model& model, const FrameTargets& targets, const Limb& limb);

// When a limb is stuck: its links are off by more than this [rad] ...
constexpr double kStuckLimbAngle = 1.0 * M_PI / 180;
// ... and by more than this many times their error in the previous frame.
constexpr double kStuckLimbGrowth = 3.0;

// Re-solves a frame from starts that redraw one limb's joints inside their ranges (the rest as in
// *qpos, the frame's solution) and takes the best when it has clearly less data cost (below half)
// than *qpos. Deterministic in seed. Returns whether *qpos changed.
bool restartLimb(const Model& model, Workspace& ws, const FrameTargets& targets, const FitColumns& columns,
                 const FastFitOptions& options, FastScratch& scratch, const Limb& limb, uint64_t seed,
                 Eigen::VectorXd* qpos);

// What a frame-by-frame pass keeps to notice a limb getting stuck: the limbs and their link
// errors in the last frame (negative before any).
struct LimbWatch {
  explicit LimbWatch(const Model& model);
  std::vector<Limb> limbs;
  std::vector<double> previous;
  std::vector<int> bend_qpos;  // qpos addresses of the bend joints (ScalarJoint::bend)
};

// Called after frame f of a frame-by-frame pass has been solved into qpos->row(f), with targets
// that frame's. Restarts every limb that looks stuck (restartLimb). When one is restarted, the
// frames before f, back to first, are solved again backwards from f's new pose, for as long as
// the new solution fits them as well and still differs from the old one: the limb was wrong
// there too, only unseen while extended, and its twist should come from the frame that shows it.
// Returns the number of limbs restarted.
int recoverStuckLimbs(const Model& model, Workspace& ws, const KeypointSequence& keypoints,
                      const FitColumns& columns, const FastFitOptions& options, FastScratch& scratch,
                      const FrameTargets& targets, int f, int first, LimbWatch* watch, QposTrajectory* qpos);

// Solves frames f-1 down to first again, each from the frame after it (with its own bend
// joints), and keeps a new solution
// where it fits the frame as well as the old one (within 5%: where two solves of the same
// minimum stop, not another basin). What the keypoints leave open in a frame (an extended
// limb's twist) then comes from the frame after it rather than the one before. With
// stop_when_agreeing the pass ends at the first frame it does not improve or barely changes
// (recoverStuckLimbs); without, it runs through (a whole backward pass). progress (if given)
// hears of the frames solved.
void resolveBackwards(const Model& model, Workspace& ws, const KeypointSequence& keypoints, const FitColumns& columns,
                      const FastFitOptions& options, FastScratch& scratch, const LimbWatch& watch, int f, int first,
                      bool stop_when_agreeing, QposTrajectory* qpos, Progress* progress = nullptr);

}  // namespace kinefit::internal
