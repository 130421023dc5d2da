#include "render_command.hpp"

#include <cstdio>

#include "kinefit/kinefit.hpp"
#include "kinefit/render.hpp"

namespace kinefit::cli {

int runRender(const RenderCommand& command, std::ostream& out, std::ostream& err) {
  if (command.qpos.empty()) throw Error("render: --qpos FILE is required");
  if (command.out.empty()) throw Error("render: --out is required (an .mp4, a .png or a folder)");
  RenderOptions options;
  parseImageSize(command.size, &options.width, &options.height);
  options.camera = parseRenderCamera(command.camera);
  RenderOutput output;
  output.out = command.out;
  output.frames = parseFrameRange(command.frames);
  output.frame = command.frame;
  output.quiet = command.quiet;
  const Model model = Model::load(command.model, command.keypoints.empty() ? "" : command.layout);
  const QposFile qpos = readQpos(model, command.qpos);
  if (command.fps < 0) throw Error("render: --fps must be positive");
  options.fps = command.fps > 0 ? command.fps : qpos.time_step > 0 ? 1 / qpos.time_step : 30;
  KeypointInput keypoints;
  if (!command.keypoints.empty()) {
    KeypointOptions input;
    input.format = parseKeypointFormat(command.format);
    input.up = parseUpAxis(command.up);
    input.metres_per_unit = parseUnits(command.units);
    keypoints = readKeypoints(model, command.keypoints, input);
  }
  const RenderSummary summary = renderTrajectory(model, qpos.qpos, command.keypoints.empty() ? nullptr : &keypoints.keypoints,
                                                 options, output, &err);
  char line[256];
  std::snprintf(line, sizeof line, "rendered %d frame(s) at %dx%d, %.1f frames/s (set-up %.2f s); wrote ",
                summary.frames, options.width, options.height, summary.frames_per_second, summary.setup_seconds);
  out << line << summary.path << "\n";
  return 0;
}

}  // namespace kinefit::cli
