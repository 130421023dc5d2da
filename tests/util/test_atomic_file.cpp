// Writing files atomically (src/atomic_file.hpp).
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "util/atomic_file.hpp"
#include "kinefit/error.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {
namespace fs = std::filesystem;

std::string readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::vector<std::string> listDirectory(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename().string());
  return names;
}

TEST(AtomicFileTest, WritesTheBytes) {
  const std::string dir = test::makeTempDir();
  const std::string path = dir + "/out.bin";
  const std::string bytes = std::string("line one\nline two\n") + std::string(1, '\0') + "\xff tail";
  writeFileAtomically(path, bytes);
  EXPECT_EQ(readAll(path), bytes);
  EXPECT_EQ(listDirectory(dir), std::vector<std::string>{"out.bin"}) << "no temporary file left";
}

TEST(AtomicFileTest, WritesAnEmptyFile) {
  const std::string dir = test::makeTempDir();
  writeFileAtomically(dir + "/empty.txt", "");
  EXPECT_TRUE(fs::is_regular_file(dir + "/empty.txt"));
  EXPECT_EQ(fs::file_size(dir + "/empty.txt"), 0u);
}

TEST(AtomicFileTest, OverwritesAnExistingFileWithShorterContent) {
  const std::string dir = test::makeTempDir();
  const std::string path = dir + "/out.txt";
  writeFileAtomically(path, "a long first version of the file\n");
  writeFileAtomically(path, "short\n");
  EXPECT_EQ(readAll(path), "short\n");
  EXPECT_EQ(listDirectory(dir), std::vector<std::string>{"out.txt"});
}

TEST(AtomicFileTest, APathInAMissingDirectoryThrowsAndLeavesNoTemporaryFile) {
  const std::string dir = test::makeTempDir();
  const std::string path = dir + "/missing_dir/out.txt";
  EXPECT_THROW(writeFileAtomically(path, "data"), Error);
  const std::string message = errorOf([&] { writeFileAtomically(path, "data"); });
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_TRUE(listDirectory(dir).empty()) << "left behind: " << listDirectory(dir).front();
  EXPECT_FALSE(fs::exists(dir + "/missing_dir"));
}

TEST(AtomicFileTest, AFailedRenameLeavesNoTemporaryFileAndKeepsTheTarget) {
  // The target is a non-empty directory: the temporary file is written, the rename fails.
  const std::string dir = test::makeTempDir();
  const std::string path = dir + "/target";
  fs::create_directories(path + "/inside");
  EXPECT_THROW(writeFileAtomically(path, "data"), Error);
  EXPECT_EQ(listDirectory(dir), std::vector<std::string>{"target"});
  EXPECT_TRUE(fs::is_directory(path + "/inside"));
}

TEST(OutputFilesTest, CommitRenamesEveryFileIntoPlace) {
  const std::string dir = test::makeTempDir() + "/out/nested";
  {
    OutputFiles files(dir);
    files.write("a.txt", "first\n");
    std::ofstream(files.add("b.bin"), std::ios::binary) << "streamed";
    EXPECT_FALSE(fs::exists(dir + "/a.txt")) << "nothing is in place before commit";
    files.commit();
  }
  EXPECT_EQ(readAll(dir + "/a.txt"), "first\n");
  EXPECT_EQ(readAll(dir + "/b.bin"), "streamed");
  EXPECT_EQ(listDirectory(dir).size(), 2u) << "no temporary file left";
}

TEST(OutputFilesTest, AnUncommittedSetKeepsTheEarlierFilesAndLeavesNoTemporaryFile) {
  const std::string dir = test::makeTempDir();
  writeFileAtomically(dir + "/a.txt", "earlier a");
  writeFileAtomically(dir + "/b.txt", "earlier b");
  try {
    OutputFiles files(dir);
    files.write("a.txt", "new a");
    files.write("b.txt", "new b");
    throw Error("a failure before commit");
  } catch (const Error&) {
  }
  EXPECT_EQ(readAll(dir + "/a.txt"), "earlier a");
  EXPECT_EQ(readAll(dir + "/b.txt"), "earlier b");
  EXPECT_EQ(listDirectory(dir).size(), 2u);
}

TEST(OutputFilesTest, AFolderThatCannotBeMadeIsAnErrorNamingIt) {
  const std::string dir = test::makeTempDir();
  writeFileAtomically(dir + "/plain", "a file where the folder should be");
  const std::string message = errorOf([&] { OutputFiles files(dir + "/plain/out"); });
  EXPECT_TRUE(contains(message, dir + "/plain/out: cannot create the output folder")) << message;
}

TEST(OutputFilesTest, AWriteErrorNamesTheFileAndTheSystemsReason) {
  // /dev/full fails every write with ENOSPC, as a full disk does.
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const std::string message = errorOf([] { writeWholeFile("/dev/full", "bytes", "out/qpos.csv"); });
  EXPECT_EQ(message, "out/qpos.csv: write failed: no space left on the device (disk full)");
}

}  // namespace
}  // namespace kinefit::internal
