#include "eval/bench_render.hpp"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "eval/bench_text.hpp"
#include "eval/synthetic.hpp"
#include "kinefit/render.hpp"
#include "model/model.hpp"
#include "render/video_pipe.hpp"
#include "util/atomic_file.hpp"

namespace kinefit::internal {
namespace {

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

RenderBenchResult runRenderBench(const BenchCommand& command, std::ostream& err) {
  RenderBenchResult result;
  result.repeats = command.repeats;
  result.frames = std::max(10, static_cast<int>(std::lround(150 * command.batch_scale)));
  double load[1] = {0};
  if (getloadavg(load, 1) == 1) result.load_average = load[0];

  const kinefit::Model model = kinefit::Model::load("mjcf/scene.xml", "h36m17");
  SyntheticOptions synth;
  synth.frames = result.frames;
  synth.seed = command.seed;
  const SyntheticMotion motion = synthesizeMotion(model.impl(), synth);
  RenderOptions options;
  options.width = result.width;
  options.height = result.height;
  const std::string video = uniqueTemporaryPath("kinefit_bench_render_", ".mp4");

  auto mp4 = [&] {
    RenderOutput output;
    output.out = video;
    output.quiet = true;
    const RenderSummary summary = renderTrajectory(model, motion.qpos, &motion.keypoints, options, output);
    result.setup_seconds.push_back(summary.setup_seconds);
    return summary.frames_per_second;
  };
  auto draw = [&] {
    Renderer renderer(model, motion.qpos, &motion.keypoints, options);
    Image image;
    const auto start = std::chrono::steady_clock::now();
    for (int f = 0; f < result.frames; ++f) renderer.draw(f, &image);
    return result.frames / secondsSince(start);
  };
  Image still;
  {
    Renderer renderer(model, motion.qpos, &motion.keypoints, options);
    renderer.draw(0, &still);
  }
  auto encode = [&] {
    const auto start = std::chrono::steady_clock::now();
    VideoPipe pipe(video, still.width, still.height, options.fps);
    for (int f = 0; f < result.frames; ++f) pipe.write(still);
    pipe.finish();
    return result.frames / secondsSince(start);
  };

  for (int turn = 0; turn < command.repeats; ++turn) {
    if (!command.quiet) err << "bench render: turn " << turn + 1 << " of " << command.repeats << "\n";
    double mp4_fps = 0, draw_fps = 0, encode_fps = 0;
    if (turn % 2 == 0) {
      mp4_fps = mp4();
      draw_fps = draw();
      encode_fps = encode();
    } else {
      encode_fps = encode();
      draw_fps = draw();
      mp4_fps = mp4();
    }
    result.mp4_fps.push_back(mp4_fps);
    result.draw_fps.push_back(draw_fps);
    result.encode_fps.push_back(encode_fps);
    result.mp4_over_draw.push_back(mp4_fps / draw_fps);
  }
  std::error_code ignored;
  std::filesystem::remove(video, ignored);
  result.median_mp4_fps = median(result.mp4_fps);
  result.median_draw_fps = median(result.draw_fps);
  result.median_encode_fps = median(result.encode_fps);
  result.median_setup = median(result.setup_seconds);
  result.median_ratio = median(result.mp4_over_draw);
  return result;
}

std::string renderBenchMarkdown(const BenchCommand& command, const RenderBenchResult& r) {
  auto runs = [](const std::vector<double>& values) {
    std::string text;
    for (double v : values) text += (text.empty() ? "" : ", ") + fixedText(v, 1);
    return text;
  };
  std::ostringstream md;
  md << "# Render speed\n\n"
     << "kinefit bench --suite render --repeats " << command.repeats << " --seed " << command.seed << "; "
     << r.frames << " frames of a synthetic motion of mjcf/scene.xml with its h36m17 keypoints at " << r.width << "x"
     << r.height << " (OSMesa llvmpipe, no shadows, reflections or multisampling; ffmpeg libx264 veryfast on one "
     << "thread); load average " << fixedText(r.load_average, 2) << " at the start. The cases take turns, every "
     << "other turn backwards; medians over " << r.repeats << " turns.\n\n"
     << "| case | frames/s (median) | every turn |\n|---|---|---|\n"
     << "| render to .mp4 (draw, read back, ffmpeg encode; without the set-up) | " << fixedText(r.median_mp4_fps, 1)
     << " | " << runs(r.mp4_fps) << " |\n"
     << "| baseline: draw and read back only | " << fixedText(r.median_draw_fps, 1) << " | " << runs(r.draw_fps) << " |\n"
     << "| baseline: ffmpeg encode only (one frame repeated) | " << fixedText(r.median_encode_fps, 1) << " | "
     << runs(r.encode_fps) << " |\n\n"
     << ".mp4 over draw-only, median of the per-turn ratios: " << fixedText(r.median_ratio, 2)
     << "; renderer set-up (OpenGL context, MuJoCo's GL resources): " << fixedText(r.median_setup, 2)
     << " s median. Target: >= 20 frames/s including the encode: "
     << (r.median_mp4_fps >= 20 ? "met" : "NOT met") << ".\n\n";
  return md.str();
}

}  // namespace kinefit::internal
