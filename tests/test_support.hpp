// Shared test helpers: paths to the repository and ../shared, and a fixture that fails any test
// during which MuJoCo printed a warning.
#pragma once

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "eval/synthetic.hpp"
#include "kinefit/error.hpp"
#include "model/model.hpp"

namespace kinefit::internal::test {

// Absolute path of a file inside the repository (e.g. "mjcf/humanoid.xml").
std::string repoPath(const std::string& relative);

// Absolute path inside ../shared; empty if the shared folder is absent (a user's fresh clone).
std::string sharedPath(const std::string& relative);

// A fresh, empty temporary directory that is removed when the test binary exits.
std::string makeTempDir();

// Runs a shell command, returns its exit status and fills output with stdout+stderr.
int runCommand(const std::string& command, std::string* output);

// A CSV file with a header row (frames.csv, qpos.csv) as columns: name -> one cell per row.
std::map<std::string, std::vector<std::string>> readCsvColumns(const std::string& path);

// Path of the built kinefit executable.
std::string cliPath();

// The repository's MJCF model at mjcf (relative to the repository) with models/h36m17.xml, the
// layout most tests fit.
std::shared_ptr<const Model> loadH36m17Model(const std::string& mjcf);

// synthesizeMotion with this many frames and this seed, every other SyntheticOptions default.
SyntheticMotion synthesize(const Model& model, int frames, uint64_t seed = 1);

// An MJCF model with every joint type MuJoCo has: a free root, a ball and a slide (with ref)
// joint off their bodies' origins, and two hinges with ref, tilted and off the origin, below
// rotated bodies, down to a welded body with a site; sites at_root and at_tip.
extern const char* const kEveryJointTypeMjcf;

// MuJoCo's model of MJCF text (written to a temporary file); fails the test on a load error.
// The caller frees it with mj_deleteModel.
mjModel* loadMjcfText(const std::string& xml);

class MujocoFixture : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;

 private:
  int warnings_at_start_ = 0;
};

}  // namespace kinefit::internal::test

namespace kinefit {

// what() of the kinefit::Error that f throws, or "" when it throws none.
template <typename F>
std::string errorOf(F f) {
  try {
    f();
  } catch (const Error& error) {
    return error.what();
  }
  return "";
}

inline bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace kinefit

// Skips the current test when ../shared (or the named file in it) is not there.
#define KINEFIT_REQUIRE_SHARED(relative)                                        \
  do {                                                                          \
    if (::kinefit::internal::test::sharedPath(relative).empty())                          \
      GTEST_SKIP() << "../shared/" << (relative) << " is absent";               \
  } while (0)
