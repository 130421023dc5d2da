// Drawing one frame of a RenderScene: kinematics and contacts of that frame, MuJoCo's scene with
// the penetrating geoms in red and the planted feet in green, the floor with a 0.5 m grid, the
// keypoints and their links, a frame label; read back and flipped to top-down rows.
#pragma once

#include <mujoco/mujoco.h>

#include <memory>
#include <vector>

#include "kinefit/render.hpp"
#include "render/gl_context.hpp"
#include "render/render_scene.hpp"

namespace kinefit::internal {

// Everything drawing changes: the GL context, MuJoCo's data, abstract scene and GL resources, and
// per-geom colour flags. Made on the thread that draws; about 0.3 s (mjr_makeContext).
struct RenderWorkspace {
  RenderWorkspace(const RenderScene& scene, const std::string& gl_library = kOsmesaLibrary);
  ~RenderWorkspace();
  RenderWorkspace(const RenderWorkspace&) = delete;
  RenderWorkspace& operator=(const RenderWorkspace&) = delete;

  GlContext gl;
  std::unique_ptr<mjData, void (*)(mjData*)> data;
  mjvScene scene;
  mjvCamera camera;
  mjvOption option;
  mjrContext context;
  std::vector<char> penetrating, planted;  // per model geom, this frame
  std::vector<unsigned char> bottom_up;    // mjr_readPixels' rows, bottom first
  std::vector<float> depth;                // its depth buffer: 1 where nothing was drawn
};

// Geoms deeper than tolerance in the floor or in another body (MuJoCo's contacts, as the checks
// count them), and foot geoms within the foot tolerance of the floor, at d's kinematics and
// contacts; one flag per model geom.
void markContacts(const RenderScene& scene, const mjData* d, std::vector<char>* penetrating,
                  std::vector<char>* planted);

// Draws frame f (0-based row of scene.qpos) into image.
void drawFrame(const RenderScene& scene, RenderWorkspace& ws, int f, Image* image);

}  // namespace kinefit::internal
