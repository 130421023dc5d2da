// Every fuzz target's seed corpus and every input a finding was made with (tests/fuzz/corpus/ and
// tests/fuzz/regressions/, one folder per target) run through the target's harness: each must
// be read or refused with a kinefit::Error, nothing else; and a process that ran a harness exits
// cleanly. The sanitized suite runs this too.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "fuzz/harnesses.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {
namespace fs = std::filesystem;

std::vector<std::string> filesIn(const fs::path& dir) {
  std::vector<std::string> files;
  if (!fs::is_directory(dir)) return files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.is_regular_file()) files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

void replay(const fuzz::Target& target, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  SCOPED_TRACE(path);
  EXPECT_NO_THROW(target.run(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()));
}

class FuzzCorpusTest : public test::MujocoFixture, public ::testing::WithParamInterface<std::string> {};

TEST_P(FuzzCorpusTest, SeedsAndRegressionsAreReadOrRefusedWithAnError) {
  const fuzz::Target* target = fuzz::findTarget(GetParam());
  ASSERT_NE(target, nullptr);
  const std::vector<std::string> seeds = filesIn(test::repoPath("tests/fuzz/corpus/" + target->name));
  EXPECT_FALSE(seeds.empty()) << "every target has a seed corpus";
  for (const std::string& path : seeds) replay(*target, path);
  for (const std::string& path : filesIn(test::repoPath("tests/fuzz/regressions/" + target->name))) replay(*target, path);
}

// fuzz.sh's first long run: every target's process failed at exit with a use after free, as the
// exit handler that removed the scratch folder read its path after the path was destroyed. A
// process that ran a harness must exit cleanly and leave no scratch folder.
TEST(FuzzHarness, AProcessThatRanATargetExitsCleanlyAndRemovesItsScratchFolder) {
  const fuzz::Target* target = fuzz::findTarget("qpos_csv");
  ASSERT_NE(target, nullptr);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const std::string bytes = "frame,time\n0,0\n";
    target->run(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
    std::exit(0);  // static destructors and exit handlers run, as at the end of a fuzzing run
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status;
  const fs::path base = fs::is_directory("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
  EXPECT_FALSE(fs::exists(base / ("kinefit_fuzz_" + std::to_string(child))));
}

std::vector<std::string> targetNames() {
  std::vector<std::string> names;
  for (const fuzz::Target& target : fuzz::targets()) names.push_back(target.name);
  return names;
}

INSTANTIATE_TEST_SUITE_P(Targets, FuzzCorpusTest, ::testing::ValuesIn(targetNames()),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace kinefit::internal
