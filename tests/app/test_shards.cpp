// Splitting an input list between the tasks of a cluster job (app/shards.hpp).
#include <fstream>
#include <map>
#include <set>

#include "shards.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {
using cli::parseShard;
using cli::readInputList;
using cli::Shard;
using cli::shardInputs;

TEST(InputListTest, OnePathPerLineWithoutCommentsAndBlankLines) {
  const std::string path = test::makeTempDir() + "/list.txt";
  std::ofstream(path) << "# the takes of session 3\n a.csv \n\nsub dir/b.npy\r\n#c.csv\nc.trc";
  EXPECT_EQ(readInputList(path), (std::vector<std::string>{"a.csv", "sub dir/b.npy", "c.trc"}));
}

TEST(InputListTest, AMissingOrEmptyListIsAnError) {
  const std::string dir = test::makeTempDir();
  EXPECT_EQ(errorOf([&] { readInputList(dir + "/absent.txt"); }),
            "fit: --inputs " + dir + "/absent.txt: cannot read the input list");
  std::ofstream(dir + "/empty.txt") << "# nothing\n\n";
  EXPECT_EQ(errorOf([&] { readInputList(dir + "/empty.txt"); }),
            "fit: --inputs " + dir + "/empty.txt: the list names no keypoint file");
}

TEST(ShardTest, EveryInputIsInExactlyOneShardAndSharesDifferByAtMostOne) {
  std::vector<std::string> inputs;
  for (int i = 0; i < 23; ++i) inputs.push_back("take" + std::to_string(i) + ".csv");
  for (int count = 1; count <= 9; ++count) {
    std::map<std::string, int> seen;
    size_t smallest = inputs.size(), largest = 0;
    for (int index = 0; index < count; ++index) {
      const std::vector<std::string> share = shardInputs(inputs, {index, count});
      smallest = std::min(smallest, share.size());
      largest = std::max(largest, share.size());
      for (const std::string& input : share) ++seen[input];
    }
    EXPECT_EQ(seen.size(), inputs.size()) << count << " shards";
    for (const auto& [input, times] : seen) EXPECT_EQ(times, 1) << input << " in " << count << " shards";
    EXPECT_LE(largest - smallest, 1u) << count << " shards";
  }
}

TEST(ShardTest, TheShareDependsOnlyOnTheListAndTheCount) {
  const std::vector<std::string> inputs = {"a", "b", "c", "d", "e"};
  EXPECT_EQ(shardInputs(inputs, {1, 2}), (std::vector<std::string>{"b", "d"}));
  EXPECT_EQ(shardInputs(inputs, {0, 2}), (std::vector<std::string>{"a", "c", "e"}));
  EXPECT_TRUE(shardInputs(inputs, {6, 7}).empty());
}

TEST(ShardTest, ParsesIndexSlashCount) {
  const Shard shard = parseShard("2/5");
  EXPECT_EQ(shard.index, 2);
  EXPECT_EQ(shard.count, 5);
  for (const char* bad : {"5/5", "-1/3", "1/0", "1", "a/b", "1/2/3", "1/ 2", ""}) {
    EXPECT_EQ(errorOf([&] { parseShard(bad); }),
              std::string("fit: --shard '") + bad + "' is not I/N with 0 <= I < N (e.g. 0/4 ... 3/4) or slurm")
        << bad;
  }
}

// getenv over a fixed table, as a job array's task sees its environment.
std::function<const char*(const char*)> environment(std::map<std::string, std::string> values) {
  return [values = std::move(values)](const char* name) -> const char* {
    const auto it = values.find(name);
    return it == values.end() ? nullptr : it->second.c_str();
  };
}

TEST(ShardTest, SlurmTakesTheTasksPlaceInItsJobArray) {
  Shard shard = parseShard("slurm", environment({{"SLURM_ARRAY_TASK_ID", "3"}, {"SLURM_ARRAY_TASK_COUNT", "4"}}));
  EXPECT_EQ(shard.index, 3);
  EXPECT_EQ(shard.count, 4);
  // sbatch --array=1-4: ids 1..4.
  shard = parseShard("slurm", environment({{"SLURM_ARRAY_TASK_ID", "1"},
                                           {"SLURM_ARRAY_TASK_COUNT", "4"},
                                           {"SLURM_ARRAY_TASK_MIN", "1"}}));
  EXPECT_EQ(shard.index, 0);
  // sbatch --array=0-6:2: ids 0, 2, 4, 6.
  shard = parseShard("slurm", environment({{"SLURM_ARRAY_TASK_ID", "4"},
                                           {"SLURM_ARRAY_TASK_COUNT", "4"},
                                           {"SLURM_ARRAY_TASK_MIN", "0"},
                                           {"SLURM_ARRAY_TASK_STEP", "2"}}));
  EXPECT_EQ(shard.index, 2);
  EXPECT_EQ(shard.count, 4);
}

TEST(ShardTest, SlurmOutsideAJobArrayIsAnErrorSayingWhatToDo) {
  const std::string message = errorOf([] { parseShard("slurm", environment({})); });
  EXPECT_TRUE(contains(message, "SLURM_ARRAY_TASK_ID is not set")) << message;
  EXPECT_TRUE(contains(message, "sbatch --array")) << message;
  EXPECT_TRUE(contains(errorOf([] {
                         parseShard("slurm", environment({{"SLURM_ARRAY_TASK_ID", "4"}, {"SLURM_ARRAY_TASK_COUNT", "4"}}));
                       }),
                       "task 4 is not one of the 4 tasks"));
  EXPECT_TRUE(contains(errorOf([] {
                         parseShard("slurm", environment({{"SLURM_ARRAY_TASK_ID", "x"}, {"SLURM_ARRAY_TASK_COUNT", "4"}}));
                       }),
                       "SLURM_ARRAY_TASK_ID='x' is not a whole number"));
}

}  // namespace
}  // namespace kinefit::internal
