// Every fuzz target's seed corpus and every input a finding was made with (tests/fuzz/corpus/ and
// tests/fuzz/regressions/, one folder per target) run through the target's harness: each must
// be read or refused with a kinefit::Error, nothing else. The sanitized suite runs this too.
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

std::vector<std::string> targetNames() {
  std::vector<std::string> names;
  for (const fuzz::Target& target : fuzz::targets()) names.push_back(target.name);
  return names;
}

INSTANTIATE_TEST_SUITE_P(Targets, FuzzCorpusTest, ::testing::ValuesIn(targetNames()),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace kinefit::internal
