// kinefit fit with several inputs: one folder per input, the same bytes for any --threads or
// shards, output in input order, a bad input costs only itself, bad arguments fail before any
// work, --resume fits only what is not complete, and a stop or a full disk leaves every file
// either complete or as it was.
#include <signal.h>
#include <spawn.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "fit_batch.hpp"
#include "kinefit/interrupt.hpp"
#include "kinefit/keypoints.hpp"
#include "model/layout.hpp"
#include "eval/synthetic.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {
using cli::FitCommand;
using cli::largestFirst;
using cli::runFitBatch;
namespace fs = std::filesystem;

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in) << path;
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

class FitBatchTest : public test::MujocoFixture {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(test::makeTempDir());
    const auto model = test::loadH36m17Model("mjcf/humanoid.xml");
    for (int i = 0; i < 3; ++i) {
      SyntheticOptions options;
      options.frames = 30 + 10 * i;  // unequal lengths: threads finish out of order
      options.seed = 11 + i;
      const std::string path = *dir_ + "/walk" + std::to_string(i) + ".csv";
      writeKeypoints(path, synthesizeMotion(*model, options).keypoints, model->layout.inputNames());
      inputs_.push_back(path);
    }
  }
  static void TearDownTestSuite() { delete dir_; }

  static FitCommand command(const std::string& algorithm, const std::string& out) {
    FitCommand c;
    c.model = test::repoPath("mjcf/humanoid.xml");
    c.algorithm = algorithm;
    c.out = out;
    c.checks = false;
    c.ground = "none";
    c.quiet = true;
    return c;
  }

  static std::string* dir_;
  static std::vector<std::string> inputs_;
};
std::string* FitBatchTest::dir_ = nullptr;
std::vector<std::string> FitBatchTest::inputs_;

TEST_F(FitBatchTest, TwoThreadsWriteTheSameQposBytesAsOne) {
  for (const std::string algorithm : {"sequence", "1b"}) {
    const std::string one = *dir_ + "/one_" + algorithm, two = *dir_ + "/two_" + algorithm;
    std::ostringstream out1, err1, out2, err2;
    EXPECT_EQ(runFitBatch(command(algorithm, one), inputs_, {1}, out1, err1), 0);
    EXPECT_EQ(runFitBatch(command(algorithm, two), inputs_, {2}, out2, err2), 0);
    for (int i = 0; i < 3; ++i) {
      const std::string stem = "walk" + std::to_string(i);
      const std::string a = readBytes(one + "/" + stem + "/qpos.npy"), b = readBytes(two + "/" + stem + "/qpos.npy");
      EXPECT_GT(a.size(), 30u * 28 * 8) << stem;
      EXPECT_TRUE(a == b) << algorithm << " " << stem << ": qpos differs between 1 and 2 threads";
    }
    // Printed in input order whichever thread finished first.
    const std::string text = out2.str();
    const size_t p0 = text.find("walk0.csv"), p1 = text.find("walk1.csv"), p2 = text.find("walk2.csv");
    ASSERT_NE(p2, std::string::npos) << text;
    EXPECT_LT(p0, p1);
    EXPECT_LT(p1, p2);
  }
}

TEST(FitBatchOrder, LargestFilesStartFirstTiesInInputOrder) {
  EXPECT_EQ(largestFirst({10, 300, 20, 300, 0}), (std::vector<int>{1, 3, 2, 0, 4}));
  EXPECT_TRUE(largestFirst({}).empty());
}

TEST_F(FitBatchTest, OneInputWritesIntoOutItself) {
  const std::string out_dir = *dir_ + "/single";
  std::ostringstream out, err;
  EXPECT_EQ(runFitBatch(command("frame", out_dir), {inputs_[0]}, {4}, out, err), 0);
  EXPECT_TRUE(fs::exists(out_dir + "/qpos.npy"));
  EXPECT_FALSE(fs::exists(out_dir + "/walk0"));
}

TEST_F(FitBatchTest, ABadInputFailsAloneAndIsNamed) {
  const std::string out_dir = *dir_ + "/partly";
  const std::string missing = *dir_ + "/absent.csv";
  std::ostringstream out, err;
  const std::string message =
      errorOf([&] { runFitBatch(command("frame", out_dir), {inputs_[0], missing, inputs_[1]}, {2}, out, err); });
  EXPECT_TRUE(contains(message, "1 of 3 inputs failed (first: " + missing + ")")) << message;
  EXPECT_TRUE(contains(err.str(), "kinefit: error: " + missing + ": ")) << err.str();
  EXPECT_TRUE(fs::exists(out_dir + "/walk0/qpos.npy"));
  EXPECT_TRUE(fs::exists(out_dir + "/walk1/qpos.npy"));
  EXPECT_FALSE(fs::exists(out_dir + "/absent"));
}

TEST_F(FitBatchTest, BadArgumentsFailBeforeAnyWork) {
  const std::string out_dir = *dir_ + "/never";
  std::ostringstream out, err;
  EXPECT_EQ(errorOf([&] { runFitBatch(command("frame", out_dir), inputs_, {0}, out, err); }),
            "fit: --threads must be at least 1, got 0");
  fs::create_directories(*dir_ + "/other");
  fs::copy_file(inputs_[0], *dir_ + "/other/walk0.csv");
  const std::string clash =
      errorOf([&] { runFitBatch(command("frame", out_dir), {inputs_[0], *dir_ + "/other/walk0.csv"}, {2}, out, err); });
  EXPECT_TRUE(contains(clash, "would both write " + out_dir + "/walk0")) << clash;
  EXPECT_EQ(errorOf([&] { runFitBatch(command("frame", out_dir), {}, {2}, out, err); }), "fit: no keypoint file given");
  EXPECT_FALSE(fs::exists(out_dir));
}

TEST_F(FitBatchTest, CommandLineThreadsZeroIsOneErrorLineAndExitTwo) {
  std::string output;
  const int status = test::runCommand(test::cliPath() + " fit '" + inputs_[0] + "' '" + inputs_[1] + "' --out '" +
                                          *dir_ + "/cli' --threads 0",
                                      &output);
  EXPECT_EQ(status, 2) << output;
  EXPECT_EQ(output, "kinefit: error: fit: --threads must be at least 1, got 0\n");
}

}  // namespace
}  // namespace kinefit::internal

namespace kinefit::internal {
namespace {
using cli::BatchOptions;
using cli::FitCommand;
using cli::runFitBatch;
namespace fs = std::filesystem;

// fit.json without what depends on the machine's speed (seconds, frames_per_second).
nlohmann::json withoutTimes(nlohmann::json json) {
  if (json.is_object()) {
    json.erase("seconds");
    json.erase("frames_per_second");
    for (auto& item : json.items()) item.value() = withoutTimes(item.value());
  } else if (json.is_array()) {
    for (auto& item : json) item = withoutTimes(item);
  }
  return json;
}

// Every file below dir whose name marks a temporary file (name.tmp-<pid>-<n>).
std::vector<std::string> temporaryFiles(const std::string& dir) {
  std::vector<std::string> found;
  if (!fs::exists(dir)) return found;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.path().filename().string().find(".tmp-") != std::string::npos) found.push_back(entry.path().string());
  }
  return found;
}

class ShardResumeTest : public test::MujocoFixture {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(test::makeTempDir());
    const auto model = test::loadH36m17Model("mjcf/humanoid.xml");
    std::ofstream list(*dir_ + "/list.txt");
    for (int i = 0; i < 4; ++i) {
      SyntheticOptions options;
      options.frames = 20 + 5 * i;
      options.seed = 21 + i;
      const std::string path = *dir_ + "/take" + std::to_string(i) + ".csv";
      writeKeypoints(path, synthesizeMotion(*model, options).keypoints, model->layout.inputNames());
      list << path << "\n";
    }
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string cli() { return test::cliPath() + " fit --model " + test::repoPath("mjcf/humanoid.xml") + " --algorithm frame --quiet"; }
  static std::string* dir_;
};
std::string* ShardResumeTest::dir_ = nullptr;

TEST_F(ShardResumeTest, ShardsTogetherWriteWhatOneRunWritesByteForByte) {
  std::string output;
  const std::string out = *dir_ + "/fits";
  ASSERT_EQ(test::runCommand(cli() + " --inputs " + *dir_ + "/list.txt --out " + out, &output), 0) << output;
  fs::rename(out, *dir_ + "/whole");
  // Shard 2/3 holds take2 alone: a list's shard writes into its input's folder all the same.
  for (int shard = 0; shard < 3; ++shard) {
    ASSERT_EQ(test::runCommand(cli() + " --inputs " + *dir_ + "/list.txt --out " + out + " --shard " +
                                   std::to_string(shard) + "/3",
                               &output),
              0)
        << output;
    if (shard == 2) EXPECT_TRUE(contains(output, "wrote " + out + "/take2/qpos.csv")) << output;
  }
  for (int i = 0; i < 4; ++i) {
    const std::string stem = "/take" + std::to_string(i);
    for (const char* file : {"/qpos.csv", "/qpos.npy"}) {
      EXPECT_TRUE(readBytes(out + stem + file) == readBytes(*dir_ + "/whole" + stem + file)) << stem << file;
    }
    const nlohmann::json sharded = nlohmann::json::parse(readBytes(out + stem + "/fit.json"));
    const nlohmann::json whole = nlohmann::json::parse(readBytes(*dir_ + "/whole" + stem + "/fit.json"));
    EXPECT_EQ(withoutTimes(sharded).dump(1), withoutTimes(whole).dump(1)) << stem;
  }
}

TEST_F(ShardResumeTest, ShardSlurmReadsTheJobArrayVariables) {
  std::string output;
  const std::string out = *dir_ + "/slurm";
  ASSERT_EQ(test::runCommand("SLURM_ARRAY_TASK_ID=3 SLURM_ARRAY_TASK_COUNT=4 SLURM_ARRAY_TASK_MIN=0 " + cli() +
                                 " --inputs " + *dir_ + "/list.txt --out " + out + " --shard slurm",
                             &output),
            0)
      << output;
  EXPECT_EQ(fs::exists(out + "/take3/qpos.npy"), true);
  EXPECT_EQ(fs::exists(out + "/take0"), false);
  EXPECT_EQ(test::runCommand(cli() + " --inputs " + *dir_ + "/list.txt --out " + out + " --shard slurm", &output), 2);
  EXPECT_TRUE(contains(output, "SLURM_ARRAY_TASK_ID is not set")) << output;
}

TEST_F(ShardResumeTest, ShardWithoutAListAndAListWithFilesAreErrors) {
  std::string output;
  EXPECT_EQ(test::runCommand(cli() + " " + *dir_ + "/take0.csv --out " + *dir_ + "/x --shard 0/2", &output), 2);
  EXPECT_EQ(output, "kinefit: error: fit: --shard needs --inputs LIST (the whole list, which every shard reads)\n");
  EXPECT_EQ(test::runCommand(cli() + " " + *dir_ + "/take0.csv --inputs " + *dir_ + "/list.txt --out " + *dir_ + "/x",
                             &output),
            2);
  EXPECT_EQ(output, "kinefit: error: fit: give keypoint files or --inputs LIST, not both\n");
  EXPECT_FALSE(fs::exists(*dir_ + "/x"));
}

TEST_F(ShardResumeTest, ResumeFitsOnlyWhatIsNotCompleteForTheseOptions) {
  FitCommand command;
  command.model = test::repoPath("mjcf/humanoid.xml");
  command.algorithm = "frame";
  command.checks = false;
  command.quiet = true;
  command.out = *dir_ + "/resume";
  const std::vector<std::string> all = {*dir_ + "/take0.csv", *dir_ + "/take1.csv", *dir_ + "/take2.csv"};
  std::ostringstream out, err;
  ASSERT_EQ(runFitBatch(command, {all[0], all[1]}, {2, true}, out, err), 0);
  const std::string before = readBytes(command.out + "/take0/fit.json");
  std::ostringstream out2, err2;
  ASSERT_EQ(runFitBatch(command, all, {2, true, true}, out2, err2), 0);
  EXPECT_TRUE(contains(err2.str(), "skipped " + all[0] + ": " + command.out + "/take0 is complete")) << err2.str();
  EXPECT_TRUE(contains(err2.str(), "skipped " + all[1])) << err2.str();
  EXPECT_FALSE(contains(err2.str(), "skipped " + all[2])) << err2.str();
  EXPECT_TRUE(fs::exists(command.out + "/take2/qpos.npy"));
  EXPECT_EQ(readBytes(command.out + "/take0/fit.json"), before) << "a skipped input's files are left alone";
  // Other options make every folder stale.
  command.scale = "1.05";
  std::ostringstream out3, err3;
  ASSERT_EQ(runFitBatch(command, all, {2, true, true}, out3, err3), 0);
  EXPECT_FALSE(contains(err3.str(), "skipped")) << err3.str();
  EXPECT_TRUE(fs::exists(command.out + "/take0/model_scaled.xml"));
}

TEST_F(ShardResumeTest, AStopBeforeABatchStartsNoFitAndSaysSo) {
  FitCommand command;
  command.model = test::repoPath("mjcf/humanoid.xml");
  command.quiet = true;
  command.out = *dir_ + "/stopped";
  std::ostringstream out, err;
  requestStop(SIGTERM);
  try {
    runFitBatch(command, {*dir_ + "/take0.csv", *dir_ + "/take1.csv"}, {2, true}, out, err);
    ADD_FAILURE() << "no Interrupted thrown";
  } catch (const Interrupted& e) {
    EXPECT_EQ(e.signal(), SIGTERM);
    EXPECT_EQ(std::string(e.what()), "finished 0 of 2 inputs; not started: " + *dir_ + "/take0.csv, " + *dir_ +
                                         "/take1.csv (--resume fits only these)");
  }
  clearStopRequest();
  EXPECT_FALSE(fs::exists(command.out));
}

// kinefit run in a child process, its stdout and stderr into files, so that a test can signal it.
class Child {
 public:
  Child(const std::string& arguments, const std::string& log) : log_(log) {
    const std::string command = "exec " + test::cliPath() + " " + arguments + " > '" + log + ".out' 2> '" + log + ".err'";
    const char* argv[] = {"/bin/sh", "-c", command.c_str(), nullptr};
    EXPECT_EQ(posix_spawn(&pid_, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ), 0);
  }
  ~Child() {
    if (pid_ > 0 && !waited_) {
      kill(pid_, SIGKILL);
      wait();
    }
  }
  // True once the process catches SIGINT and SIGTERM (its SigCgt mask in /proc): from then on a
  // signal asks it to stop rather than killing it.
  bool catchesStopSignals() const {
    std::ifstream status("/proc/" + std::to_string(pid_) + "/status");
    for (std::string line; std::getline(status, line);) {
      if (line.rfind("SigCgt:", 0) != 0) continue;
      const unsigned long long mask = std::stoull(line.substr(7), nullptr, 16);
      return (mask >> (SIGINT - 1) & 1) && (mask >> (SIGTERM - 1) & 1);
    }
    return false;
  }
  void signal(int number) const { kill(pid_, number); }
  int pid() const { return pid_; }
  int wait() {
    int status = 0;
    waitpid(pid_, &status, 0);
    waited_ = true;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  std::string err() const { return readBytes(log_ + ".err"); }
  std::string out() const { return readBytes(log_ + ".out"); }

 private:
  std::string log_;
  pid_t pid_ = -1;
  bool waited_ = false;
};

// Polls until done() or 120 s have passed; returns done().
template <typename Done>
bool waitFor(Done done) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!done() && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return done();
}

// No temporary file of process pid in the system's temporary folder (the scaled model's).
bool noTemporaryFilesOf(int pid) {
  for (const auto& entry : fs::directory_iterator(fs::temp_directory_path())) {
    if (entry.path().filename().string().find("_" + std::to_string(pid) + "_") != std::string::npos) return false;
  }
  return true;
}

class StopTest : public test::MujocoFixture {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(test::makeTempDir());
    const auto model = test::loadH36m17Model("mjcf/humanoid.xml");
    // A long take, one a quarter as long and a short one: with two threads the longest starts on
    // one, and the other fits the quarter and then the short one while the longest runs on.
    for (const auto& [name, frames] : {std::make_pair("long1", 1000), std::make_pair("long2", 4000), std::make_pair("short", 40)}) {
      writeKeypoints(*dir_ + "/" + name + ".csv", test::synthesize(*model, frames, frames + name[4]).keypoints, model->layout.inputNames());
    }
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string* dir_;
};
std::string* StopTest::dir_ = nullptr;

TEST_F(StopTest, SigintDuringABatchKeepsWhatFinishedRemovesTemporariesAndResumeFitsTheRest) {
  const std::string out = *dir_ + "/batch";
  const std::string inputs = *dir_ + "/long1.csv " + *dir_ + "/long2.csv " + *dir_ + "/short.csv";
  // --scale makes each fit write a temporary model file too, which the stop must remove.
  const std::string options = " --model " + test::repoPath("mjcf/humanoid.xml") + " --scale 1.02 --threads 2 --quiet";
  Child child("fit " + inputs + " --out " + out + options, *dir_ + "/batch");
  ASSERT_TRUE(waitFor([&] { return fs::exists(out + "/short/fit.json"); })) << child.err();
  child.signal(SIGINT);
  EXPECT_EQ(child.wait(), 130);
  std::cout << "[ stop test ] " << child.err();
  EXPECT_EQ(child.err(), "kinefit: interrupted by SIGINT: finished 2 of 3 inputs; written to " + out + ": " + *dir_ +
                             "/long1.csv, " + *dir_ + "/short.csv; stopped, nothing written: " + *dir_ +
                             "/long2.csv (--resume fits only these)\n");
  EXPECT_TRUE(contains(child.out(), "wrote " + out + "/short/qpos.csv")) << child.out();
  EXPECT_TRUE(temporaryFiles(out).empty()) << temporaryFiles(out).front();
  EXPECT_FALSE(fs::exists(out + "/long2")) << "a stopped fit writes nothing";
  EXPECT_TRUE(noTemporaryFilesOf(child.pid())) << "the scaled model's temporary file is removed";
  const std::string short_json = readBytes(out + "/short/fit.json");

  Child resumed("fit " + inputs + " --out " + out + options + " --resume", *dir_ + "/resumed");
  EXPECT_EQ(resumed.wait(), 0) << resumed.err();
  std::cout << "[ resume test ] " << resumed.err();
  EXPECT_EQ(resumed.err(), "skipped " + *dir_ + "/long1.csv: " + out + "/long1 is complete for this input and these options (--resume)\n"
                          "skipped " + *dir_ + "/short.csv: " + out + "/short is complete for this input and these options (--resume)\n");
  EXPECT_EQ(readBytes(out + "/short/fit.json"), short_json);
  // The resumed batch writes what an uninterrupted one writes.
  Child whole("fit " + inputs + " --out " + *dir_ + "/whole" + options, *dir_ + "/whole");
  EXPECT_EQ(whole.wait(), 0) << whole.err();
  for (const char* name : {"/long1", "/long2", "/short"}) {
    EXPECT_TRUE(readBytes(out + name + "/qpos.npy") == readBytes(*dir_ + "/whole" + name + "/qpos.npy")) << name;
  }
}

TEST_F(StopTest, SigtermDuringOneFitWritesNothingAndExits143) {
  const std::string out = *dir_ + "/single";
  Child child("fit " + *dir_ + "/long2.csv --out " + out + " --model " + test::repoPath("mjcf/humanoid.xml") +
                  " --scale auto",
              *dir_ + "/single");
  ASSERT_TRUE(waitFor([&] { return child.catchesStopSignals(); }));
  child.signal(SIGTERM);
  EXPECT_EQ(child.wait(), 143);
  std::cout << "[ stop test ] " << child.err();
  EXPECT_TRUE(contains(child.err(), "kinefit: interrupted by SIGTERM: stopped during the fit of " + *dir_ +
                                        "/long2.csv; nothing was written to " + out + "\n"))
      << child.err();
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(noTemporaryFilesOf(child.pid()));
}

// A tmpfs of a few kilobytes as a full disk; unmounted when the test ends.
class SmallDisk {
 public:
  explicit SmallDisk(const std::string& dir) : dir_(dir) {
    fs::create_directories(dir);
    mounted_ = mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=256k") == 0;
  }
  ~SmallDisk() {
    if (mounted_) umount(dir_.c_str());
  }
  bool mounted() const { return mounted_; }

 private:
  std::string dir_;
  bool mounted_ = false;
};

TEST_F(StopTest, AFullDiskIsOneClearErrorAndTheEarlierOutputsStayIntact) {
  const SmallDisk disk(*dir_ + "/disk");
  if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
  const std::string out = *dir_ + "/disk/fit";
  const std::string base = "fit " + *dir_ + "/short.csv --out " + out + " --model " + test::repoPath("mjcf/humanoid.xml") + " --quiet";
  Child first(base, *dir_ + "/disk_first");
  ASSERT_EQ(first.wait(), 0) << first.err();
  std::map<std::string, std::string> before;
  for (const auto& entry : fs::directory_iterator(out)) before[entry.path().string()] = readBytes(entry.path());
  // The long take's files do not fit in what is left.
  Child second("fit " + *dir_ + "/long1.csv --out " + out + " --model " + test::repoPath("mjcf/humanoid.xml") + " --quiet",
               *dir_ + "/disk_second");
  EXPECT_EQ(second.wait(), 2);
  const std::string message = second.err();
  std::cout << "[ full disk ] " << message;
  EXPECT_TRUE(contains(message, "kinefit: error: " + out + "/")) << message;
  EXPECT_TRUE(contains(message, ": write failed: no space left on the device (disk full)\n")) << message;
  EXPECT_EQ(std::count(message.begin(), message.end(), '\n'), 1) << message;
  std::map<std::string, std::string> after;
  for (const auto& entry : fs::directory_iterator(out)) after[entry.path().string()] = readBytes(entry.path());
  EXPECT_TRUE(after == before) << "the earlier fit's files are as they were, and no temporary file is left";
}

TEST_F(StopTest, AnUnwritableFolderIsOneClearError) {
  std::ofstream(*dir_ + "/blocker") << "a file where the output folder would go";
  std::string output;
  EXPECT_EQ(test::runCommand(test::cliPath() + " fit " + *dir_ + "/short.csv --out " + *dir_ + "/blocker/fit --model " +
                                 test::repoPath("mjcf/humanoid.xml") + " --quiet",
                             &output),
            2);
  EXPECT_TRUE(contains(output, "kinefit: error: " + *dir_ + "/blocker/fit: cannot create the output folder")) << output;
}

}  // namespace
}  // namespace kinefit::internal
