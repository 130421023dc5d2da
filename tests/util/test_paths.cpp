// Finding shipped data files from any working directory (src/paths.hpp).
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "util/paths.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {
namespace fs = std::filesystem;

// Changes the working directory for the lifetime of the object, then changes back.
class ScopedChdir {
 public:
  explicit ScopedChdir(const std::string& dir) : previous_(fs::current_path()) { fs::current_path(dir); }
  ~ScopedChdir() { fs::current_path(previous_); }
  ScopedChdir(const ScopedChdir&) = delete;
  ScopedChdir& operator=(const ScopedChdir&) = delete;

 private:
  fs::path previous_;
};

TEST(PathsTest, AnExistingRelativePathIsReturnedUnchanged) {
  const std::string dir = test::makeTempDir();
  std::ofstream(dir + "/local.txt") << "x";
  ScopedChdir in(dir);
  EXPECT_EQ(resolveDataPath("local.txt"), "local.txt");
  EXPECT_EQ(resolveDataPath("."), ".");
}

TEST(PathsTest, AShippedFileRelativeToTheRepositoryIsReturnedUnchangedFromThere) {
  ScopedChdir in(test::repoPath(""));
  EXPECT_EQ(resolveDataPath("mjcf/kinepose_imvip22.xml"), "mjcf/kinepose_imvip22.xml");
}

TEST(PathsTest, ALocalFileShadowsTheShippedOne) {
  const std::string dir = test::makeTempDir();
  fs::create_directories(dir + "/mjcf");
  std::ofstream(dir + "/mjcf/kinepose_imvip22.xml") << "<mujoco/>";
  ScopedChdir in(dir);
  EXPECT_EQ(resolveDataPath("mjcf/kinepose_imvip22.xml"), "mjcf/kinepose_imvip22.xml");
}

TEST(PathsTest, AShippedFileIsFoundFromAnotherWorkingDirectory) {
  const std::string dir = test::makeTempDir();
  std::string resolved;
  {
    ScopedChdir in(dir);
    ASSERT_FALSE(fs::exists("mjcf/kinepose_imvip22.xml"));
    resolved = resolveDataPath("mjcf/kinepose_imvip22.xml");
    EXPECT_NE(resolved, "mjcf/kinepose_imvip22.xml");
    EXPECT_TRUE(fs::is_regular_file(resolved)) << resolved;
    EXPECT_TRUE(fs::path(resolved).is_absolute()) << "must not depend on the working directory: " << resolved;
  }
  EXPECT_TRUE(fs::equivalent(resolved, test::repoPath("mjcf/kinepose_imvip22.xml"))) << resolved;
}

TEST(PathsTest, ModelsDirectoryHoldsTheShippedLayoutFromAnotherWorkingDirectory) {
  ScopedChdir in(test::makeTempDir());
  const std::string models = modelsDirectory();
  EXPECT_TRUE(fs::is_regular_file(fs::path(models) / "h36m17.xml")) << models;
}

TEST(PathsTest, AnUnknownPathIsReturnedUnchanged) {
  ScopedChdir in(test::makeTempDir());
  EXPECT_EQ(resolveDataPath("mjcf/no_such_model.xml"), "mjcf/no_such_model.xml");
  EXPECT_EQ(resolveDataPath("nothing_here"), "nothing_here");
  EXPECT_EQ(resolveDataPath("/no/such/absolute/path.xml"), "/no/such/absolute/path.xml");
}

}  // namespace
}  // namespace kinefit::internal
