// `kinefit render`: a qpos trajectory drawn by MuJoCo's offscreen renderer (kinefit/render.hpp)
// into an .mp4, one .png or a folder of .png frames, with the keypoints when given.
#pragma once

#include <ostream>
#include <string>

namespace kinefit::cli {

struct RenderCommand {
  std::string model = "mjcf/scene.xml";
  std::string qpos;               // qpos.csv or qpos.npy (frames x nq)
  std::string keypoints;          // optional: drawn as spheres joined by their links
  std::string layout = "h36m17";  // used only with keypoints
  std::string format = "auto";    // keypoint file format
  std::string up = "z";           // the keypoints' up axis
  std::string units = "auto";     // the keypoints' units
  std::string frames;             // "A:B" of the qpos rows (an .mp4 or a folder)
  int frame = 0;                  // the frame of a .png
  std::string size = "640x480";   // WIDTHxHEIGHT
  std::string camera = "track";   // track | fixed | a <camera> name of the model
  double fps = 0;                 // the video's frame rate; 0: the qpos.csv time column's, else 30
  std::string out;                // .mp4, .png or a folder
  bool quiet = false;
};

// Renders and prints one line: what was written, frames and frames/s. Throws kinefit::Error for
// bad input before any frame is drawn.
int runRender(const RenderCommand& command, std::ostream& out, std::ostream& err);

}  // namespace kinefit::cli
