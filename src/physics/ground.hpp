// The floor under a keypoint sequence (`--ground auto|none|HEIGHT`): estimated from the lowest
// foot keypoints of the sequence, in the model's coordinates, with a confidence that tells the
// caller whether the sequence stands on one plane at all (a fall or a jump does not).
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "kinefit/fit.hpp"
#include "kinefit/keypoints.hpp"
#include "model/model.hpp"

namespace kinefit::internal {

// A floor: the points x with normal . x = offset; normal is a unit vector pointing out of the floor.
struct FloorPlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0;  // [m]; the floor height for a horizontal floor
  int geom = -1;      // the model's plane geom it came from, -1 for a plane given by height
};

// The model's floor: the plane geom named "floor" on the world body, else the first plane geom on
// the world body. Returns false (and leaves plane alone) when the model has none. Reads only
// mjModel fields: world-body geoms are static, so no kinematics is needed.
bool findFloorPlane(const mjModel* m, FloorPlane* plane);

// Signed distance [m] along plane.normal from the plane to the lowest point of geom's surface, at
// the kinematics in d (geom_xpos, geom_xmat): negative = penetration depth, 0 = touching. Exact
// for spheres, capsules, cylinders, ellipsoids and boxes (centre minus the support extent along
// the normal), over the vertices for meshes; planes and height fields give +infinity.
double geomPlaneDistance(const mjModel* m, const mjData* d, int geom, const FloorPlane& plane);

// The point of geom's surface lowest along plane.normal (the one geomPlaneDistance measures), in
// world coordinates at d's kinematics; false for planes and height fields. For a convex geom the
// distance moves with this point: d(distance)/dq = normal^T J_body(point) (envelope theorem),
// which is what the contact terms of the fit differentiate.
bool geomLowestPoint(const mjModel* m, const mjData* d, int geom, const FloorPlane& plane, Eigen::Vector3d* point);

// A keypoint that marks the foot, with the height of its site above the model's sole at rest.
struct FootKeypoint {
  int keypoint = 0;        // index in the layout
  int site = 0;            // its model site
  double sole_offset = 0;  // site height above the lowest geom point of the model at qpos0 [m]
};

// The layout's keypoints that mark feet: mapped keypoints whose site lies, at qpos0, at most
// max_share of the model's standing height above its lowest geom point (ankles at 0.04 of the
// stature, heels and toes lower, knees at 0.29 in a human). qpos0 must be the model standing
// upright, which is the kinefit convention for rest poses. Sorted by keypoint index.
std::vector<FootKeypoint> footKeypoints(const Model& model, double max_share = 0.1);

struct GroundOptions {
  double percentile = 0.05;         // low percentile of the per-frame lowest foot sole (0..1)
  double contact_tolerance = 0.03;  // a frame is in contact if its lowest sole is this close [m]
  double mode_window = 0.01;        // half-width of the window that finds the stance cluster [m]
  double min_confidence = 0.5;      // reliable needs at least this share of frames in contact
  double max_spread = 0.05;         // ... and at most this spread [m]
};

// Estimates the floor under a sequence (z up, keypoint metres) for a model placed with root
// scale `scale` (model metres per keypoint metre, > 0; SequenceFit::scale). Per frame, the
// lowest sole is min over present foot keypoints of scale * z - sole_offset; the height starts at
// the options.percentile of those and is refined to the median of the densest 2 * mode_window
// window starting within contact_tolerance above it, the cluster of planted-foot frames (which
// removes most of the low bias a low percentile has on noisy data). Throws
// kinefit::Error when scale is not positive or the layout has no foot keypoint on this model.
GroundEstimate estimateGround(const Model& model, const KeypointSequence& keypoints, double scale,
                              const GroundOptions& options = {});

// estimateGround in two steps, for a sequence read in chunks: the lowest sole per frame (+inf for
// a frame without a foot keypoint; throws as estimateGround does), and the statistics over the
// finite ones of any number of frames.
std::vector<double> keypointSoles(const Model& model, const KeypointSequence& keypoints, double scale);
GroundEstimate groundFromSoles(const std::vector<double>& soles, const GroundOptions& options = {});

}  // namespace kinefit::internal
