#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "kinefit/error.hpp"
#include "util/npy.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

namespace fs = std::filesystem;

// Builds an .npy prefix the way numpy does: magic, version, little-endian header length, the
// dict text padded with spaces so the data starts on a 64-byte boundary, and a final '\n'.
std::string npyPrefix(const std::string& dict, int major = 1) {
  const size_t length_bytes = major == 1 ? 2 : 4;
  std::string header = dict;
  const size_t unpadded = 8 + length_bytes + header.size() + 1;
  header.append(64 - unpadded % 64, ' ');
  header += '\n';
  std::string bytes = "\x93NUMPY";
  bytes += static_cast<char>(major);
  bytes += '\0';
  for (size_t i = 0; i < length_bytes; ++i) bytes += static_cast<char>((header.size() >> (8 * i)) & 0xff);
  return bytes + header;
}

std::string float64Bytes(const std::vector<double>& values) {
  std::string out;
  for (double value : values) {
    uint64_t bits;
    std::memcpy(&bits, &value, 8);
    for (int i = 0; i < 8; ++i) out += static_cast<char>((bits >> (8 * i)) & 0xff);
  }
  return out;
}

std::string float32Bytes(const std::vector<float>& values) {
  std::string out;
  for (float value : values) {
    uint32_t bits;
    std::memcpy(&bits, &value, 4);
    for (int i = 0; i < 4; ++i) out += static_cast<char>((bits >> (8 * i)) & 0xff);
  }
  return out;
}

std::string writeTemp(const std::string& name, const std::string& bytes) {
  const std::string path = test::makeTempDir() + "/" + name;
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Returns the message of the kinefit::Error that reading path throws ("" if none is thrown).
std::string readError(const std::string& path) {
  try {
    readNpy(path);
  } catch (const Error& error) {
    return error.what();
  }
  return "";
}

void expectOneLine(const std::string& message) {
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

const char kF8Dict[] = "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3), }";

TEST(Npy, ReadsFloat64) {
  const std::vector<double> values = {1.5, -2.25, 0.0, 1e-300, 3.0e10, -7.0};
  const std::string path = writeTemp("a.npy", npyPrefix(kF8Dict) + float64Bytes(values));
  const NpyArray array = readNpy(path);
  EXPECT_EQ(array.shape, (std::vector<size_t>{2, 3}));
  EXPECT_EQ(array.data, values);
}

TEST(Npy, ReadsFloat32AsDouble) {
  const std::vector<float> values = {0.1f, -1.75f, 1e20f, 0.0f};
  const std::string path = writeTemp(
      "a.npy", npyPrefix("{'descr': '<f4', 'fortran_order': False, 'shape': (4,), }") + float32Bytes(values));
  const NpyArray array = readNpy(path);
  EXPECT_EQ(array.shape, (std::vector<size_t>{4}));
  ASSERT_EQ(array.data.size(), 4u);
  for (size_t i = 0; i < values.size(); ++i) EXPECT_EQ(array.data[i], static_cast<double>(values[i]));
}

TEST(Npy, HeaderKeysInAnyOrderWithOrWithoutTrailingComma) {
  const std::vector<double> values = {1, 2, 3, 4, 5, 6};
  for (const std::string dict : {"{'shape': (2, 3), 'fortran_order': False, 'descr': '<f8'}",
                                 "{ \"fortran_order\" :False,'shape':(2,3,),  'descr':'<f8' , }",
                                 "{'descr':'<f8','shape':( 2 , 3 ),'fortran_order':False}"}) {
    SCOPED_TRACE(dict);
    const NpyArray array = readNpy(writeTemp("a.npy", npyPrefix(dict) + float64Bytes(values)));
    EXPECT_EQ(array.shape, (std::vector<size_t>{2, 3}));
    EXPECT_EQ(array.data, values);
  }
}

TEST(Npy, ReadsFormatVersions2And3) {
  const std::vector<double> values = {1, 2, 3, 4, 5, 6};
  for (int major : {2, 3}) {
    const NpyArray array = readNpy(writeTemp("a.npy", npyPrefix(kF8Dict, major) + float64Bytes(values)));
    EXPECT_EQ(array.shape, (std::vector<size_t>{2, 3})) << "version " << major;
    EXPECT_EQ(array.data, values) << "version " << major;
  }
}

TEST(Npy, AcceptsNativeByteOrderOnLittleEndianHost) {
  const std::string path = writeTemp(
      "a.npy", npyPrefix("{'descr': '=f8', 'fortran_order': False, 'shape': (2,), }") + float64Bytes({4, 5}));
  EXPECT_EQ(readNpy(path).data, (std::vector<double>{4, 5}));
}

TEST(Npy, ReadsRankZeroAndEmptyArrays) {
  const NpyArray scalar = readNpy(writeTemp(
      "s.npy", npyPrefix("{'descr': '<f8', 'fortran_order': False, 'shape': (), }") + float64Bytes({42})));
  EXPECT_TRUE(scalar.shape.empty());
  EXPECT_EQ(scalar.data, (std::vector<double>{42}));

  const NpyArray empty = readNpy(
      writeTemp("e.npy", npyPrefix("{'descr': '<f8', 'fortran_order': False, 'shape': (0, 17, 3), }")));
  EXPECT_EQ(empty.shape, (std::vector<size_t>{0, 17, 3}));
  EXPECT_TRUE(empty.data.empty());
}

TEST(Npy, IgnoresBytesAfterTheData) {
  const std::string path = writeTemp("a.npy", npyPrefix(kF8Dict) + float64Bytes({1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(readNpy(path).data.size(), 6u);
}

TEST(Npy, RejectsBigEndianWithTheExpectedMessage) {
  const std::string path =
      writeTemp("big.npy", npyPrefix("{'descr': '>f8', 'fortran_order': False, 'shape': (2, 3), }") +
                               std::string(48, '\0'));
  const std::string message = readError(path);
  EXPECT_NE(message.find(path + ": dtype '>f8' is not supported; expected little-endian float32 or float64 "
                                "('<f4', '<f8')"),
            std::string::npos)
      << message;
  expectOneLine(message);
}

TEST(Npy, RejectsNonFloatDtypes) {
  for (const std::string descr : {"'<i4'", "'<i8'", "'|O'", "'<f2'", "'<c16'", "'|b1'", "[('x', '<f8')]"}) {
    SCOPED_TRACE(descr);
    const std::string path =
        writeTemp("t.npy", npyPrefix("{'descr': " + descr + ", 'fortran_order': False, 'shape': (2,), }") +
                               std::string(32, '\0'));
    EXPECT_THROW(readNpy(path), Error);
    const std::string message = readError(path);
    EXPECT_NE(message.find("is not supported; expected little-endian float32 or float64"), std::string::npos)
        << message;
    expectOneLine(message);
  }
}

TEST(Npy, RejectsFortranOrder) {
  const std::string path =
      writeTemp("f.npy", npyPrefix("{'descr': '<f8', 'fortran_order': True, 'shape': (2, 3), }") +
                             float64Bytes({1, 2, 3, 4, 5, 6}));
  EXPECT_THROW(readNpy(path), Error);
  const std::string message = readError(path);
  EXPECT_NE(message.find(path + ": fortran_order True"), std::string::npos) << message;
}

TEST(Npy, RejectsTruncatedData) {
  const std::string path = writeTemp("t.npy", npyPrefix(kF8Dict) + float64Bytes({1, 2, 3, 4, 5}) + "abc");
  EXPECT_THROW(readNpy(path), Error);
  const std::string message = readError(path);
  EXPECT_NE(message.find("truncated .npy data: shape (2, 3) of 64-bit floats needs 48 bytes, found 43"),
            std::string::npos)
      << message;
}

TEST(Npy, RejectsShapesTooLargeForTheFile) {
  const std::string path = writeTemp(
      "t.npy", npyPrefix("{'descr': '<f8', 'fortran_order': False, 'shape': (4294967296, 4294967296, 8), }") +
                   float64Bytes({1, 2}));
  EXPECT_NE(readError(path).find("truncated .npy data"), std::string::npos) << readError(path);
}

TEST(Npy, RejectsTruncatedHeader) {
  std::string bytes = npyPrefix(kF8Dict);
  bytes.resize(40);
  const std::string path = writeTemp("t.npy", bytes);
  EXPECT_NE(readError(path).find("truncated .npy file: header of 118 bytes declared"), std::string::npos)
      << readError(path);
  EXPECT_NE(readError(writeTemp("t.npy", "\x93NUMPY\x01")).find("not an .npy file"), std::string::npos);
}

TEST(Npy, RejectsBadMagicAndVersion) {
  const std::string text = writeTemp("text.npy", "0.0 0.0 1.0\n1.0 2.0 3.0\n");
  EXPECT_NE(readError(text).find(text + ": not an .npy file"), std::string::npos) << readError(text);

  std::string bytes = npyPrefix(kF8Dict) + float64Bytes({1, 2, 3, 4, 5, 6});
  bytes[6] = 4;
  const std::string v4 = writeTemp("v4.npy", bytes);
  EXPECT_NE(readError(v4).find(".npy format version 4.0 is not supported; expected 1.0, 2.0 or 3.0"),
            std::string::npos)
      << readError(v4);
}

TEST(Npy, RejectsMalformedHeaders) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"{'descr' '<f8', 'fortran_order': False, 'shape': (2, 3), }", "malformed .npy header: expected ':'"},
      {"{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3), ", "malformed .npy header: expected"},
      {"{'descr': '<f8', 'fortran_order': False}", ".npy header has no 'shape' entry"},
      {"{'shape': (2, 3), 'fortran_order': False}", ".npy header has no 'descr' entry"},
      {"{'descr': '<f8', 'fortran_order': 0, 'shape': (2, 3), }",
       "'fortran_order' is 0; expected True or False"},
      {"{'descr': '<f8', 'fortran_order': False, 'shape': 6, }", "'shape' is 6; expected a tuple"},
      {"{'descr': '<f8', 'fortran_order': False, 'shape': (2, -3), }", "malformed .npy header"},
      {"{'descr': '<f8', 'fortran_order': False, 'shape': (2, 'a'), }", "expected a tuple of non-negative"},
      {"{'descr': '<f8', 'fortran_order': None, 'shape': (2, 3), }", "malformed .npy header"},
  };
  for (const auto& [dict, expected] : cases) {
    SCOPED_TRACE(dict);
    const std::string path = writeTemp("m.npy", npyPrefix(dict) + float64Bytes({1, 2, 3, 4, 5, 6}));
    const std::string message = readError(path);
    EXPECT_NE(message.find(expected), std::string::npos) << message;
    EXPECT_EQ(message.rfind(path, 0), 0u) << message;
    expectOneLine(message);
  }
}

TEST(Npy, RejectsMissingEmptyAndDirectoryPaths) {
  const std::string dir = test::makeTempDir();
  EXPECT_NE(readError(dir + "/absent.npy").find(dir + "/absent.npy: no such file"), std::string::npos);
  EXPECT_NE(readError(dir).find(dir + ": is a directory"), std::string::npos) << readError(dir);
  const std::string empty = writeTemp("empty.npy", "");
  EXPECT_NE(readError(empty).find(empty + ": file is empty"), std::string::npos) << readError(empty);
}

TEST(Npy, WriterHeaderIsByteIdenticalToNumpy) {
  const std::string dir = test::makeTempDir();
  // What numpy.save(np.zeros((4, 3))) writes: 118-byte header (0x76), data at byte 128.
  std::string expected = std::string("\x93NUMPY\x01\x00\x76\x00", 10) +
                         "{'descr': '<f8', 'fortran_order': False, 'shape': (4, 3), }";
  expected.append(127 - expected.size(), ' ');
  expected += '\n';
  writeNpy(dir + "/a.npy", {4, 3}, std::vector<double>(12, 0.0));
  const std::string bytes = readBytes(dir + "/a.npy");
  ASSERT_EQ(bytes.size(), 128u + 12 * 8);
  EXPECT_EQ(bytes.substr(0, 128), expected);
  EXPECT_EQ(bytes.substr(128), std::string(96, '\0'));

  writeNpy(dir + "/b.npy", {7}, std::vector<double>(7, 1.0));
  const std::string rank1 = readBytes(dir + "/b.npy");
  EXPECT_EQ(rank1.substr(10, 57), "{'descr': '<f8', 'fortran_order': False, 'shape': (7,), }");
  EXPECT_EQ(rank1.substr(67, 127 - 67), std::string(127 - 67, ' '));
  EXPECT_EQ(rank1[127], '\n');
  EXPECT_EQ(rank1.substr(128, 8), float64Bytes({1.0}));
}

TEST(Npy, WriterAlignsDataTo64BytesForManyShapes) {
  const std::string dir = test::makeTempDir();
  const std::vector<std::vector<size_t>> shapes = {{},
                                                   {0},
                                                   {1},
                                                   {3, 1},
                                                   {123456789012345, 0},
                                                   {1000000, 0},
                                                   {2, 3, 4, 5, 6, 7, 8, 9, 1, 1, 1, 1, 1, 1},
                                                   {0, 70}};
  for (const auto& shape : shapes) {
    size_t count = 1;
    for (size_t extent : shape) count *= extent;
    writeNpy(dir + "/s.npy", shape, std::vector<double>(count, 2.5));
    const std::string bytes = readBytes(dir + "/s.npy");
    const size_t header_length =
        static_cast<unsigned char>(bytes[8]) | (static_cast<unsigned char>(bytes[9]) << 8);
    EXPECT_EQ((10 + header_length) % 64, 0u);
    EXPECT_EQ(bytes[10 + header_length - 1], '\n');
    EXPECT_EQ(bytes.size(), 10 + header_length + 8 * count);
    const NpyArray back = readNpy(dir + "/s.npy");
    EXPECT_EQ(back.shape, shape);
    EXPECT_EQ(back.data, std::vector<double>(count, 2.5));
  }
}

TEST(Npy, RoundTripsValuesExactly) {
  const std::string path = test::makeTempDir() + "/r.npy";
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> values = {0.1, -0.0, nan, 1e308, -4.9e-324, 1.0 / 3.0, 7, 8, 9, 10, 11, 12, 13, 14, 15};
  writeNpy(path, {5, 3}, values);
  const NpyArray back = readNpy(path);
  EXPECT_EQ(back.shape, (std::vector<size_t>{5, 3}));
  ASSERT_EQ(back.data.size(), values.size());
  for (size_t i = 0; i < values.size(); ++i) {
    EXPECT_EQ(std::memcmp(&back.data[i], &values[i], sizeof(double)), 0) << "element " << i;
  }
  // No temporary file is left next to the output.
  size_t entries = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(path).parent_path())) {
    (void)entry;
    ++entries;
  }
  EXPECT_EQ(entries, 1u);
}

TEST(Npy, WriterRejectsMismatchedSizeAndBadDirectory) {
  const std::string dir = test::makeTempDir();
  try {
    writeNpy(dir + "/x.npy", {4, 3}, std::vector<double>(11, 0.0));
    ADD_FAILURE() << "no exception";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("shape (4, 3) holds 12 values but 11 were given"),
              std::string::npos)
        << error.what();
  }
  EXPECT_FALSE(fs::exists(dir + "/x.npy"));
  EXPECT_THROW(writeNpy(dir + "/no/such/dir/x.npy", {1}, {1.0}), Error);
}

TEST(Npy, ReadsTheRealMotionBertFile) {
  KINEFIT_REQUIRE_SHARED("data/motionbert_baseball_277f_h36m17.npy");
  const NpyArray array = readNpy(test::sharedPath("data/motionbert_baseball_277f_h36m17.npy"));
  EXPECT_EQ(array.shape, (std::vector<size_t>{277, 17, 3}));
  ASSERT_EQ(array.data.size(), 277u * 17 * 3);
  for (double value : array.data) {
    ASSERT_TRUE(std::isfinite(value));
    ASSERT_LT(std::abs(value), 10.0);  // MotionBERT output is roughly metre-scaled
  }
}

}  // namespace
}  // namespace kinefit::internal
