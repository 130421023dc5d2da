// The one qpos-trajectory reader (src/qpos_file.hpp): what fit_output writes reads back exactly,
// other tools' layouts are read, and every bad file is one clear line naming file, line or frame.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "kinefit/error.hpp"
#include "kinefit/outputs.hpp"
#include "util/atomic_file.hpp"
#include "util/npy.hpp"
#include "physics/physics_checks.hpp"
#include "io/qpos_file.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

class QposFileTest : public test::MujocoFixture {
 protected:
  void SetUp() override {
    test::MujocoFixture::SetUp();
    model_ = modelOf("mjcf/kinepose_imvip22.xml");
    // Full-precision values in [-1, 1]: a text round trip that loses a digit shows.
    qpos_ = QposTrajectory::Random(12, model_->mj->nq);
    dir_ = test::makeTempDir();
  }

  // The reader needs no keypoint layout (physics_checks.hpp builds a model without one).
  static std::shared_ptr<const Model> modelOf(const std::string& mjcf) {
    const std::string path = test::repoPath(mjcf);
    return modelWithoutLayout(loadMjcf(path), path);
  }

  size_t nq() const { return static_cast<size_t>(model_->mj->nq); }

  std::string write(const std::string& name, const std::string& text) const {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }

  std::string writeQposNpy(const std::string& name, const std::vector<size_t>& shape,
                           const std::vector<double>& data) const {
    const std::string path = dir_ + "/" + name;
    writeNpy(path, shape, data);
    return path;
  }

  // The message of reading path, which must be a kinefit::Error on one line that names the file.
  std::string errorReading(const std::string& path) const {
    const std::string error = errorOf([&] { readQposFile(path, *model_); });
    EXPECT_FALSE(error.empty()) << path << " was read without an error";
    EXPECT_TRUE(contains(error, path)) << error;
    EXPECT_FALSE(contains(error, "\n")) << error;
    return error;
  }

  // kinefit's qpos.csv of the first two frames, as header line and the rest.
  std::string goodCsv() const { return qposCsv(*model_, qpos_.topRows(2), 30); }
  std::string header() const { return goodCsv().substr(0, goodCsv().find('\n')); }
  std::string zeroRow(size_t values) const {
    std::string row;
    for (size_t i = 0; i < values; ++i) row += i ? ",0" : "0";
    return row + "\n";
  }

  std::shared_ptr<const Model> model_;
  QposTrajectory qpos_;  // 12 frames
  std::string dir_;
};

TEST_F(QposFileTest, QposCsvAndNpyAsFitOutputWritesThemReadBackExactlyWithTheTimeStep) {
  std::filesystem::create_directories(dir_ + "/out");
  writeFileAtomically(dir_ + "/out/qpos.csv", qposCsv(*model_, qpos_, 25));
  kinefit::writeQposNpy(dir_ + "/out/qpos.npy", qpos_);

  const QposFile csv = readQposFile(dir_ + "/out/qpos.csv", *model_);
  EXPECT_EQ(csv.qpos.rows(), qpos_.rows());
  EXPECT_EQ((csv.qpos - qpos_).norm(), 0.0);  // %.17g round-trips every double
  EXPECT_NEAR(csv.time_step, 1.0 / 25, 1e-7);         // time is written with 6 decimals

  const QposFile npy = readQposFile(dir_ + "/out/qpos.npy", *model_);
  EXPECT_EQ((npy.qpos - qpos_).norm(), 0.0);
  EXPECT_EQ(npy.time_step, 0.0);  // an .npy has no clock
}

TEST_F(QposFileTest, CsvColumnsAreMatchedByNameInAnyOrderWithoutFrameOrTime) {
  const std::vector<std::string> names = model_->qposNames();
  std::string text;
  for (int i = static_cast<int>(names.size()) - 1; i >= 0; --i) text += names[i] + (i ? "," : "\n");
  for (int i = static_cast<int>(names.size()) - 1; i >= 0; --i) text += std::to_string(i) + (i ? "," : "\n");
  const QposFile read = readQposFile(write("reversed.csv", text), *model_);
  ASSERT_EQ(read.qpos.rows(), 1);
  for (int i = 0; i < read.qpos.cols(); ++i) EXPECT_EQ(read.qpos(0, i), i);
  EXPECT_EQ(read.time_step, 0.0);
}

TEST_F(QposFileTest, AHeaderOfOtherNamesOrNoHeaderIsReadInQposOrder) {
  // Another tool's names: frame/time columns (any case) are skipped, the rest fill qpos in order.
  std::string named = "Frame,Time";
  for (size_t i = 0; i < nq(); ++i) named += ",q" + std::to_string(i);
  named += "\n";
  std::string headerless;
  for (int f = 0; f < 3; ++f) {
    std::string values;
    for (size_t i = 0; i < nq(); ++i) values += (i ? "," : "") + std::to_string(10 * f + static_cast<int>(i));
    named += std::to_string(f) + "," + std::to_string(0.5 * f) + "," + values + "\n";
    headerless += values + "\n";
  }
  for (const std::string& name : {"named.csv", "headerless.csv"}) {
    SCOPED_TRACE(name);
    const QposFile read = readQposFile(write(name, name == std::string("named.csv") ? named : headerless), *model_);
    ASSERT_EQ(read.qpos.rows(), 3);
    EXPECT_EQ(read.qpos(2, 0), 20.0);
    EXPECT_EQ(read.qpos(1, nq() - 1), 10.0 + nq() - 1);
    EXPECT_EQ(read.time_step, name == std::string("named.csv") ? 0.5 : 0.0);
  }
}

TEST_F(QposFileTest, PandasIndexByteOrderMarkAndWindowsLineEndsAreRead) {
  std::string text = "\xEF\xBB\xBFindex," + header() + "\r\n";
  const std::string good = goodCsv();
  std::string rows = good.substr(good.find('\n') + 1);
  for (size_t at = 0, row = 0; (at = rows.find('\n', at)) != std::string::npos; at += 2, ++row) rows.replace(at, 1, "\r\n");
  text += "0," + rows.substr(0, rows.find('\n') + 1) + "1," + rows.substr(rows.find('\n') + 1);
  const QposFile read = readQposFile(write("pandas.csv", text), *model_);
  ASSERT_EQ(read.qpos.rows(), 2);
  EXPECT_EQ((read.qpos - qpos_.topRows(2)).norm(), 0.0);
  EXPECT_NEAR(read.time_step, 1.0 / 30, 1e-6);  // two frames: one rounded time
}

TEST_F(QposFileTest, OneFrameHasNoTimeStep) {
  const QposFile read = readQposFile(write("one.csv", qposCsv(*model_, qpos_.topRows(1), 30)), *model_);
  EXPECT_EQ(read.qpos.rows(), 1);
  EXPECT_EQ(read.time_step, 0.0);
}

TEST_F(QposFileTest, EmptyOrHeaderOnlyCsvIsAnError) {
  EXPECT_TRUE(contains(errorReading(write("zero.csv", "")), "empty file, expected a header \"frame,time,<35"));
  EXPECT_TRUE(contains(errorReading(write("blank.csv", "\n  \n\r\n")), "empty file"));
  EXPECT_TRUE(contains(errorReading(write("header.csv", header() + "\n")), "header.csv: no data rows after the header"));
}

TEST_F(QposFileTest, RaggedRowsNameTheirLineAndTheCellCount) {
  EXPECT_TRUE(contains(errorReading(write("short.csv", header() + "\n0,0,1,2\n")), "short.csv:2: 4 cells, the header has 37"));
  const std::string good = goodCsv();
  EXPECT_TRUE(contains(errorReading(write("long.csv", good + "2,0.1," + zeroRow(nq() + 1))),
                       "long.csv:4: 38 cells, the header has 37"));
  EXPECT_TRUE(contains(errorReading(write("trailing.csv", good.substr(0, good.size() - 1) + ",\n")),
                       "trailing.csv:3: 38 cells, the header has 37"));
  EXPECT_TRUE(contains(errorReading(write("ragged.csv", zeroRow(nq()) + zeroRow(nq() - 1))),
                       "ragged.csv:2: 34 cells, the first row has 35"));
}

TEST_F(QposFileTest, NonNumericEmptyAndNonFiniteCellsNameLineAndColumn) {
  // The last cell of the second data row (line 3) is the last qpos column.
  const std::string good = goodCsv();
  const std::string stem = good.substr(0, good.substr(0, good.size() - 1).rfind(','));
  EXPECT_TRUE(contains(errorReading(write("word.csv", stem + ",oops\n")),
                       "word.csv:3: column 'ElbowR_z': 'oops' is not a number"));
  EXPECT_TRUE(contains(errorReading(write("hole.csv", stem + ",\n")), "hole.csv:3: column 'ElbowR_z': '' is not a number"));
  EXPECT_TRUE(contains(errorReading(write("nan.csv", stem + ",nan\n")), "nan.csv:3: column 'ElbowR_z' is not finite (nan)"));
  EXPECT_TRUE(contains(errorReading(write("inf.csv", stem + ",-inf\n")), "inf.csv:3: column 'ElbowR_z' is not finite"));
  // The clock must be a finite number too: a time step from garbage would mislead validate.
  EXPECT_TRUE(contains(errorReading(write("time.csv", header() + "\n0,NaN," + zeroRow(nq()))),
                       "time.csv:2: column 'time' is not finite"));
  EXPECT_TRUE(contains(errorReading(write("bare.csv", zeroRow(nq()) + "0,x" + zeroRow(nq() - 1).substr(1))),
                       "bare.csv:2: column 2: 'x' is not a number"));
}

TEST_F(QposFileTest, WrongValueCountByPositionNamesNqAndTheExpectedHeader) {
  std::string named = "frame,time";
  for (size_t i = 0; i + 1 < nq(); ++i) named += ",q" + std::to_string(i);
  const std::string error = errorReading(write("fewer.csv", named + "\n0,0," + zeroRow(nq() - 1)));
  EXPECT_TRUE(contains(error, "fewer.csv:1: has 34 qpos columns after 2 frame/time column(s), model kinepose_imvip22 "
                              "has nq 35")) << error;
  EXPECT_TRUE(contains(error, "the header names none of its qpos")) << error;
  EXPECT_TRUE(contains(error, "expected a header \"frame,time,<35 qpos names>\"")) << error;
  // kinefit's layout without its header: frame and time are then qpos values too.
  const std::string bare = errorReading(write("bare.csv", "0,0," + zeroRow(nq())));
  EXPECT_TRUE(contains(bare, "bare.csv:1: has 37 qpos columns, model kinepose_imvip22 has nq 35")) << bare;
  EXPECT_TRUE(contains(bare, "without a header every column is a qpos value")) << bare;
}

TEST_F(QposFileTest, HeaderWithExtraMissingOrRepeatedQposNamesIsAnError) {
  const std::string good = goodCsv();
  const std::string rows = good.substr(good.find('\n') + 1);
  std::string error = errorReading(write("extra.csv", header() + ",elbow_angle\n" + rows));
  EXPECT_TRUE(contains(error, "extra.csv:1: 1 column(s) are not qpos of model kinepose_imvip22 (nq 35): elbow_angle"))
      << error;
  std::string missing = good;
  missing.replace(missing.find(",KneeR_y"), 8, "");
  error = errorReading(write("missing.csv", missing));
  EXPECT_TRUE(contains(error, "missing.csv:1: missing 1 qpos column(s) of model kinepose_imvip22: KneeR_y")) << error;
  error = errorReading(write("twice.csv", header() + ",KneeR_y\n" + zeroRow(nq() + 3)));
  EXPECT_TRUE(contains(error, "twice.csv:1: column 'KneeR_y' appears twice")) << error;
  error = errorReading(write("clocks.csv", header() + ",Time\n" + zeroRow(nq() + 3)));
  EXPECT_TRUE(contains(error, "column 'Time' appears twice (columns 2 and 38)")) << error;
}

TEST_F(QposFileTest, AnotherModelsQposIsRejectedWithItsColumns) {
  const auto humanoid = modelOf("mjcf/humanoid.xml");
  const QposTrajectory q = QposTrajectory::Zero(3, humanoid->mj->nq);
  std::string error = errorReading(write("humanoid.csv", qposCsv(*humanoid, q, 30)));
  EXPECT_TRUE(contains(error, "not qpos of model kinepose_imvip22")) << error;
  EXPECT_TRUE(contains(error, "lumbar_flexion")) << error;
  EXPECT_TRUE(contains(error, "another model")) << error;

  const size_t humanoid_nq = static_cast<size_t>(humanoid->mj->nq);
  error = errorReading(writeQposNpy("humanoid.npy", {3, humanoid_nq}, std::vector<double>(3 * humanoid_nq, 0.0)));
  EXPECT_TRUE(contains(error, "shape (3 x " + std::to_string(humanoid_nq) + ") has " + std::to_string(humanoid_nq) +
                                  " columns, model kinepose_imvip22 has nq 35"))
      << error;
  EXPECT_TRUE(contains(error, "expected (frames x 35) or (35)")) << error;
}

TEST_F(QposFileTest, NpyReadsFramesOrASingleRow) {
  const std::vector<double> all(qpos_.data(), qpos_.data() + qpos_.size());
  EXPECT_EQ((readQposFile(writeQposNpy("q.npy", {12, nq()}, all), *model_).qpos - qpos_).norm(), 0.0);
  const QposFile row = readQposFile(writeQposNpy("row.npy", {nq()}, {all.begin(), all.begin() + nq()}), *model_);
  ASSERT_EQ(row.qpos.rows(), 1);
  EXPECT_EQ((row.qpos.row(0) - qpos_.row(0)).norm(), 0.0);
}

TEST_F(QposFileTest, NpyOfAnotherShapeOrWithNonFiniteValuesIsAnError) {
  EXPECT_TRUE(contains(errorReading(writeQposNpy("cube.npy", {2, nq(), 1}, std::vector<double>(2 * nq(), 0.0))),
                       "shape (2 x 35 x 1), model kinepose_imvip22 has nq 35; expected (frames x 35) or (35)"));
  EXPECT_TRUE(contains(errorReading(writeQposNpy("scalar.npy", {}, {1.0})), "shape ()"));
  EXPECT_TRUE(contains(errorReading(writeQposNpy("short.npy", {nq() - 1}, std::vector<double>(nq() - 1, 0.0))),
                       "shape (34) has 34 values, model kinepose_imvip22 has nq 35"));
  EXPECT_TRUE(contains(errorReading(writeQposNpy("none.npy", {0, nq()}, {})), "shape (0 x 35) has no frames"));
  std::vector<double> bad(2 * nq(), 0.0);
  bad[nq() + 3] = std::nan("");
  EXPECT_TRUE(contains(errorReading(writeQposNpy("nan.npy", {2, nq()}, bad)), "nan.npy: frame 1, root_qw is not finite"));
}

TEST_F(QposFileTest, NpyOfAnIntegerDtypeOrTruncatedIsAnError) {
  const std::string path = writeQposNpy("int.npy", {2, nq()}, std::vector<double>(2 * nq(), 0.0));
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string as_float = bytes;
  bytes.replace(bytes.find("'<f8'"), 5, "'<i8'");  // same size, so only the dtype is wrong
  write("int.npy", bytes);
  EXPECT_FALSE(errorReading(path).empty());
  EXPECT_TRUE(contains(errorReading(write("cut.npy", as_float.substr(0, as_float.size() - 8))), "truncated"));
  EXPECT_FALSE(errorReading(write("text.npy", "frame,time\n")).empty());
}

TEST_F(QposFileTest, MissingFilesFoldersAndOtherTypesAreErrors) {
  EXPECT_TRUE(contains(errorReading(dir_ + "/none.csv"), "none.csv: no such file (expected a qpos .csv or .npy)"));
  std::filesystem::create_directories(dir_ + "/folder.csv");
  EXPECT_TRUE(contains(errorReading(dir_ + "/folder.csv"), "is a folder"));
  EXPECT_TRUE(contains(errorReading(write("q.json", "{}")), "unknown qpos file type '.json'; expected .csv"));
  EXPECT_TRUE(contains(errorReading(write("qpos", goodCsv())), "unknown qpos file type ''"));
}

}  // namespace
}  // namespace kinefit::internal
