// PNG encoding of rendered frames with libpng (Debian's libpng16), in memory, so that callers
// write the bytes atomically or inline them in a report.
#pragma once

#include <string>

#include "kinefit/render.hpp"

namespace kinefit::internal {

// The image as PNG bytes (8-bit RGB, no interlace, default compression). Deterministic: the same
// pixels give the same bytes.
std::string encodePngBytes(const Image& image);

}  // namespace kinefit::internal
