#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <tuple>
#include <vector>

#include "kinefit/error.hpp"
#include "io/keypoint_io.hpp"
#include "kinefit/option_text.hpp"
#include "model/layout.hpp"
#include "util/npy.hpp"
#include "test_support.hpp"
#include "model/virtual_keypoints.hpp"

namespace kinefit::internal {
namespace {

const std::vector<std::string> kH36mNames = {
    "pelvis", "r_hip", "r_knee",     "r_ankle", "l_hip",   "l_knee",     "l_ankle", "spine",  "thorax",
    "neck",   "head",  "l_shoulder", "l_elbow", "l_wrist", "r_shoulder", "r_elbow", "r_wrist"};
constexpr int kHead = 10;
constexpr int kPelvis = 0;

std::string writeTemp(const std::string& name, const std::string& bytes) {
  const std::string path = test::makeTempDir() + "/" + name;
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

KeypointReadOptions options(int keypoints, std::vector<std::string> names = {}) {
  KeypointReadOptions result;
  result.keypoints = keypoints;
  result.names = std::move(names);
  return result;
}

// The message of the kinefit::Error that reading throws, or "" when it does not throw.
std::string readError(const std::string& path, const KeypointReadOptions& read_options) {
  try {
    readKeypoints(path, read_options);
  } catch (const Error& error) {
    return error.what();
  }
  return "";
}

#define EXPECT_READ_ERROR(path, read_options, substring)                               \
  do {                                                                                 \
    EXPECT_THROW(readKeypoints((path), (read_options)), Error);                        \
    const std::string message_ = readError((path), (read_options));                    \
    EXPECT_NE(message_.find(substring), std::string::npos) << "message: " << message_; \
    EXPECT_EQ(message_.find('\n'), std::string::npos) << "multi-line: " << message_;   \
  } while (0)

// An .npy file as numpy writes it: v1.0 header padded to 64 bytes, float32 or float64 data.
std::string npyBytes(const std::string& shape, const std::vector<double>& values, bool float32) {
  std::string header = std::string("{'descr': '") + (float32 ? "<f4" : "<f8") +
                       "', 'fortran_order': False, 'shape': " + shape + ", }";
  header.append(64 - (10 + header.size() + 1) % 64, ' ');
  header += '\n';
  std::string bytes = std::string("\x93NUMPY\x01\x00", 8);
  bytes += static_cast<char>(header.size() & 0xff);
  bytes += static_cast<char>(header.size() >> 8);
  bytes += header;
  for (double value : values) {
    uint64_t bits = 0;
    if (float32) {
      const float narrow = static_cast<float>(value);
      uint32_t bits32;
      std::memcpy(&bits32, &narrow, 4);
      bits = bits32;
    } else {
      std::memcpy(&bits, &value, 8);
    }
    for (int i = 0; i < (float32 ? 4 : 8); ++i) bytes += static_cast<char>((bits >> (8 * i)) & 0xff);
  }
  return bytes;
}

std::string rows(int count) {
  std::string text;
  for (int i = 0; i < count; ++i) text += std::to_string(i) + " 0.5 -1\n";
  return text;
}

// ---- text --------------------------------------------------------------------------------------

TEST(KeypointText, ParsesWhitespaceCommasCommentsAndBlankLines) {
  const std::string path = writeTemp("k.txt",
                                     "# two frames of two keypoints\n"
                                     "1 2 3\r\n"
                                     "\n"
                                     "  4,5,  6  \n"
                                     "   # indented comment\n"
                                     "7\t8\t9\n"
                                     "-1.5e-1, +2E2 ,0\n");
  KeypointReadOptions read_options = options(2);
  read_options.fps = 60;
  const KeypointSequence sequence = readKeypoints(path, read_options);
  EXPECT_EQ(sequence.frames, 2);
  EXPECT_EQ(sequence.keypoints, 2);
  EXPECT_EQ(sequence.fps, 60);
  EXPECT_EQ(sequence.source, path);
  EXPECT_TRUE(sequence.confidence.empty());
  EXPECT_EQ(sequence.xyz, (std::vector<double>{1, 2, 3, 4, 5, 6, 7, 8, 9, -0.15, 200, 0}));
  EXPECT_EQ(sequence.point(1, 1), Eigen::Vector3d(-0.15, 200, 0));
}

TEST(KeypointText, NanRowMakesTheKeypointMissing) {
  const std::string path = writeTemp("k.txt", "1 2 3\nnan nan nan\nNaN 1 2\n4 5 6\n");
  const KeypointSequence sequence = readKeypoints(path, options(2));
  ASSERT_EQ(sequence.frames, 2);
  EXPECT_TRUE(sequence.present(0, 0));
  EXPECT_FALSE(sequence.present(0, 1));
  EXPECT_FALSE(sequence.present(1, 0));
  EXPECT_TRUE(sequence.present(1, 1));
  EXPECT_EQ(sequence.point(1, 0).y(), 1);
}

TEST(KeypointText, RowCountMustBeAMultipleOfTheKeypointCount) {
  const std::string sixteen = writeTemp("k.txt", rows(16));
  EXPECT_READ_ERROR(sixteen, options(17), sixteen + ": 16 rows is not a multiple of 17 keypoints per frame");
  const std::string many = writeTemp("k.txt", rows(256));
  EXPECT_READ_ERROR(many, options(17), ": 256 rows is not a multiple of 17 keypoints per frame");
  EXPECT_EQ(readKeypoints(writeTemp("k.txt", rows(34)), options(17)).frames, 2);
}

TEST(KeypointText, RowWithOtherThanThreeNumbersNamesTheLine) {
  const std::string two = writeTemp("k.txt", "# header\n1 2 3\n1 2\n");
  EXPECT_READ_ERROR(two, options(1), two + ":3: expected 3 numbers (x y z), found 2");
  const std::string four = writeTemp("k.txt", "1 2 3 4\n");
  EXPECT_READ_ERROR(four, options(1), four + ":1: expected 3 numbers (x y z), found 4");
}

TEST(KeypointText, RejectsTokensThatAreNotWholeNumbers) {
  const std::string path = writeTemp("k.txt", "1 2 3\n1.2abc 0 0\n");
  EXPECT_READ_ERROR(path, options(1), path + ":2: expected a number, found '1.2abc'");
  EXPECT_READ_ERROR(writeTemp("k.txt", "1 2 x\n"), options(1), ":1: expected a number, found 'x'");
  EXPECT_READ_ERROR(writeTemp("k.txt", "1 2 inf\n"), options(1), ":1: expected a finite number, found 'inf'");
  EXPECT_READ_ERROR(writeTemp("k.txt", "1 2 1e999\n"), options(1), "expected a finite number, found '1e999'");
}

TEST(KeypointText, RejectsEmptyCommentOnlyMissingAndDirectoryInputs) {
  const std::string empty = writeTemp("k.txt", "");
  EXPECT_READ_ERROR(empty, options(17), empty + ": file is empty");
  const std::string comments = writeTemp("k.txt", "# nothing\n\n   \n");
  EXPECT_READ_ERROR(comments, options(17), comments + ": no keypoint rows found");
  const std::string dir = test::makeTempDir();
  EXPECT_READ_ERROR(dir + "/absent.txt", options(17), dir + "/absent.txt: no such file");
  EXPECT_READ_ERROR(dir, options(17), dir + ": is a directory");
  EXPECT_READ_ERROR(dir + "/absent.npy", options(17), "absent.npy: no such file");
}

TEST(KeypointText, RejectsAnUnreadableFile) {
  if (geteuid() == 0) GTEST_SKIP() << "root can read any file";
  const std::string path = writeTemp("k.txt", rows(1));
  ASSERT_EQ(chmod(path.c_str(), 0), 0);
  EXPECT_READ_ERROR(path, options(1), path + ": cannot open for reading");
}

TEST(KeypointText, NamesAnNpyFileReadAsText) {
  const std::string path = writeTemp("k.dat", npyBytes("(1, 1, 3)", {1, 2, 3}, false));
  EXPECT_READ_ERROR(path, options(1), path + ": is an .npy file but is being read as text");
}

TEST(KeypointText, RequiresAPositiveKeypointCount) {
  EXPECT_READ_ERROR(writeTemp("k.txt", rows(3)), options(0),
                    "keypoint count is 0; expected a positive number");
}

TEST(KeypointText, ReadsTheReferenceCyclistFile) {
  KINEFIT_REQUIRE_SHARED("data/motionbert_cyclist_fall_15f_h36m17.txt");
  const std::string path = test::sharedPath("data/motionbert_cyclist_fall_15f_h36m17.txt");
  const KeypointSequence sequence = readKeypoints(path, options(17, kH36mNames));
  EXPECT_EQ(sequence.frames, 15);
  EXPECT_EQ(sequence.keypoints, 17);
  EXPECT_EQ(sequence.source, path);
  EXPECT_TRUE(sequence.confidence.empty());
  EXPECT_EQ(sequence.point(0, kPelvis), Eigen::Vector3d(0, 0, 6.358672380447387695e-01));
  EXPECT_DOUBLE_EQ(sequence.point(0, 1).y(), -9.626718610525131226e-02);
  for (int f = 0; f < sequence.frames; ++f)
    for (int k = 0; k < sequence.keypoints; ++k) ASSERT_TRUE(sequence.present(f, k));
}

// ---- npy ---------------------------------------------------------------------------------------

TEST(KeypointNpy, ReadsFramesByKeypointsByThree) {
  std::vector<double> values;
  for (int i = 0; i < 2 * 3 * 3; ++i) values.push_back(i * 0.5);
  values[3 * 4 + 1] = std::nan("");  // frame 1, keypoint 1
  const std::string path = writeTemp("k.npy", npyBytes("(2, 3, 3)", values, false));
  const KeypointSequence sequence = readKeypoints(path, options(3));
  EXPECT_EQ(sequence.frames, 2);
  EXPECT_EQ(sequence.keypoints, 3);
  EXPECT_TRUE(sequence.confidence.empty());
  EXPECT_EQ(sequence.point(1, 2), Eigen::Vector3d(7.5, 8, 8.5));
  EXPECT_FALSE(sequence.present(1, 1));
  EXPECT_TRUE(sequence.present(1, 0));
}

TEST(KeypointNpy, FourthColumnIsConfidence) {
  // 1 frame, 2 keypoints: the second has NaN confidence, which marks it missing.
  const std::vector<double> values = {1, 2, 3, 0.25, 4, 5, 6, std::nan("")};
  const KeypointSequence sequence =
      readKeypoints(writeTemp("k.npy", npyBytes("(1, 2, 4)", values, true)), options(2));
  ASSERT_EQ(sequence.confidence.size(), 2u);
  EXPECT_EQ(sequence.confidence[0], 0.25);
  EXPECT_EQ(sequence.point(0, 0), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(sequence.confidence[1], 0.0);
  EXPECT_FALSE(sequence.present(0, 1));

  const std::string negative = writeTemp("k.npy", npyBytes("(1, 1, 4)", {1, 2, 3, -1}, false));
  EXPECT_READ_ERROR(negative, options(1), "confidence -1.000000 of keypoint 0 in frame 0 is invalid");
}

TEST(KeypointNpy, RejectsOtherShapesSayingWhatWasExpected) {
  const std::string wrong_j = writeTemp("k.npy", npyBytes("(1, 16, 3)", std::vector<double>(48, 0), false));
  EXPECT_READ_ERROR(wrong_j, options(17),
                    wrong_j +
                        ": array shape (1, 16, 3) is not supported; expected (frames, 17, 3), or "
                        "(frames, 17, 4) with confidence last");
  const std::string flat = writeTemp("k.npy", npyBytes("(2, 51)", std::vector<double>(102, 0), false));
  EXPECT_READ_ERROR(flat, options(17), "array shape (2, 51) is not supported");
  const std::string rank1 = writeTemp("k.npy", npyBytes("(3,)", {1, 2, 3}, false));
  EXPECT_READ_ERROR(rank1, options(1), "array shape (3,) is not supported");
  const std::string five = writeTemp("k.npy", npyBytes("(1, 1, 5)", {1, 2, 3, 4, 5}, false));
  EXPECT_READ_ERROR(five, options(1), "array shape (1, 1, 5) is not supported");
  const std::string no_frames = writeTemp("k.npy", npyBytes("(0, 17, 3)", {}, false));
  EXPECT_READ_ERROR(no_frames, options(17), no_frames + ": array has 0 frames");
}

TEST(KeypointNpy, PassesNpyErrorsThrough) {
  std::string bytes = npyBytes("(1, 1, 3)", {1, 2, 3}, false);
  bytes.replace(bytes.find("<f8"), 3, ">f8");
  EXPECT_READ_ERROR(writeTemp("k.npy", bytes), options(1), "dtype '>f8' is not supported");
}

TEST(KeypointNpy, RealMotionBertFileIsYDownAndBecomesZUp) {
  KINEFIT_REQUIRE_SHARED("data/motionbert_baseball_277f_h36m17.npy");
  const std::string path = test::sharedPath("data/motionbert_baseball_277f_h36m17.npy");
  KeypointSequence sequence = readKeypoints(path, options(17, kH36mNames));
  EXPECT_EQ(sequence.frames, 277);
  EXPECT_EQ(sequence.keypoints, 17);
  EXPECT_TRUE(sequence.confidence.empty());

  auto meanHeadMinusPelvis = [](const KeypointSequence& s) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int f = 0; f < s.frames; ++f) sum += s.point(f, kHead) - s.point(f, kPelvis);
    return Eigen::Vector3d(sum / s.frames);
  };
  const Eigen::Vector3d raw = meanHeadMinusPelvis(sequence);
  EXPECT_LT(raw.y(), 0) << "MotionBERT output is y-down: " << raw.transpose();

  const UpAxis up = parseUpAxis("-y");
  toWorldFrame(sequence, up.axis, up.sign, parseUnits("m"));
  const Eigen::Vector3d world = meanHeadMinusPelvis(sequence);
  EXPECT_GT(world.z(), 0) << world.transpose();
  EXPECT_DOUBLE_EQ(world.z(), -raw.y());
  EXPECT_GT(world.z(), 0.3) << "head should be well above the pelvis";
}

// ---- csv ---------------------------------------------------------------------------------------

const std::vector<std::string> kThree = {"Pelvis", "head", "l_wrist"};

TEST(KeypointCsv, NamedColumnsInAnyOrderAndCase) {
  const std::string path = writeTemp("k.csv",
                                     "frame,HEAD_z,pelvis_x,l_wrist_y,head_x,Pelvis_Y,l_wrist_x,pelvis_z,"
                                     "head_y,l_wrist_z,comment\n"
                                     "0,13,1,22,11,2,21,3,12,23,ignored\n"
                                     "1,113,101,122,111,102,121,103,112,123,\n");
  const KeypointSequence sequence = readKeypoints(path, options(3, kThree));
  ASSERT_EQ(sequence.frames, 2);
  EXPECT_TRUE(sequence.confidence.empty());
  EXPECT_EQ(sequence.point(0, 0), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(sequence.point(0, 1), Eigen::Vector3d(11, 12, 13));
  EXPECT_EQ(sequence.point(0, 2), Eigen::Vector3d(21, 22, 23));
  EXPECT_EQ(sequence.point(1, 2), Eigen::Vector3d(121, 122, 123));
}

TEST(KeypointCsv, HeaderPermutationGivesTheSameSequence) {
  const KeypointSequence ordered = readKeypoints(
      writeTemp("a.csv",
                "pelvis_x,pelvis_y,pelvis_z,head_x,head_y,head_z,l_wrist_x,l_wrist_y,l_wrist_z\n"
                "1,2,3,4,5,6,7,8,9\n"),
      options(3, kThree));
  const KeypointSequence permuted = readKeypoints(
      writeTemp("b.csv",
                "l_wrist_z,head_y,pelvis_x,l_wrist_x,pelvis_z,head_z,pelvis_y,head_x,l_wrist_y\n"
                "9,5,1,7,3,6,2,4,8\n"),
      options(3, kThree));
  EXPECT_EQ(ordered.xyz, (std::vector<double>{1, 2, 3, 4, 5, 6, 7, 8, 9}));
  EXPECT_EQ(permuted.xyz, ordered.xyz);
}

TEST(KeypointCsv, ConfidenceColumnsFillConfidence) {
  const std::string path = writeTemp("k.csv",
                                     "time,pelvis_x,pelvis_y,pelvis_z,pelvis_c,head_x,head_y,head_z,"
                                     "head_confidence,l_wrist_x,l_wrist_y,l_wrist_z\n"
                                     "0.0,1,2,3,0.9,4,5,6,0.5,7,8,9\n"
                                     "0.1,1,2,3,,4,5,6,0.0,7,8,9\n");
  const KeypointSequence sequence = readKeypoints(path, options(3, kThree));
  ASSERT_EQ(sequence.confidence.size(), 6u);
  EXPECT_EQ(sequence.confidence, (std::vector<double>{0.9, 0.5, 1.0, 0.0, 0.0, 1.0}));
  EXPECT_FALSE(sequence.present(1, 0)) << "an empty confidence cell marks the keypoint missing";
  EXPECT_TRUE(sequence.present(1, 1)) << "confidence 0 is a weight, not a missing keypoint";
  EXPECT_EQ(sequence.point(1, 2), Eigen::Vector3d(7, 8, 9));

  const std::string conf = writeTemp("k.csv",
                                     "pelvis_x,pelvis_y,pelvis_z,head_x,head_y,head_z,l_wrist_x,l_wrist_y,"
                                     "l_wrist_z,l_wrist_conf\n1,2,3,4,5,6,7,8,9,0.75\n");
  EXPECT_EQ(readKeypoints(conf, options(3, kThree)).confidence, (std::vector<double>{1, 1, 0.75}));
}

TEST(KeypointCsv, EmptyAndNanCellsAreMissing) {
  const std::string path =
      writeTemp("k.csv",
                "pelvis_x,pelvis_y,pelvis_z,head_x,head_y,head_z,l_wrist_x,l_wrist_y,l_wrist_z\n"
                "1,2,3,,,,7,nan,9\n"
                "1,2,NaN,4,5,6, 7 , 8 , 9 \n");
  const KeypointSequence sequence = readKeypoints(path, options(3, kThree));
  EXPECT_TRUE(sequence.present(0, 0));
  EXPECT_FALSE(sequence.present(0, 1));
  EXPECT_FALSE(sequence.present(0, 2));
  EXPECT_FALSE(sequence.present(1, 0));
  EXPECT_TRUE(sequence.present(1, 1));
  EXPECT_EQ(sequence.point(1, 2), Eigen::Vector3d(7, 8, 9));
}

TEST(KeypointCsv, MissingNamedColumnsAreListed) {
  const std::string path = writeTemp("k.csv",
                                     "pelvis_x,pelvis_y,pelvis_z,head_x,head_y,lwrist_x,lwrist_y,lwrist_z\n"
                                     "1,2,3,4,5,7,8,9\n");
  EXPECT_READ_ERROR(path, options(3, kThree),
                    path +
                        ":1: CSV header lacks columns for layout keypoints: head_z, l_wrist_x, l_wrist_y, "
                        "l_wrist_z (columns not in the layout: lwrist_x lwrist_y lwrist_z)");
}

TEST(KeypointCsv, DuplicateNamedColumnIsAnError) {
  const std::string path = writeTemp("k.csv",
                                     "pelvis_x,pelvis_y,pelvis_z,head_x,head_y,head_z,l_wrist_x,l_wrist_y,"
                                     "l_wrist_z,HEAD_X\n1,2,3,4,5,6,7,8,9,4\n");
  EXPECT_READ_ERROR(path, options(3, kThree), ":1: CSV header names head_x twice (columns 4 and 10)");
}

TEST(KeypointCsv, PositionalColumnsInLayoutOrder) {
  const std::string path = writeTemp("k.csv",
                                     "# exported by some tool\n"
                                     "frame,a,b,c,d,e,f,g,h,i\n"
                                     "0,1,2,3,4,5,6,7,8,9\n"
                                     "1,11,12,13,14,15,16,17,18,19\n");
  const KeypointSequence sequence = readKeypoints(path, options(3, kThree));
  ASSERT_EQ(sequence.frames, 2);
  EXPECT_EQ(sequence.point(0, 1), Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(sequence.point(1, 2), Eigen::Vector3d(17, 18, 19));
  // Without layout names a named-looking header is positional too.
  const KeypointSequence unnamed = readKeypoints(writeTemp("k.csv", "p_x,p_y,p_z\n1,2,3\n"), options(1));
  EXPECT_EQ(unnamed.point(0, 0), Eigen::Vector3d(1, 2, 3));
}

TEST(KeypointCsv, PositionalColumnCountMustBeThreeTimesKeypoints) {
  const std::string path = writeTemp("k.csv", "frame,a,b,c,d,e,f,g,h\n0,1,2,3,4,5,6,7,8\n");
  EXPECT_READ_ERROR(path, options(3, kThree),
                    path +
                        ":1: CSV header has 8 value columns; expected 9 (x, y, z for each of 3 keypoints in "
                        "layout order, or named columns such as Pelvis_x)");
}

TEST(KeypointCsv, RowErrorsNameTheLine) {
  const std::string header =
      "pelvis_x,pelvis_y,pelvis_z,head_x,head_y,head_z,l_wrist_x,l_wrist_y,l_wrist_z\n";
  const std::string short_row = writeTemp("k.csv", header + "1,2,3,4,5,6,7,8,9\n\n1,2,3,4,5,6,7,8\n");
  EXPECT_READ_ERROR(short_row, options(3, kThree),
                    short_row + ":4: expected 9 cells as in the header, found 8");
  const std::string garbage = writeTemp("k.csv", header + "1,2,3,4,5,6,7,1.2abc,9\n");
  EXPECT_READ_ERROR(garbage, options(3, kThree), garbage + ":2: expected a number, found '1.2abc'");
  const std::string negative = writeTemp("k.csv", "p_x,p_y,p_z,p_c\n1,2,3,-0.5\n");
  EXPECT_READ_ERROR(negative, options(1, {"p"}),
                    ":2: confidence -0.500000 of keypoint 0 in frame 0 is invalid");
}

TEST(KeypointCsv, HeaderOnlyOrEmptyIsAnError) {
  const std::string header_only = writeTemp("k.csv", "p_x,p_y,p_z\n");
  EXPECT_READ_ERROR(header_only, options(1, {"p"}), header_only + ": CSV has a header but no data rows");
  const std::string empty = writeTemp("k.csv", "\n# only a comment\n");
  EXPECT_READ_ERROR(empty, options(1, {"p"}), empty + ": no CSV header found");
}

// ---- format selection --------------------------------------------------------------------------

TEST(KeypointFormatSelection, ByExtensionUnlessGiven) {
  // Upper-case extensions count; unknown extensions are text.
  EXPECT_EQ(readKeypoints(writeTemp("k.CSV", "p_x,p_y,p_z\n1,2,3\n"), options(1, {"p"})).frames, 1);
  EXPECT_EQ(readKeypoints(writeTemp("k.dat", "1 2 3\n4 5 6\n"), options(1)).frames, 2);
  EXPECT_EQ(readKeypoints(writeTemp("k", "1 2 3\n"), options(1)).frames, 1);
  EXPECT_EQ(readKeypoints(writeTemp("k.NPY", npyBytes("(1, 1, 3)", {1, 2, 3}, false)), options(1)).frames, 1);

  // An explicit format wins over the extension: a .csv of text rows read as text.
  KeypointReadOptions as_text = options(1);
  as_text.format = KeypointFormat::Text;
  EXPECT_EQ(readKeypoints(writeTemp("k.csv", "1,2,3\n4,5,6\n"), as_text).frames, 2);
  KeypointReadOptions as_npy = options(1);
  as_npy.format = KeypointFormat::Npy;
  EXPECT_EQ(readKeypoints(writeTemp("k.bin", npyBytes("(1, 1, 3)", {1, 2, 3}, false)), as_npy).frames, 1);
  KeypointReadOptions as_csv = options(1, {"p"});
  as_csv.format = KeypointFormat::Csv;
  EXPECT_EQ(readKeypoints(writeTemp("k.txt", "p_z,p_y,p_x\n3,2,1\n"), as_csv).point(0, 0),
            Eigen::Vector3d(1, 2, 3));
}

TEST(KeypointFormatSelection, ReadsWhatWriteNpyWrote) {
  const std::string path = test::makeTempDir() + "/w.npy";
  writeNpy(path, {2, 1, 3}, {1, 2, 3, 4, 5, 6});
  const KeypointSequence sequence = readKeypoints(path, options(1));
  EXPECT_EQ(sequence.xyz, (std::vector<double>{1, 2, 3, 4, 5, 6}));
}

// ---- axes and units ----------------------------------------------------------------------------

KeypointSequence oneFrame(const std::vector<Eigen::Vector3d>& points) {
  KeypointSequence sequence;
  sequence.frames = 1;
  sequence.keypoints = static_cast<int>(points.size());
  for (const Eigen::Vector3d& p : points) sequence.xyz.insert(sequence.xyz.end(), p.data(), p.data() + 3);
  return sequence;
}

// The linear map toWorldFrame applies, recovered from the images of the basis vectors.
Eigen::Matrix3d worldMatrix(int axis, int sign) {
  KeypointSequence basis =
      oneFrame({Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()});
  toWorldFrame(basis, axis, sign, 1.0);
  Eigen::Matrix3d matrix;
  for (int k = 0; k < 3; ++k) matrix.col(k) = basis.point(0, k);
  return matrix;
}

TEST(WorldFrame, EveryUpAxisIsAProperRotationTakingUpToPlusZ) {
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign : {1, -1}) {
      SCOPED_TRACE("axis " + std::to_string(axis) + " sign " + std::to_string(sign));
      const Eigen::Matrix3d r = worldMatrix(axis, sign);
      EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
      EXPECT_TRUE((r.transpose() * r).isApprox(Eigen::Matrix3d::Identity()));
      const Eigen::Vector3d up = sign * Eigen::Vector3d::Unit(axis);
      EXPECT_TRUE((r * up).isApprox(Eigen::Vector3d::UnitZ())) << (r * up).transpose();
    }
  }
}

TEST(WorldFrame, DocumentedAxisMappings) {
  const Eigen::Vector3d p(1, 2, 3);
  auto mapped = [&](const std::string& up) {
    const UpAxis axis = parseUpAxis(up);
    KeypointSequence sequence = oneFrame({p});
    toWorldFrame(sequence, axis.axis, axis.sign, 1.0);
    return Eigen::Vector3d(sequence.point(0, 0));
  };
  EXPECT_EQ(mapped("z"), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(mapped("-y"), Eigen::Vector3d(1, 3, -2));
  EXPECT_EQ(mapped("y"), Eigen::Vector3d(3, 1, 2));
  EXPECT_EQ(mapped("x"), Eigen::Vector3d(2, 3, 1));
  EXPECT_EQ(mapped("-x"), Eigen::Vector3d(3, 2, -1));
  EXPECT_EQ(mapped("-z"), Eigen::Vector3d(1, -2, -3));
}

TEST(WorldFrame, ScalesUnitsAndKeepsNaN) {
  KeypointSequence sequence = oneFrame({Eigen::Vector3d(100, 200, 300), Eigen::Vector3d(std::nan(""), 1, 2)});
  toWorldFrame(sequence, 2, 1, parseUnits("cm"));
  EXPECT_TRUE(sequence.point(0, 0).isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_FALSE(sequence.present(0, 1));
  EXPECT_TRUE(std::isnan(sequence.point(0, 1).x()));
  EXPECT_DOUBLE_EQ(sequence.point(0, 1).y(), 0.01);

  KeypointSequence mm = oneFrame({Eigen::Vector3d(1000, -500, 250)});
  toWorldFrame(mm, 1, -1, parseUnits("mm"));
  EXPECT_TRUE(mm.point(0, 0).isApprox(Eigen::Vector3d(1, 0.25, 0.5)));
}

TEST(WorldFrame, RejectsUnresolvedUnitsAndBadAxes) {
  KeypointSequence sequence = oneFrame({Eigen::Vector3d(1, 2, 3)});
  sequence.source = "k.txt";
  try {
    toWorldFrame(sequence, 2, 1, 0.0);
    ADD_FAILURE() << "no exception";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("resolve 'auto' units first"), std::string::npos)
        << error.what();
  }
  EXPECT_THROW(toWorldFrame(sequence, 3, 1, 1.0), Error);
  EXPECT_THROW(toWorldFrame(sequence, 0, 0, 1.0), Error);
  EXPECT_THROW(toWorldFrame(sequence, 0, 1, -1.0), Error);
  EXPECT_EQ(sequence.point(0, 0), Eigen::Vector3d(1, 2, 3)) << "a rejected call leaves the data alone";
}

// ---- trc ---------------------------------------------------------------------------------------

// A layout's view for TRC tests: three right-leg keypoints matched through their OpenPose
// aliases, and an optional nose.
KeypointReadOptions trcOptions() {
  KeypointReadOptions result = options(4, {"hip_r", "knee_r", "ankle_r", "nose"});
  result.aliases = {{"RHip"}, {"RKnee"}, {"RAnkle"}, {"Nose"}};
  result.optional = {false, false, false, true};
  return result;
}

// The header of a TRC as OpenSim's documentation lays it out (the first rows of its
// subject01_walk1.trc example, "Marker (.trc) Files"): three header rows, the marker-name row
// with each name over its X column, the coordinate-label row, then a blank row.
std::string trcHeader(const std::string& frames, const std::string& markers, const std::string& units,
                      const std::vector<std::string>& names) {
  std::string text = "PathFileType\t4\t(X/Y/Z)\tsubject01_walk1.trc\n"
                     "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\t"
                     "OrigNumFrames\n"
                     "60.00\t60.00\t" + frames + "\t" + markers + "\t" + units + "\t60.00\t1\t" + frames + "\n"
                     "Frame#\tTime";
  for (const std::string& name : names) text += "\t" + name + "\t\t";
  text += "\n\t";
  for (size_t m = 1; m <= names.size(); ++m) {
    const std::string i = std::to_string(m);
    text += "\tX" + i + "\tY" + i + "\tZ" + i;
  }
  return text + "\n\n";
}

const std::vector<std::string> kTrcMarkers = {"RHip", "R.ASIS", "RKnee", "RANKLE"};

// Frame f (1-based), time (f - 1) / 60, marker m at (100 f + 10 m, 1, 2) in mm.
std::string trcRow(int frame, size_t markers) {
  std::string text = std::to_string(frame) + "\t" + std::to_string((frame - 1) / 60.0);
  for (size_t m = 0; m < markers; ++m) text += "\t" + std::to_string(100 * frame + 10 * m) + "\t1\t2";
  return text + "\n";
}

std::string documentedTrc() {
  return trcHeader("3", "4", "mm", kTrcMarkers) + trcRow(1, 4) + trcRow(2, 4) + trcRow(3, 4);
}

TEST(KeypointTrc, ReadsAFileLaidOutAsOpenSimDocumentsIt) {
  const std::string path = writeTemp("walk.trc", documentedTrc());
  const KeypointSequence sequence = readKeypoints(path, trcOptions());
  EXPECT_EQ(sequence.frames, 3);
  EXPECT_EQ(sequence.keypoints, 4);
  EXPECT_EQ(sequence.units, "mm");
  EXPECT_EQ(sequence.fps, 60);
  EXPECT_TRUE(sequence.fps_from_file);
  EXPECT_TRUE(sequence.confidence.empty());
  // Markers are matched by alias, whatever their case (RANKLE); R.ASIS is not in the layout.
  EXPECT_EQ(sequence.point(0, 0), Eigen::Vector3d(100, 1, 2));
  EXPECT_EQ(sequence.point(0, 1), Eigen::Vector3d(120, 1, 2));
  EXPECT_EQ(sequence.point(2, 2), Eigen::Vector3d(330, 1, 2));
  EXPECT_FALSE(sequence.present(0, 3)) << "the optional nose has no marker";
  EXPECT_EQ(metresPerUnit(sequence.units), 0.001);
}

TEST(KeypointTrc, ReadsPose2SimOutput) {
  // As Pose2Sim writes it: no blank row, the label row starting with two empty cells, names
  // padded with two tabs up to the row's end, metres, CRLF line ends from a Windows run.
  const std::string path = writeTemp("pose.trc",
                                     "PathFileType\t4\t(X/Y/Z)\tpose.trc\r\n"
                                     "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\t"
                                     "OrigDataStartFrame\tOrigNumFrames\r\n"
                                     "30\t30\t2\t3\tm\t30\t0\t2\r\n"
                                     "Frame#\tTime\tRHip\t\t\tRKnee\t\t\tRAnkle\t\t\r\n"
                                     "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\tX3\tY3\tZ3\r\n"
                                     "1\t0.033\t-0.08\t0.87\t0.07\t-0.09\t0.50\t0.05\t-0.08\t0.12\t0.06\r\n"
                                     "2\t0.067\t-0.08\t0.88\t0.07\t-0.09\t0.51\t0.05\t-0.08\t0.13\t0.06\r\n");
  const KeypointSequence sequence = readKeypoints(path, trcOptions());
  EXPECT_EQ(sequence.frames, 2);
  EXPECT_EQ(sequence.units, "m");
  EXPECT_EQ(sequence.fps, 30);
  EXPECT_TRUE(sequence.point(1, 2).isApprox(Eigen::Vector3d(-0.08, 0.13, 0.06)));
}

TEST(KeypointTrc, EmptyCellsAreMissingKeypoints) {
  // Frame 1 lacks RKnee's y; frame 2 lacks RAnkle, the last marker, whose empty cells end the
  // row; frame 3's row ends with one tab too many, which some writers add.
  const std::string path = writeTemp("gaps.trc", trcHeader("3", "3", "cm", {"RHip", "RKnee", "RAnkle"}) +
                                                     "1\t0\t1\t2\t3\t4\t\t6\t7\t8\t9\n"
                                                     "2\t0.1\t1\t2\t3\t4\t5\t6\t\t\t\n"
                                                     "3\t0.2\t1\t2\t3\t4\t5\t6\t7\t8\t9\t\n");
  const KeypointSequence sequence = readKeypoints(path, trcOptions());
  EXPECT_EQ(sequence.units, "cm");
  EXPECT_TRUE(sequence.present(0, 0));
  EXPECT_FALSE(sequence.present(0, 1));
  EXPECT_TRUE(sequence.present(0, 2));
  EXPECT_TRUE(sequence.present(1, 1));
  EXPECT_FALSE(sequence.present(1, 2));
  EXPECT_EQ(sequence.point(2, 2), Eigen::Vector3d(7, 8, 9));
}

TEST(KeypointTrc, AMarkerCountOtherThanNumMarkersIsAnError) {
  const std::string path = writeTemp("count.trc", trcHeader("1", "5", "mm", kTrcMarkers) + trcRow(1, 4));
  EXPECT_READ_ERROR(path, trcOptions(),
                    path + ":4: the marker row names 4 markers but the header says NumMarkers 5 (line 3)");
}

TEST(KeypointTrc, UnknownUnitsAreAnError) {
  const std::string path = writeTemp("units.trc", trcHeader("3", "4", "inches", kTrcMarkers) + trcRow(1, 4));
  EXPECT_READ_ERROR(path, trcOptions(), path + ":3: TRC units 'inches' are not supported; expected m, cm or mm");
}

TEST(KeypointTrc, ADataRowWithTheWrongNumberOfValuesNamesItsLine) {
  std::string short_row = trcRow(2, 4);
  short_row.erase(short_row.rfind('\t'));  // drop the last z
  const std::string path = writeTemp("row.trc", trcHeader("3", "4", "mm", kTrcMarkers) + trcRow(1, 4) +
                                                    short_row + "\n" + trcRow(3, 4));
  // Lines: 1-3 header, 4 names, 5 labels, 6 blank, 7 frame 1, 8 frame 2.
  EXPECT_READ_ERROR(path, trcOptions(),
                    path + ":8: expected 14 values (Frame#, Time, then X Y Z of 4 markers), found 13");
}

TEST(KeypointTrc, MissingRequiredMarkersAreListedWithTheNamesAccepted) {
  const std::string path =
      writeTemp("missing.trc", trcHeader("1", "2", "mm", {"RHip", "LHip"}) + "1\t0\t1\t2\t3\t4\t5\t6\n");
  EXPECT_READ_ERROR(path, trcOptions(),
                    path + ":4: TRC has no marker for layout keypoints: knee_r (RKnee), ankle_r (RAnkle); "
                           "its markers are: RHip, LHip");
}

// A layout's view with a pelvis that falls back to the mean of the hips.
KeypointReadOptions pelvisFallbackOptions() {
  KeypointReadOptions result = options(3, {"pelvis", "hip_r", "hip_l"});
  result.aliases = {{"MidHip"}, {"RHip"}, {"LHip"}};
  result.fallback = {{1, 2}, {}, {}};
  return result;
}

TEST(KeypointFallback, ATrcWithoutTheKeypointGetsTheMeanOfItsFallback) {
  const std::string path = writeTemp("hips.trc", trcHeader("2", "2", "m", {"RHip", "LHip"}) + trcRow(1, 2) +
                                                     "2\t0.0167\t1\t2\t3\tnan\t5\t6\n");
  const KeypointSequence sequence = readKeypoints(path, pelvisFallbackOptions());
  ASSERT_EQ(sequence.derived, std::vector<std::string>{"pelvis = mean(hip_r, hip_l)"});
  EXPECT_EQ(sequence.point(0, 0), Eigen::Vector3d(105, 1, 2));  // hips at (100, 1, 2) and (110, 1, 2)
  EXPECT_FALSE(sequence.present(1, 0)) << "missing where a hip is missing";
}

TEST(KeypointFallback, AFileWithTheKeypointKeepsItsOwnAndOneWithoutTheSourcesIsStillAnError) {
  const std::string own = writeTemp("mid.trc", trcHeader("1", "3", "m", {"MidHip", "RHip", "LHip"}) + trcRow(1, 3));
  const KeypointSequence sequence = readKeypoints(own, pelvisFallbackOptions());
  EXPECT_TRUE(sequence.derived.empty());
  EXPECT_EQ(sequence.point(0, 0), Eigen::Vector3d(100, 1, 2));
  const std::string one_hip = writeTemp("onehip.trc", trcHeader("1", "1", "m", {"RHip"}) + trcRow(1, 1));
  EXPECT_TRUE(contains(errorOf([&] { readKeypoints(one_hip, pelvisFallbackOptions()); }), "no marker for layout keypoints: pelvis"));
}

TEST(KeypointFallback, ACsvWithoutTheKeypointsColumnsGetsItsFallbackToo) {
  const std::string path = writeTemp("hips.csv", "frame,hip_r_x,hip_r_y,hip_r_z,hip_l_x,hip_l_y,hip_l_z\n0,1,2,3,3,4,5\n");
  const KeypointSequence sequence = readKeypoints(path, pelvisFallbackOptions());
  EXPECT_EQ(sequence.derived.size(), 1u);
  EXPECT_EQ(sequence.point(0, 0), Eigen::Vector3d(2, 3, 4));
}

TEST(KeypointNames, AreATrcsMarkersOrACsvsNamedColumnsAndMatchLayouts) {
  EXPECT_EQ(keypointNamesInFile(writeTemp("walk.trc", documentedTrc()), KeypointFormat::Auto), kTrcMarkers);
  EXPECT_EQ(keypointNamesInFile(writeTemp("n.csv", "frame,Nose_x,Nose_y,Nose_z,time\n"), KeypointFormat::Auto),
            std::vector<std::string>{"Nose"});
  EXPECT_TRUE(contains(errorOf([&] { keypointNamesInFile(writeTemp("k.txt", "1 2 3\n"), KeypointFormat::Auto); }),
                       "holds them by position"));
  Layout layout;
  layout.name = "test";
  layout.keypoints = {"pelvis", "hip_r", "hip_l", "nose"};
  layout.input_keypoints = 4;
  layout.aliases = {{"MidHip"}, {"RHip"}, {"LHip"}, {}};
  layout.optional = {false, false, false, true};
  layout.fallback = {{1, 2}, {}, {}, {}};
  const LayoutMatch match = matchLayout(layout, {"RHIP", "LHip", "RKnee"});
  EXPECT_EQ(match.present, 2);
  EXPECT_EQ(match.derived, 1);
  EXPECT_TRUE(match.missing.empty());
  EXPECT_EQ(matchLayout(layout, {"RHip"}).missing, std::vector<std::string>({"pelvis", "hip_l"}));
}

TEST(KeypointTrc, ARowCountOtherThanNumFramesIsAnError) {
  const std::string path = writeTemp("frames.trc", trcHeader("5", "4", "mm", kTrcMarkers) + trcRow(1, 4) + trcRow(2, 4));
  EXPECT_READ_ERROR(path, trcOptions(), path + ":3: the header says NumFrames 5 but the file has 2 data rows");
}

TEST(KeypointTrc, TwoMarkersForOneKeypointIsAnError) {
  const std::string path =
      writeTemp("twice.trc", trcHeader("1", "2", "mm", {"RHip", "hip_r"}) + "1\t0\t1\t2\t3\t4\t5\t6\n");
  EXPECT_READ_ERROR(path, trcOptions(), path + ":4: markers 'RHip' and 'hip_r' both name layout keypoint hip_r");
}

TEST(KeypointTrc, MalformedHeadersAreErrorsNamingTheirLine) {
  const std::string not_trc = writeTemp("not.trc", "Frame#\tTime\tRHip\n1\t0\t1\t2\t3\n");
  EXPECT_READ_ERROR(not_trc, trcOptions(), not_trc + ":1: expected a TRC header starting with PathFileType");
  std::string text = documentedTrc();
  text.replace(text.find("60.00\t60.00\t3\t4"), 16, "fast\t60.00\t3\t4");
  const std::string rate = writeTemp("rate.trc", text);
  EXPECT_READ_ERROR(rate, trcOptions(), rate + ":3: expected a number, found 'fast'");
  text = documentedTrc();
  text.replace(text.find("\t3\t4\tmm"), 7, "\t3\tfour\tmm");
  const std::string markers = writeTemp("markers.trc", text);
  EXPECT_READ_ERROR(markers, trcOptions(), markers + ":3: NumMarkers 'four' is not a whole number");
  text = documentedTrc();
  text.replace(text.find("Frame#"), 6, "Marker");
  const std::string names = writeTemp("names.trc", text);
  EXPECT_READ_ERROR(names, trcOptions(), names + ":4: expected the TRC marker row 'Frame# Time <marker names>'");
  const std::string header_only = writeTemp("empty.trc", trcHeader("0", "4", "mm", kTrcMarkers));
  EXPECT_READ_ERROR(header_only, trcOptions(), header_only + ": the TRC file has a header but no data rows");
}

TEST(KeypointTrc, TheFormatCanBeNamedForAnyExtensionAndUnitsMayBeAbsent) {
  std::string text = documentedTrc();
  text.replace(text.find("\tmm\t"), 4, "\t\t");
  const std::string path = writeTemp("markers.txt", text);
  KeypointReadOptions read = trcOptions();
  read.format = KeypointFormat::Trc;
  const KeypointSequence sequence = readKeypoints(path, read);
  EXPECT_EQ(sequence.frames, 3);
  EXPECT_EQ(sequence.units, "") << "no units given: the caller guesses";
}

TEST(KeypointTrc, FormatsWithoutUnitsOrFrameRateLeaveThemToTheCaller) {
  KeypointReadOptions read = options(1);
  read.fps = 25;
  const KeypointSequence sequence = readKeypoints(writeTemp("k.txt", rows(2)), read);
  EXPECT_EQ(sequence.units, "");
  EXPECT_EQ(sequence.fps, 25);
  EXPECT_FALSE(sequence.fps_from_file);
  EXPECT_EQ(sequence.first_frame, 0);
}

// ---- csv aliases and optional keypoints ----------------------------------------------------------

TEST(KeypointCsv, AliasesNameColumnsAndOptionalKeypointsMayHaveNone) {
  const std::string path = writeTemp("k.csv",
                                     "frame,RHip_x,RHip_y,RHip_z,knee_r_x,knee_r_y,knee_r_z,rankle_x,rankle_y,rankle_z\n"
                                     "0,1,2,3,4,5,6,7,8,9\n");
  const KeypointSequence sequence = readKeypoints(path, trcOptions());
  EXPECT_EQ(sequence.point(0, 0), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(sequence.point(0, 2), Eigen::Vector3d(7, 8, 9));
  EXPECT_FALSE(sequence.present(0, 3)) << "optional nose without columns";
}

TEST(KeypointCsv, AnOptionalKeypointWithSomeColumnsNeedsAllThree) {
  const std::string path = writeTemp("k.csv",
                                     "hip_r_x,hip_r_y,hip_r_z,knee_r_x,knee_r_y,knee_r_z,ankle_r_x,ankle_r_y,"
                                     "ankle_r_z,nose_x\n1,2,3,4,5,6,7,8,9,10\n");
  EXPECT_READ_ERROR(path, trcOptions(), ":1: CSV header lacks columns for layout keypoints: nose_y, nose_z");
}

TEST(KeypointReadOptionsTest, FromALayoutCoverOnlyTheKeypointsFilesHold) {
  const Layout layout = readLayout(test::repoPath("models/coco17.xml"));
  const KeypointReadOptions read = keypointReadOptions(layout);
  EXPECT_EQ(read.keypoints, 17);
  EXPECT_EQ(read.names, layout.inputNames());
  EXPECT_EQ(read.aliases.size(), 17u);
  EXPECT_EQ(read.optional.size(), 17u);
  EXPECT_EQ(read.format, KeypointFormat::Auto);

  // A COCO file of 2 frames reads as 17 keypoints; the virtual pelvis, thorax and head centre
  // are added after reading.
  std::vector<double> values(2 * 17 * 3, 1.0);
  const std::string path = writeTemp("coco.npy", npyBytes("(2, 17, 3)", values, false));
  KeypointSequence sequence = readKeypoints(path, read);
  EXPECT_EQ(sequence.keypoints, 17);
  addVirtualKeypoints(layout, sequence);
  EXPECT_EQ(sequence.keypoints, 20);
  EXPECT_EQ(sequence.point(1, layout.keypointIndex("pelvis")), Eigen::Vector3d(1, 1, 1));
}

TEST(KeypointReadOptionsTest, AliasOrOptionalListsOfTheWrongLengthAreErrors) {
  KeypointReadOptions read = trcOptions();
  read.aliases.pop_back();
  EXPECT_READ_ERROR(writeTemp("k.txt", rows(4)), read, "3 alias lists for 4 keypoints");
  read = trcOptions();
  read.optional = {true};
  EXPECT_READ_ERROR(writeTemp("k.txt", rows(4)), read, "1 optional flags for 4 keypoints");
}

// ---- dropLowConfidence ---------------------------------------------------------------------------

TEST(DropLowConfidence, MakesPresentKeypointsBelowTheThresholdMissing) {
  const std::string path = writeTemp("k.csv",
                                     "a_x,a_y,a_z,a_c,b_x,b_y,b_z,b_c\n"
                                     "1,2,3,0.9,4,5,6,0.2\n"
                                     "1,2,3,0.5,,,,0.1\n");
  KeypointSequence sequence = readKeypoints(path, options(2, {"a", "b"}));
  EXPECT_EQ(dropLowConfidence(sequence, 0.5), 1) << "only b in frame 0: 0.5 is not below 0.5, and b in "
                                                    "frame 1 was already missing";
  EXPECT_TRUE(sequence.present(0, 0));
  EXPECT_FALSE(sequence.present(0, 1));
  EXPECT_TRUE(sequence.present(1, 0));
  EXPECT_DOUBLE_EQ(sequence.confidence[1], 0.2) << "the confidence itself is kept";
  EXPECT_EQ(dropLowConfidence(sequence, 0.0), 0);
}

TEST(DropLowConfidence, ASequenceWithoutConfidencesIsLeftAlone) {
  KeypointSequence sequence = oneFrame({Eigen::Vector3d(1, 2, 3)});
  EXPECT_EQ(dropLowConfidence(sequence, 0.99), 0);
  EXPECT_TRUE(sequence.present(0, 0));
}

TEST(DropLowConfidence, ANegativeOrNonFiniteThresholdIsAnError) {
  KeypointSequence sequence = oneFrame({Eigen::Vector3d(1, 2, 3)});
  sequence.source = "k.npy";
  EXPECT_THROW(dropLowConfidence(sequence, -0.1), Error);
  EXPECT_THROW(dropLowConfidence(sequence, std::nan("")), Error);
  EXPECT_THROW(dropLowConfidence(sequence, INFINITY), Error);
}

// ---- selectFrames --------------------------------------------------------------------------------

// frames x 2 keypoints; keypoint k of frame f at (f, k, 0), confidence f / 10.
KeypointSequence numberedFrames(int frames) {
  KeypointSequence sequence;
  sequence.frames = frames;
  sequence.keypoints = 2;
  sequence.source = "FILE";
  for (int f = 0; f < frames; ++f) {
    for (int k = 0; k < 2; ++k) {
      sequence.xyz.insert(sequence.xyz.end(), {double(f), double(k), 0.0});
      sequence.confidence.push_back(f / 10.0);
    }
  }
  return sequence;
}

// The original frame numbers a spec keeps of a sequence of `frames`.
std::vector<int> kept(int frames, const std::string& spec) {
  KeypointSequence sequence = numberedFrames(frames);
  selectFrames(sequence, parseFrameRange(spec));
  std::vector<int> result;
  for (int f = 0; f < sequence.frames; ++f) {
    result.push_back(static_cast<int>(sequence.point(f, 0).x()));
    EXPECT_EQ(sequence.point(f, 1).y(), 1);
    EXPECT_DOUBLE_EQ(sequence.confidence[2 * f + 1], result.back() / 10.0);
  }
  EXPECT_EQ(sequence.xyz.size(), static_cast<size_t>(sequence.frames) * 2 * 3);
  EXPECT_EQ(sequence.confidence.size(), static_cast<size_t>(sequence.frames) * 2);
  if (!result.empty()) EXPECT_EQ(sequence.first_frame, result.front());
  return result;
}

TEST(SelectFrames, KeepsAHalfOpenZeroBasedRangeAsPythonSlicesDo) {
  EXPECT_EQ(kept(5, "1:3"), (std::vector<int>{1, 2}));
  EXPECT_EQ(kept(5, "0:5"), (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(kept(5, "3:"), (std::vector<int>{3, 4}));
  EXPECT_EQ(kept(5, ":2"), (std::vector<int>{0, 1}));
  EXPECT_EQ(kept(5, ":"), (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(kept(5, "-2:"), (std::vector<int>{3, 4}));
  EXPECT_EQ(kept(5, ":-1"), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(kept(5, "-3:-1"), (std::vector<int>{2, 3}));
  EXPECT_EQ(kept(5, " 1 : +4 "), (std::vector<int>{1, 2, 3}));
}

TEST(SelectFrames, SuccessiveSelectionsCountFromTheFileStart) {
  KeypointSequence sequence = numberedFrames(10);
  selectFrames(sequence, parseFrameRange("4:"));
  selectFrames(sequence, parseFrameRange("1:3"));
  EXPECT_EQ(sequence.frames, 2);
  EXPECT_EQ(sequence.first_frame, 5);
  EXPECT_EQ(sequence.point(0, 0).x(), 5);
}

std::string selectError(int frames, const std::string& spec) {
  KeypointSequence sequence = numberedFrames(frames);
  try {
    selectFrames(sequence, parseFrameRange(spec));
  } catch (const Error& error) {
    EXPECT_EQ(sequence.frames, frames) << "a rejected spec leaves the sequence alone";
    return error.what();
  }
  return "";
}

TEST(SelectFrames, ARangeReachingOutsideTheSequenceIsAnErrorNamingTheFile) {
  EXPECT_EQ(selectError(277, "300:400"),
            "frames 300:400 is outside the 277 frames of FILE (0-based, end excluded: 0:277 is all of them)");
  EXPECT_NE(selectError(277, "0:278").find("outside the 277 frames of FILE"), std::string::npos);
  EXPECT_NE(selectError(277, "-278:").find("outside"), std::string::npos);
  EXPECT_NE(selectError(277, "277:").find("outside"), std::string::npos);
  EXPECT_NE(selectError(277, ":-300").find("outside"), std::string::npos);
}

TEST(SelectFrames, ARangeSelectingNoFrameIsAnError) {
  EXPECT_EQ(selectError(10, "5:5"), "frames 5:5 selects no frame of FILE (frame 5 up to, not including, 5)");
  EXPECT_NE(selectError(10, "4:2").find("selects no frame"), std::string::npos);
  EXPECT_NE(selectError(10, "-1:-2").find("selects no frame"), std::string::npos);
}

TEST(SelectFrames, MalformedSpecsAreErrorsSayingWhatIsExpected) {
  for (const std::string spec : {"3", "a:b", "1:2:3", "1.5:3", "--1:", "1-:", "3 4:5", "1e2:"}) {
    const std::string message = selectError(10, spec);
    EXPECT_NE(message.find("is not a frame range; expected A:B (0-based, B excluded)"), std::string::npos)
        << "'" << spec << "': " << message;
  }
}

}  // namespace
}  // namespace kinefit::internal
