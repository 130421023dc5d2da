#include "test_support.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <vector>

#include "model/layout.hpp"
#include "model/mujoco_errors.hpp"

namespace kinefit::internal::test {
namespace fs = std::filesystem;

namespace {
std::vector<std::string>& tempDirs() {
  static std::vector<std::string> dirs;
  return dirs;
}
}  // namespace

const char* const kEveryJointTypeMjcf = R"(<mujoco>
  <worldbody>
    <body name="root" pos="0.1 0.2 1">
      <freejoint/>
      <geom size="0.05"/>
      <site name="at_root" pos="0.03 -0.02 0.01"/>
      <body name="ball" pos="0 0 -0.3" quat="0.8 0.2 -0.1 0.3">
        <joint name="ball" type="ball" pos="0.02 0.01 0.05"/>
        <geom size="0.04"/>
        <body name="slide" pos="0.1 0 -0.2">
          <joint name="slide" type="slide" axis="0.3 0.4 0.5" pos="0.01 0.02 0.03" ref="0.1"/>
          <geom size="0.03"/>
          <body name="hinges" pos="0 0.1 -0.1" quat="0.9 0.1 0.3 0.2">
            <joint name="tilted" type="hinge" axis="0.2 -1 0.4" pos="0.03 0 0.02" ref="0.3"/>
            <joint name="offset" type="hinge" axis="1 0 0" pos="0 -0.04 0.01"/>
            <geom size="0.02"/>
            <body name="welded" pos="0.05 0.05 -0.1" euler="10 20 30">
              <geom size="0.01"/>
              <site name="at_tip" pos="0.01 0.02 -0.03"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>)";

mjModel* loadMjcfText(const std::string& xml) {
  const std::string path = makeTempDir() + "/model.xml";
  std::ofstream(path) << xml;
  char error[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  EXPECT_NE(m, nullptr) << error;
  return m;
}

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

std::map<std::string, std::vector<std::string>> readCsvColumns(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  auto split = [](const std::string& line) {
    std::vector<std::string> cells;
    size_t start = 0;
    while (true) {
      const size_t comma = line.find(',', start);
      cells.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      if (comma == std::string::npos) return cells;
      start = comma + 1;
    }
  };
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> names = split(line);
  std::map<std::string, std::vector<std::string>> columns;
  for (const std::string& name : names) columns[name];
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = split(line);
    EXPECT_EQ(cells.size(), names.size()) << path << ": " << line;
    for (size_t c = 0; c < names.size() && c < cells.size(); ++c) columns[names[c]].push_back(cells[c]);
  }
  return columns;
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

SyntheticMotion synthesize(const Model& model, int frames, uint64_t seed) {
  SyntheticOptions options;
  options.frames = frames;
  options.seed = seed;
  return synthesizeMotion(model, options);
}

void MujocoFixture::SetUp() { warnings_at_start_ = mujocoWarningCount(); }

void MujocoFixture::TearDown() {
  EXPECT_EQ(mujocoWarningCount(), warnings_at_start_)
      << "MuJoCo warned during the test: " << lastMujocoWarning();
}

}  // namespace kinefit::internal::test

int main(int argc, char** argv) {
  kinefit::internal::installMujocoErrorHandlers();
  ::testing::InitGoogleTest(&argc, argv);
  int result = RUN_ALL_TESTS();
  for (const std::string& dir : kinefit::internal::test::tempDirs()) {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  return result;
}
