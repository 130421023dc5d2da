// Splitting a list of inputs between the tasks of a cluster job (`kinefit fit --inputs LIST
// --shard I/N`): the list file, the shard spec (or Slurm's job-array variables) and the share.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace kinefit::cli {

// The keypoint files of an input list: one path per line, as it would be typed on the command
// line (relative paths from the current folder); blank lines and lines starting with '#' are
// skipped, spaces around a path are trimmed. Throws kinefit::Error for a missing or unreadable
// file and for a list without any input.
std::vector<std::string> readInputList(const std::string& path);

// Shard index of count shards, 0 <= index < count.
struct Shard {
  int index = 0;
  int count = 1;
};

// "I/N" (0-based I < N), or "slurm": the task's place in its job array from
// SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT (with SLURM_ARRAY_TASK_MIN and
// SLURM_ARRAY_TASK_STEP when set, so --array=1-8 or 0-14:2 work too), read through getenv.
// Throws kinefit::Error naming what it expected.
Shard parseShard(const std::string& text,
                 const std::function<const char*(const char*)>& getenv = [](const char* name) { return std::getenv(name); });

// The inputs of one shard: the k-th input of the list (0-based) belongs to shard k mod count,
// so every input is in exactly one shard, shards differ by at most one input, and the share
// depends only on the list and the count.
std::vector<std::string> shardInputs(const std::vector<std::string>& inputs, const Shard& shard);

}  // namespace kinefit::cli
