#include "test_support.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <vector>

#include "layout.hpp"
#include "mujoco_errors.hpp"

namespace kinefit::test {
namespace fs = std::filesystem;

namespace {
std::vector<std::string>& tempDirs() {
  static std::vector<std::string> dirs;
  return dirs;
}
}  // namespace

std::string repoPath(const std::string& relative) {
  return (fs::path(KINEFIT_SOURCE_DIR) / relative).string();
}

std::string sharedPath(const std::string& relative) {
  fs::path path = fs::path(KINEFIT_SHARED_DIR) / relative;
  std::error_code ec;
  if (!fs::exists(path, ec)) return "";
  return fs::weakly_canonical(path).string();
}

std::string makeTempDir() {
  std::string pattern = (fs::temp_directory_path() / "kinefit_test_XXXXXX").string();
  std::vector<char> buffer(pattern.begin(), pattern.end());
  buffer.push_back('\0');
  if (!mkdtemp(buffer.data())) throw std::runtime_error("mkdtemp failed");
  tempDirs().emplace_back(buffer.data());
  return buffer.data();
}

int runCommand(const std::string& command, std::string* output) {
  std::string full = command + " 2>&1";
  FILE* pipe = popen(full.c_str(), "r");
  if (!pipe) return -1;
  char chunk[4096];
  std::string text;
  size_t n;
  while ((n = fread(chunk, 1, sizeof chunk, pipe)) > 0) text.append(chunk, n);
  int status = pclose(pipe);
  if (output) *output = text;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string cliPath() { return KINEFIT_CLI; }

std::shared_ptr<const Model> loadH36m17Model(const std::string& mjcf) {
  return loadModel(repoPath(mjcf), readLayout(repoPath("models/h36m17.xml")));
}

void MujocoFixture::SetUp() { warnings_at_start_ = mujocoWarningCount(); }

void MujocoFixture::TearDown() {
  EXPECT_EQ(mujocoWarningCount(), warnings_at_start_)
      << "MuJoCo warned during the test: " << lastMujocoWarning();
}

}  // namespace kinefit::test

int main(int argc, char** argv) {
  kinefit::installMujocoErrorHandlers();
  ::testing::InitGoogleTest(&argc, argv);
  int result = RUN_ALL_TESTS();
  for (const std::string& dir : kinefit::test::tempDirs()) {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  return result;
}
