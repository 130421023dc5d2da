// What a rendered trajectory shows, fixed before any frame is drawn: a copy of the MuJoCo model
// sized for the offscreen buffer, the trajectory, the floor and foot geoms of the physical checks,
// the camera at every frame and the placed keypoints. Immutable; a RenderWorkspace draws from it.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <memory>
#include <utility>
#include <vector>

#include "kinefit/render.hpp"
#include "model/model.hpp"
#include "physics/physics_checks.hpp"

namespace kinefit::internal {

// The camera of one frame (MuJoCo's free camera, degrees); makeRenderScene turns the azimuth to
// face the body's mean heading.
struct CameraPose {
  Eigen::Vector3d lookat = Eigen::Vector3d::Zero();
  double distance = 3, azimuth = 215, elevation = -12;
};

struct RenderScene {
  std::shared_ptr<const mjModel> mj;  // the model's copy with the offscreen size set
  QposTrajectory qpos;                // frames x nq
  double fps = 30;
  PhysicsModel physics;               // floor (when any), body and foot geoms
  bool add_floor = false;             // the model has no plane geom: draw one at the checks' floor
  std::vector<CameraPose> cameras;    // per frame (free camera modes)
  int model_camera = -1;              // RenderCamera::Named: its id
  int keypoint_count = 0;
  std::vector<double> keypoints;      // frames x keypoint_count x 3, placed in the model's frame; NaN = missing
  std::vector<std::pair<int, int>> links;  // keypoint index pairs joined by a line (the local links)
  RenderOptions options;
};

// Builds the scene. model must have a layout when keypoints are given. Throws kinefit::Error for
// mismatched sizes, an unknown camera name, or a size outside 16..4096.
RenderScene makeRenderScene(std::shared_ptr<const Model> model, const QposTrajectory& qpos,
                            const KeypointSequence* keypoints, const RenderOptions& options);

// The camera of every frame for the free modes: Track follows the root body's centred 1 s moving
// average, Fixed holds the whole path. height is the model's standing height [m].
std::vector<CameraPose> cameraPath(const std::vector<Eigen::Vector3d>& root_path, double height, double floor_z,
                                   double fps, RenderCamera::Mode mode);

// Keypoints placed as a fit places them: scale * p + offset for every present point (frames x
// keypoints x 3, NaN kept).
std::vector<double> placeKeypoints(const KeypointSequence& keypoints, double scale, const Eigen::Vector3d& offset);

}  // namespace kinefit::internal
