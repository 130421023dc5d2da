#include "render/gl_context.hpp"

#include <GL/osmesa.h>
#include <dlfcn.h>

#include "kinefit/error.hpp"

namespace kinefit::internal {

struct GlContext::Impl {
  void* library = nullptr;
  OSMesaContext context = nullptr;
  std::vector<unsigned char> buffer;  // OSMesa's own colour buffer (MuJoCo draws offscreen)
  decltype(&OSMesaDestroyContext) destroy = nullptr;
};

GlContext::GlContext(int width, int height, const std::string& library) : impl_(std::make_unique<Impl>()) {
  const std::string missing = "render: cannot load " + library + " (Mesa's off-screen OpenGL on the CPU; Debian: " +
                              "apt-get install libosmesa6)";
  impl_->library = dlopen(library.c_str(), RTLD_NOW | RTLD_GLOBAL);
  if (!impl_->library) throw Error(missing);
  auto create = reinterpret_cast<decltype(&OSMesaCreateContextExt)>(dlsym(impl_->library, "OSMesaCreateContextExt"));
  auto make_current = reinterpret_cast<decltype(&OSMesaMakeCurrent)>(dlsym(impl_->library, "OSMesaMakeCurrent"));
  impl_->destroy = reinterpret_cast<decltype(&OSMesaDestroyContext)>(dlsym(impl_->library, "OSMesaDestroyContext"));
  if (!create || !make_current || !impl_->destroy) throw Error(missing + ": it lacks the OSMesa functions");
  impl_->context = create(OSMESA_RGBA, 24, 8, 8, nullptr);
  if (!impl_->context) throw Error("render: OSMesaCreateContextExt failed (" + library + ")");
  impl_->buffer.resize(static_cast<size_t>(width) * height * 4);
  if (!make_current(impl_->context, impl_->buffer.data(), GL_UNSIGNED_BYTE, width, height)) {
    impl_->destroy(impl_->context);
    throw Error("render: OSMesaMakeCurrent failed for a " + std::to_string(width) + "x" + std::to_string(height) +
                " buffer (" + library + ")");
  }
}

GlContext::~GlContext() {
  if (impl_ && impl_->context) impl_->destroy(impl_->context);
  // The library stays loaded: MuJoCo keeps pointers to its GL functions.
}

}  // namespace kinefit::internal
