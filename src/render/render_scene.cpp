#include "render/render_scene.hpp"

#include <algorithm>
#include <cmath>

#include "kinefit/error.hpp"
#include "model/workspace.hpp"
#include "physics/ground.hpp"
#include "solve/sequence_fit.hpp"
#include "util/median.hpp"

namespace kinefit::internal {
namespace {

// Lowest and highest geom point of the model at qpos0 along z: its standing height.
double standingHeight(const mjModel* m, mjData* d) {
  mju_copy(d->qpos, m->qpos0, m->nq);
  mj_kinematics(m, d);
  double low = INFINITY, high = -INFINITY;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] == 0 || m->geom_type[g] == mjGEOM_PLANE) continue;
    const double z = d->geom_xpos[3 * g + 2], r = m->geom_rbound[g];
    low = std::min(low, z - r);
    high = std::max(high, z + r);
  }
  return std::isfinite(low) ? high - low : 1.75;
}

std::shared_ptr<const mjModel> offscreenCopy(const mjModel* m, const RenderOptions& options) {
  mjModel* copy = mj_copyModel(nullptr, m);
  copy->vis.global.offwidth = options.width;
  copy->vis.global.offheight = options.height;
  // No multisampling: on llvmpipe 4x took a 640x480 frame from about 20 to 60 ms.
  copy->vis.quality.offsamples = 0;
  return std::shared_ptr<const mjModel>(copy, [](const mjModel* p) { mj_deleteModel(const_cast<mjModel*>(p)); });
}

std::string cameraNames(const mjModel* m) {
  if (m->ncam == 0) return "the model has no <camera>";
  std::string names = "the model's cameras:";
  for (int c = 0; c < m->ncam; ++c) {
    const char* name = mj_id2name(m, mjOBJ_CAMERA, c);
    names += std::string(c ? ", " : " ") + (name ? name : "(unnamed " + std::to_string(c) + ")");
  }
  return names;
}

// Per axis, the median over frames with a root keypoint of the root site minus the scaled root
// keypoint: one placement for the whole sequence, the fit's own when the root was not moved.
Eigen::Vector3d medianRootOffset(const Model& model, const QposTrajectory& qpos, const KeypointSequence& keypoints,
                                 double scale) {
  Workspace ws(model);
  std::vector<double> offsets[3];
  for (int f = 0; f < keypoints.frames; ++f) {
    if (!keypoints.present(f, model.root_keypoint)) continue;
    ws.qpos = qpos.row(f).transpose();
    updateSitePositions(model, ws);
    const Eigen::Map<const Eigen::Vector3d> site(ws.data->site_xpos + 3 * model.root_site);
    const Eigen::Vector3d offset = site - scale * Eigen::Vector3d(keypoints.point(f, model.root_keypoint));
    for (int i = 0; i < 3; ++i) offsets[i].push_back(offset[i]);
  }
  if (offsets[0].empty()) return Eigen::Vector3d::Zero();
  return {upperMedian(offsets[0]), upperMedian(offsets[1]), upperMedian(offsets[2])};
}

}  // namespace

std::vector<double> placeKeypoints(const KeypointSequence& keypoints, double scale, const Eigen::Vector3d& offset) {
  std::vector<double> placed(keypoints.xyz.size());
  for (int f = 0; f < keypoints.frames; ++f) {
    for (int k = 0; k < keypoints.keypoints; ++k) {
      const Eigen::Vector3d p = scale * Eigen::Vector3d(keypoints.point(f, k)) + offset;  // NaN stays NaN
      std::copy(p.data(), p.data() + 3, &placed[(static_cast<size_t>(f) * keypoints.keypoints + k) * 3]);
    }
  }
  return placed;
}

std::vector<CameraPose> cameraPath(const std::vector<Eigen::Vector3d>& root_path, double height, double floor_z,
                                   double fps, RenderCamera::Mode mode) {
  const int frames = static_cast<int>(root_path.size());
  std::vector<CameraPose> path(frames);
  const double distance = 1.9 * height;  // the body fills about two thirds of the frame's height
  if (mode == RenderCamera::Mode::Fixed) {
    Eigen::Vector3d low = Eigen::Vector3d::Constant(INFINITY), high = -low;
    for (const Eigen::Vector3d& p : root_path) {
      low = low.cwiseMin(p);
      high = high.cwiseMax(p);
    }
    CameraPose pose;
    pose.lookat = 0.5 * (low + high);
    pose.lookat.z() = floor_z + 0.5 * height;
    pose.distance = distance + 1.2 * (high - low).head<2>().norm();
    std::fill(path.begin(), path.end(), pose);
    return path;
  }
  // A centred moving average of the root over about a second: the camera glides, and frame f
  // looks the same whether it is drawn alone or inside a video.
  const int half = std::max(1, static_cast<int>(std::lround(0.5 * fps)));
  for (int f = 0; f < frames; ++f) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (int g = std::max(0, f - half); g <= std::min(frames - 1, f + half); ++g, ++n) sum += root_path[g];
    path[f].lookat = sum / n;
    path[f].lookat.z() = floor_z + 0.5 * height;
    path[f].distance = distance;
  }
  return path;
}

RenderScene makeRenderScene(std::shared_ptr<const Model> model, const QposTrajectory& qpos,
                            const KeypointSequence* keypoints, const RenderOptions& options) {
  const mjModel* m = model->mj.get();
  if (options.width < 16 || options.height < 16 || options.width > 4096 || options.height > 4096) {
    throw Error("render: --size must be between 16x16 and 4096x4096, got " + std::to_string(options.width) + "x" +
                std::to_string(options.height));
  }
  if (!(options.fps > 0)) throw Error("render: --fps must be positive");
  if (qpos.cols() != m->nq) {
    throw Error("render: the qpos has " + std::to_string(qpos.cols()) + " columns, model " + model->mjcf_path +
                " has nq = " + std::to_string(m->nq));
  }
  if (qpos.rows() == 0) throw Error("render: the qpos has no frame");
  if (keypoints && keypoints->frames != qpos.rows()) {
    throw Error("render: " + keypoints->source + " has " + std::to_string(keypoints->frames) +
                " frames, the qpos has " + std::to_string(qpos.rows()) + " (use the same --frames as the fit)");
  }
  RenderScene scene;
  scene.mj = offscreenCopy(m, options);
  scene.qpos = qpos;
  scene.fps = options.fps;
  scene.options = options;
  if (options.camera.mode == RenderCamera::Mode::Named) {
    scene.model_camera = mj_name2id(m, mjOBJ_CAMERA, options.camera.name.c_str());
    if (scene.model_camera < 0) {
      throw Error("render: --camera '" + options.camera.name + "' is not track, fixed or a camera of " +
                  model->mjcf_path + "; " + cameraNames(m));
    }
  }
  PhysicsCheckOptions check_options;
  check_options.foot_contact_tolerance = options.foot_contact_tolerance;
  PhysicsWorkspace physics_ws(*model);
  scene.physics = makePhysicsModel(model, check_options, &physics_ws);
  scene.add_floor = scene.physics.floor.geom < 0;

  // The root body's path (body 1: kinefit's models hang everything from one free root).
  mjData* d = physics_ws.ws.data.get();
  const double height = standingHeight(m, d);
  const int root = m->nbody > 1 ? 1 : 0;
  std::vector<Eigen::Vector3d> root_path(qpos.rows());
  Eigen::Vector2d facing = Eigen::Vector2d::Zero();  // the root's x axis (forward) on the floor, summed
  for (int f = 0; f < qpos.rows(); ++f) {
    mju_copy(d->qpos, qpos.row(f).data(), m->nq);
    mj_kinematics(m, d);
    root_path[f] = Eigen::Map<const Eigen::Vector3d>(d->xpos + 3 * root);
    facing += Eigen::Vector2d(d->xmat[9 * root], d->xmat[9 * root + 3]);
  }
  scene.cameras = cameraPath(root_path, height, scene.physics.floor.offset, options.fps, options.camera.mode);
  // Seen from the front, 35 deg to the body's left: the camera looks along the facing turned
  // by 180 + 35 deg (MuJoCo's azimuth is the viewing direction).
  const double heading = facing.norm() > 1e-9 ? std::atan2(facing.y(), facing.x()) * 180 / M_PI : 0;
  for (CameraPose& pose : scene.cameras) pose.azimuth = std::fmod(heading + 215, 360);

  if (keypoints) {
    if (model->layout.keypoints.empty()) throw Error("render: keypoints need a model loaded with a layout");
    const double scale = options.keypoint_scale > 0 ? options.keypoint_scale : estimateKeypointScale(*model, *keypoints);
    const Eigen::Vector3d offset = options.keypoint_offset_given ? options.keypoint_offset
                                                                 : medianRootOffset(*model, qpos, *keypoints, scale);
    scene.keypoint_count = keypoints->keypoints;
    scene.keypoints = placeKeypoints(*keypoints, scale, offset);
    for (const SiteLink& link : model->local_links) {
      if (!link.bridge()) scene.links.emplace_back(link.keypoint_from, link.keypoint_to);
    }
  }
  return scene;
}

}  // namespace kinefit::internal
