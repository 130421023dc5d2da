// `kinefit bench --suite render`: frames per second of `kinefit render` to an .mp4 at 640x480
// (drawing, reading back and ffmpeg's encoding, which runs in its own process), against two
// baselines measured in the same run: drawing alone (frames discarded) and encoding alone (one
// drawn frame sent again and again). The three cases take turns, every other turn backwards, and
// ratios are taken within a turn, so that a shared machine's spells fall on both sides.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "kinefit/evaluation.hpp"

namespace kinefit::internal {

struct RenderBenchResult {
  int frames = 0;                 // per run
  int width = 640, height = 480;
  int repeats = 0;
  double load_average = 0;        // 1-minute load average when the suite started
  std::vector<double> mp4_fps, draw_fps, encode_fps;  // per turn [frames/s]
  std::vector<double> setup_seconds;                  // the renderer's set-up per mp4 run [s]
  std::vector<double> mp4_over_draw;                  // per turn: mp4 fps / draw-only fps
  double median_mp4_fps = 0, median_draw_fps = 0, median_encode_fps = 0, median_setup = 0, median_ratio = 0;
};

// Runs the suite: a synthetic motion of mjcf/scene.xml (150 frames times command.batch_scale, at
// least 10) with its h36m17 keypoints, command.repeats turns. Progress to err unless quiet.
// Throws kinefit::Error when rendering or ffmpeg fails.
RenderBenchResult runRenderBench(const BenchCommand& command, std::ostream& err);

// The suite's Markdown: the method, one row per case with the median and every turn, the ratio,
// and the target (>= 20 frames/s including the encode).
std::string renderBenchMarkdown(const BenchCommand& command, const RenderBenchResult& result);

}  // namespace kinefit::internal
