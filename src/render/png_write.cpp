#include "render/png_write.hpp"

#include <png.h>

#include "kinefit/error.hpp"

namespace kinefit::internal {
namespace {

void appendToString(png_structp png, png_bytep data, png_size_t length) {
  static_cast<std::string*>(png_get_io_ptr(png))->append(reinterpret_cast<const char*>(data), length);
}

void noFlush(png_structp) {}

[[noreturn]] void pngError(png_structp, png_const_charp message) { throw Error(std::string("png: ") + message); }

void pngWarning(png_structp, png_const_charp) {}

}  // namespace

std::string encodePngBytes(const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<size_t>(image.width) * image.height * 3) {
    throw Error("png: an image of " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                " needs width * height * 3 bytes, got " + std::to_string(image.rgb.size()));
  }
  std::string bytes;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, pngError, pngWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    throw Error("png: out of memory");
  }
  // libpng reports errors through pngError, which throws; the structs are freed either way.
  try {
    png_set_write_fn(png, &bytes, appendToString, noFlush);
    png_set_IHDR(png, info, image.width, image.height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (int y = 0; y < image.height; ++y) {
      png_write_row(png, const_cast<png_bytep>(&image.rgb[static_cast<size_t>(y) * image.width * 3]));
    }
    png_write_end(png, nullptr);
  } catch (...) {
    png_destroy_write_struct(&png, &info);
    throw;
  }
  png_destroy_write_struct(&png, &info);
  return bytes;
}

}  // namespace kinefit::internal
