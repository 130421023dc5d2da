// Where rendered frames go: the kind of output from its name, the frames it holds, and the
// temporary names that are renamed only once every frame is written.
#pragma once

#include <string>
#include <utility>

#include "kinefit/keypoints.hpp"

namespace kinefit::internal {

enum class RenderKind { Video, Image, Folder };

// .mp4 -> Video, .png -> Image (case-insensitive), anything else a Folder of PNG frames.
RenderKind renderKind(const std::string& out);

// [begin, end) of a trajectory of `frames` rows for range (Python-style, as --frames everywhere).
// Throws kinefit::Error for a range outside the frames or selecting none.
std::pair<int, int> frameSpan(const FrameRange& range, int frames);

// A folder may be replaced only when it holds nothing but frame_NNNNN.png files (an earlier
// render); a missing one is fine. Throws kinefit::Error otherwise, and when out's parent folder
// does not exist or cannot be written.
void checkRenderTarget(const std::string& out, RenderKind kind);

// The file name of frame f in a folder: frame_00012.png.
std::string frameFileName(int f);

}  // namespace kinefit::internal
