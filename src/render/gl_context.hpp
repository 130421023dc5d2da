// An OpenGL context for MuJoCo's offscreen renderer on the CPU: Mesa's OSMesa (llvmpipe), loaded
// at run time so that kinefit's other commands run on machines without it, and a missing library
// is one clear error rather than a loader failure at start-up.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace kinefit::internal {

// Debian's libosmesa6 (libOSMesa.so.8).
constexpr const char* kOsmesaLibrary = "libOSMesa.so.8";

// A current OSMesa context drawing into its own width x height RGBA buffer. Made current on the
// calling thread; use it on that thread only. MuJoCo then renders into its own offscreen buffer.
class GlContext {
 public:
  // Loads library (RTLD_GLOBAL, so that MuJoCo finds the GL functions) and makes a context
  // current. Throws kinefit::Error naming the library and the package that provides it.
  GlContext(int width, int height, const std::string& library = kOsmesaLibrary);
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace kinefit::internal
