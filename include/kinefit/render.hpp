// Seeing a trajectory: MuJoCo's own offscreen renderer on the CPU (Mesa's OSMesa) draws the model
// at each frame on its floor, the keypoints as small spheres joined by their link vectors, the
// geoms that sink into the floor or into another body in red and the feet planted on the floor
// in green; frames go to an .mp4 (ffmpeg through a pipe), one .png, or a folder of .png files.
// The same inputs give the same pixels.
#pragma once

#include <Eigen/Core>

#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "kinefit/keypoints.hpp"
#include "kinefit/model.hpp"
#include "kinefit/trajectory.hpp"

namespace kinefit {

// An 8-bit RGB image, rows from top to bottom.
struct Image {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;  // height x width x 3
};

// Where the camera looks from.
struct RenderCamera {
  enum class Mode {
    Track,  // follows the root smoothly (a centred moving average over 1 s), from the front-left
    Fixed,  // one view that holds the root's whole path, from the same side
    Named,  // a <camera> of the model, by name
  };
  Mode mode = Mode::Track;
  std::string name;  // Named only
};

struct RenderOptions {
  int width = 640, height = 480;  // pixels
  RenderCamera camera;
  double fps = 30;                // the video's frame rate
  // Where the keypoints are drawn: scale * keypoint + offset in the model's frame, as the fit
  // placed them (fit.json totals.root_scale; totals.root_shift_m plus ground.shift_m on z).
  // keypoint_scale 0: estimated as the fit does (model link lengths over keypoint link lengths).
  // Without keypoint_offset_given the offset is the median over frames of the root site minus the
  // scaled root keypoint (which includes the fit's root shift).
  double keypoint_scale = 0;
  bool keypoint_offset_given = false;
  Eigen::Vector3d keypoint_offset = Eigen::Vector3d::Zero();
  double foot_contact_tolerance = 0.005;  // a foot geom this close to the floor is planted [m]
  double penetration_tolerance = 0.001;   // a geom deeper than this in the floor or a body is red [m]
};

// Draws frames of one trajectory. Owns an OpenGL context current on the thread that made it:
// use a Renderer on that thread only. Making one costs about 0.3 s (MuJoCo's GL resources).
class Renderer {
 public:
  // qpos: frames x nq of model; keypoints (optional): the same frames, prepared for model
  // (readKeypoints). Throws kinefit::Error for mismatched sizes, an unknown camera name (listing
  // the model's cameras), a size outside 16..4096, or no OSMesa library (naming the package).
  Renderer(const Model& model, const QposTrajectory& qpos, const KeypointSequence* keypoints = nullptr,
           const RenderOptions& options = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  int frames() const;
  // Frame f (0-based row of qpos) into image (resized as needed; reuse it to avoid allocation).
  void draw(int f, Image* image);
  Image draw(int f);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Which frames to write and where: out ending in .mp4 (a video of frames), .png (one image of
// frame), anything else a folder of frame_NNNNN.png (numbered by qpos row).
struct RenderOutput {
  std::string out;
  FrameRange frames;  // the frames of an .mp4 or a folder; empty text = every frame
  int frame = 0;      // the frame of a .png (0-based; negative counts from the end)
  bool quiet = false; // no progress on the progress stream
};

// What render wrote.
struct RenderSummary {
  std::string path;
  int frames = 0;
  double seconds = 0;            // drawing and encoding, without the renderer's set-up
  double setup_seconds = 0;      // the OpenGL context and MuJoCo's GL resources
  double frames_per_second = 0;  // frames / seconds
};

// Renders to output.out, through a temporary name (a temporary folder for a folder) renamed at
// the end, so that a failure leaves no partial file. Progress (frames done, frames/s, time left)
// goes to progress unless it is null or output.quiet. Throws kinefit::Error for a missing ffmpeg
// (an .mp4), an output folder that does not exist or cannot be written, a frame outside qpos,
// and what Renderer throws; checked before any frame is drawn.
RenderSummary renderTrajectory(const Model& model, const QposTrajectory& qpos, const KeypointSequence* keypoints,
                               const RenderOptions& options, const RenderOutput& output,
                               std::ostream* progress = nullptr);

// The image as PNG bytes (8-bit RGB).
std::string encodePng(const Image& image);

}  // namespace kinefit
