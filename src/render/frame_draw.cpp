#include "render/frame_draw.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>

#include "kinefit/error.hpp"
#include "physics/ground.hpp"

namespace kinefit::internal {
namespace {

const float kPenetratingRgba[4] = {0.9f, 0.12f, 0.1f, 1};
const float kPlantedRgba[4] = {0.15f, 0.75f, 0.3f, 1};
const float kFloorRgba[4] = {0.62f, 0.66f, 0.7f, 1};
const float kGridRgba[4] = {0.45f, 0.49f, 0.53f, 1};
const float kKeypointRgba[4] = {0.1f, 0.4f, 0.95f, 1};
const float kLinkRgba[4] = {0.95f, 0.8f, 0.1f, 1};
constexpr float kBodyAlpha = 0.4f;   // the body half transparent, so that keypoints inside show
const unsigned char kSkyTop[3] = {178, 196, 214}, kSkyBottom[3] = {232, 238, 243};
constexpr double kGridStep = 0.5;  // [m]
constexpr int kGridHalfLines = 10;

// MuJoCo's GL loader and resource set-up are process-wide: one context is made or freed at a time.
std::mutex& glSetupMutex() {
  static std::mutex mutex;
  return mutex;
}

mjvGeom* addGeom(mjvScene* scene) {
  if (scene->ngeom >= scene->maxgeom) return nullptr;
  return &scene->geoms[scene->ngeom++];
}

void addLine(mjvScene* scene, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const float rgba[4], double width) {
  mjvGeom* g = addGeom(scene);
  if (!g) return;
  mjv_initGeom(g, mjGEOM_LINE, nullptr, nullptr, nullptr, rgba);
  mjv_makeConnector(g, mjGEOM_LINE, width, a.x(), a.y(), a.z(), b.x(), b.y(), b.z());
}

void addSphere(mjvScene* scene, const Eigen::Vector3d& p, double radius, const float rgba[4]) {
  mjvGeom* g = addGeom(scene);
  if (!g) return;
  const mjtNum size[3] = {radius, radius, radius};
  mjv_initGeom(g, mjGEOM_SPHERE, size, p.data(), nullptr, rgba);
}

// A floor plane under the camera (for a model without one) and a grid fixed in the world, so that
// motion over the floor shows.
void addFloor(const RenderScene& scene, const CameraPose& camera, mjvScene* out) {
  const double z = scene.physics.floor.offset;
  const double cx = kGridStep * std::round(camera.lookat.x() / kGridStep);
  const double cy = kGridStep * std::round(camera.lookat.y() / kGridStep);
  const double half = kGridStep * kGridHalfLines;
  if (scene.add_floor) {
    mjvGeom* g = addGeom(out);
    if (g) {
      const mjtNum size[3] = {half, half, kGridStep};
      const mjtNum pos[3] = {cx, cy, z};
      mjv_initGeom(g, mjGEOM_PLANE, size, pos, nullptr, kFloorRgba);
    }
  }
  for (int i = -kGridHalfLines; i <= kGridHalfLines; ++i) {
    const double offset = i * kGridStep;
    addLine(out, {cx + offset, cy - half, z + 1e-3}, {cx + offset, cy + half, z + 1e-3}, kGridRgba, 1);
    addLine(out, {cx - half, cy + offset, z + 1e-3}, {cx + half, cy + offset, z + 1e-3}, kGridRgba, 1);
  }
}

void addKeypoints(const RenderScene& scene, int f, mjvScene* out) {
  if (scene.keypoint_count == 0) return;
  const double* frame = &scene.keypoints[static_cast<size_t>(f) * scene.keypoint_count * 3];
  auto point = [&](int k) { return Eigen::Map<const Eigen::Vector3d>(frame + 3 * k); };
  auto present = [&](int k) { return point(k).allFinite(); };
  for (const auto& [a, b] : scene.links) {
    if (present(a) && present(b)) addLine(out, point(a), point(b), kLinkRgba, 3);
  }
  for (int k = 0; k < scene.keypoint_count; ++k) {
    if (present(k)) addSphere(out, point(k), 0.028, kKeypointRgba);
  }
}

// A model without lights of its own (humanoid.xml) gets a light from above beside the headlight.
void addLight(mjvScene* out) {
  if (out->nlight >= mjMAXLIGHT) return;
  mjvLight& light = out->lights[out->nlight++];
  light = mjvLight{};
  const float dir[3] = {0.3f, 0.2f, -0.93f}, diffuse[3] = {0.55f, 0.55f, 0.55f}, ambient[3] = {0.25f, 0.25f, 0.25f};
  for (int i = 0; i < 3; ++i) {
    light.pos[i] = i == 2 ? 5.0f : 0.0f;
    light.dir[i] = dir[i];
    light.diffuse[i] = diffuse[i];
    light.ambient[i] = ambient[i];
    light.specular[i] = 0.1f;
  }
  light.attenuation[0] = 1;
  light.cutoff = 180;
  light.directional = 1;
}

void colourGeoms(const RenderScene& scene, const RenderWorkspace& ws, mjvScene* out) {
  for (int i = 0; i < out->ngeom; ++i) {
    mjvGeom& g = out->geoms[i];
    if (g.objtype != mjOBJ_GEOM || g.objid < 0) continue;
    const float* rgba = nullptr;
    if (g.objid == scene.physics.floor.geom) rgba = kFloorRgba;
    else if (ws.penetrating[g.objid]) rgba = kPenetratingRgba;
    else if (ws.planted[g.objid]) rgba = kPlantedRgba;
    if (rgba) std::memcpy(g.rgba, rgba, sizeof g.rgba);
    if (g.objid != scene.physics.floor.geom && scene.keypoint_count > 0) g.rgba[3] = std::min(g.rgba[3], kBodyAlpha);
    g.transparent = g.rgba[3] < 1;
  }
}

}  // namespace

RenderWorkspace::RenderWorkspace(const RenderScene& render_scene, const std::string& gl_library)
    : gl(render_scene.options.width, render_scene.options.height, gl_library),
      data(mj_makeData(render_scene.mj.get()), mj_deleteData) {
  const mjModel* m = render_scene.mj.get();
  const RenderOptions& options = render_scene.options;
  mjv_defaultScene(&scene);
  mjv_defaultCamera(&camera);
  mjv_defaultOption(&option);
  mjr_defaultContext(&context);
  // Room for the model's geoms, the grid, the floor and the keypoints with their links.
  mjv_makeScene(m, &scene, m->ngeom + 4 * kGridHalfLines + 8 + render_scene.keypoint_count +
                               static_cast<int>(render_scene.links.size()) + 16);
  {
    std::lock_guard<std::mutex> lock(glSetupMutex());
    mjr_makeContext(m, &context, mjFONTSCALE_100);
  }
  mjr_setBuffer(mjFB_OFFSCREEN, &context);
  if (context.offWidth < options.width || context.offHeight < options.height) {
    mjr_freeContext(&context);
    mjv_freeScene(&scene);
    throw Error("render: the offscreen buffer is " + std::to_string(context.offWidth) + "x" +
                std::to_string(context.offHeight) + ", smaller than the " + std::to_string(options.width) + "x" +
                std::to_string(options.height) + " asked for");
  }
  // Shadows and reflections cost about 8x the frame time on the CPU (MUJOCO-2.2.2.md).
  scene.flags[mjRND_SHADOW] = 0;
  scene.flags[mjRND_REFLECTION] = 0;
  scene.flags[mjRND_SKYBOX] = 0;
  penetrating.assign(m->ngeom, 0);
  planted.assign(m->ngeom, 0);
  bottom_up.resize(static_cast<size_t>(options.width) * options.height * 3);
  depth.resize(static_cast<size_t>(options.width) * options.height);
}

RenderWorkspace::~RenderWorkspace() {
  {
    std::lock_guard<std::mutex> lock(glSetupMutex());
    mjr_freeContext(&context);
  }
  mjv_freeScene(&scene);
}

void markContacts(const RenderScene& scene, const mjData* d, std::vector<char>* penetrating,
                  std::vector<char>* planted) {
  const mjModel* m = scene.mj.get();
  const PhysicsModel& physics = scene.physics;
  const double tolerance = scene.options.penetration_tolerance;
  std::fill(penetrating->begin(), penetrating->end(), 0);
  std::fill(planted->begin(), planted->end(), 0);
  if (physics.has_floor) {
    for (int g : physics.body_geoms) {
      if (geomPlaneDistance(m, d, g, physics.floor) < -tolerance) (*penetrating)[g] = 1;
    }
    for (int g : physics.foot_geoms) {
      if (geomPlaneDistance(m, d, g, physics.floor) <= scene.options.foot_contact_tolerance) (*planted)[g] = 1;
    }
  }
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    if (c.dist >= -tolerance) continue;
    // Contacts with the world body (the floor, scenery) are the floor's business above.
    if (m->geom_bodyid[c.geom1] == 0 || m->geom_bodyid[c.geom2] == 0) continue;
    (*penetrating)[c.geom1] = (*penetrating)[c.geom2] = 1;
  }
}

void drawFrame(const RenderScene& scene, RenderWorkspace& ws, int f, Image* image) {
  const mjModel* m = scene.mj.get();
  mjData* d = ws.data.get();
  mju_copy(d->qpos, scene.qpos.row(f).data(), m->nq);
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_camlight(m, d);
  mj_collision(m, d);
  markContacts(scene, d, &ws.penetrating, &ws.planted);

  const CameraPose& pose = scene.cameras[f];
  if (scene.model_camera >= 0) {
    ws.camera.type = mjCAMERA_FIXED;
    ws.camera.fixedcamid = scene.model_camera;
  } else {
    ws.camera.type = mjCAMERA_FREE;
    for (int i = 0; i < 3; ++i) ws.camera.lookat[i] = pose.lookat[i];
    ws.camera.distance = pose.distance;
    ws.camera.azimuth = pose.azimuth;
    ws.camera.elevation = pose.elevation;
  }
  mjv_updateScene(m, d, &ws.option, nullptr, &ws.camera, mjCAT_ALL, &ws.scene);
  colourGeoms(scene, ws, &ws.scene);
  if (m->nlight == 0) addLight(&ws.scene);
  addFloor(scene, pose, &ws.scene);
  addKeypoints(scene, f, &ws.scene);

  const int width = scene.options.width, height = scene.options.height;
  const mjrRect viewport = {0, 0, width, height};
  mjr_render(viewport, &ws.scene, &ws.context);
  char label[64];
  std::snprintf(label, sizeof label, "frame %d   %.2f s", f, f / scene.fps);
  // Dark text: the sky below replaces only untouched pixels, pure black at the far plane.
  mjr_text(mjFONT_NORMAL, label, &ws.context, 0.015f, 0.95f, 0.1f, 0.15f, 0.25f);
  mjr_readPixels(ws.bottom_up.data(), ws.depth.data(), viewport, &ws.context);

  image->width = width;
  image->height = height;
  image->rgb.resize(ws.bottom_up.size());
  const size_t row = static_cast<size_t>(width) * 3;
  for (int y = 0; y < height; ++y) {
    const int source = height - 1 - y;
    unsigned char* out = &image->rgb[y * row];
    std::memcpy(out, &ws.bottom_up[source * row], row);
    // Where nothing was drawn (depth at the far plane), a pale sky instead of GL's black.
    const float* depth = &ws.depth[static_cast<size_t>(source) * width];
    const double t = static_cast<double>(y) / height;
    unsigned char sky[3];
    for (int c = 0; c < 3; ++c) sky[c] = static_cast<unsigned char>(std::lround(kSkyTop[c] + t * (kSkyBottom[c] - kSkyTop[c])));
    for (int x = 0; x < width; ++x) {
      unsigned char* pixel = out + 3 * x;
      if (depth[x] >= 1.0f && (pixel[0] | pixel[1] | pixel[2]) == 0) std::memcpy(pixel, sky, 3);
    }
  }
}

}  // namespace kinefit::internal
