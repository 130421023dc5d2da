// PNG encoding (src/render/png_write.hpp): a valid header with the image's size, read back by
// libpng pixel for pixel, the same bytes for the same image.
#include <gtest/gtest.h>
#include <png.h>

#include <cstring>

#include "render/png_write.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

TEST(PngWrite, AnImageReadsBackPixelForPixel) {
  Image image;
  image.width = 5;
  image.height = 3;
  for (int i = 0; i < 5 * 3 * 3; ++i) image.rgb.push_back(static_cast<unsigned char>(i * 17));
  const std::string bytes = encodePngBytes(image);
  ASSERT_GT(bytes.size(), 8u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  EXPECT_EQ(bytes, encodePngBytes(image));

  png_image read;
  std::memset(&read, 0, sizeof read);
  read.version = PNG_IMAGE_VERSION;
  ASSERT_TRUE(png_image_begin_read_from_memory(&read, bytes.data(), bytes.size()));
  EXPECT_EQ(read.width, 5u);
  EXPECT_EQ(read.height, 3u);
  read.format = PNG_FORMAT_RGB;
  std::vector<unsigned char> pixels(PNG_IMAGE_SIZE(read));
  ASSERT_TRUE(png_image_finish_read(&read, nullptr, pixels.data(), 0, nullptr));
  EXPECT_EQ(pixels, image.rgb);
}

TEST(PngWrite, AnImageOfTheWrongSizeIsRefused) {
  Image image;
  image.width = 4;
  image.height = 4;
  image.rgb.resize(10);
  EXPECT_TRUE(contains(errorOf([&] { encodePngBytes(image); }), "needs width * height * 3 bytes"));
}

}  // namespace
}  // namespace kinefit::internal
