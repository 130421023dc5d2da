#include "shards.hpp"

#include <cctype>
#include <cstdlib>
#include <fstream>

#include "kinefit/error.hpp"

namespace kinefit::cli {
namespace {

std::string trimmed(const std::string& text) {
  const char* space = " \t\r\n";
  const size_t first = text.find_first_not_of(space);
  if (first == std::string::npos) return "";
  return text.substr(first, text.find_last_not_of(space) - first + 1);
}

// A whole decimal integer of at most 9 digits (an optional leading minus), or false.
bool parseInteger(const std::string& text, long* value) {
  if (text.empty() || text.size() > 10) return false;
  char* end = nullptr;
  *value = std::strtol(text.c_str(), &end, 10);
  return *end == '\0' && (std::isdigit(static_cast<unsigned char>(text[0])) || text[0] == '-');
}

long slurmVariable(const std::function<const char*(const char*)>& getenv, const char* name, long fallback,
                   bool required) {
  const char* value = getenv(name);
  if (!value || !*value) {
    if (required) {
      throw Error(std::string("fit: --shard slurm: ") + name +
                  " is not set; run it as a task of a Slurm job array (sbatch --array=0-N) or give --shard I/N");
    }
    return fallback;
  }
  long number = 0;
  if (!parseInteger(value, &number)) throw Error(std::string("fit: --shard slurm: ") + name + "='" + value + "' is not a whole number");
  return number;
}

}  // namespace

std::vector<std::string> readInputList(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error("fit: --inputs " + path + ": cannot read the input list");
  std::vector<std::string> inputs;
  std::string line;
  while (std::getline(in, line)) {
    const std::string item = trimmed(line);
    if (!item.empty() && item[0] != '#') inputs.push_back(item);
  }
  if (in.bad()) throw Error("fit: --inputs " + path + ": read error");
  if (inputs.empty()) throw Error("fit: --inputs " + path + ": the list names no keypoint file");
  return inputs;
}

Shard parseShard(const std::string& text, const std::function<const char*(const char*)>& getenv) {
  Shard shard;
  if (text == "slurm") {
    const long id = slurmVariable(getenv, "SLURM_ARRAY_TASK_ID", 0, true);
    const long count = slurmVariable(getenv, "SLURM_ARRAY_TASK_COUNT", 0, true);
    const long first = slurmVariable(getenv, "SLURM_ARRAY_TASK_MIN", 0, false);
    const long step = slurmVariable(getenv, "SLURM_ARRAY_TASK_STEP", 1, false);
    if (count < 1 || step < 1 || id < first || (id - first) % step != 0 || (id - first) / step >= count) {
      throw Error("fit: --shard slurm: task " + std::to_string(id) + " is not one of the " + std::to_string(count) +
                  " tasks " + std::to_string(first) + ", " + std::to_string(first + step) +
                  ", ... of the job array (SLURM_ARRAY_TASK_ID, _COUNT, _MIN, _STEP)");
    }
    shard.index = static_cast<int>((id - first) / step);
    shard.count = static_cast<int>(count);
    return shard;
  }
  const size_t slash = text.find('/');
  long index = -1, count = 0;
  if (slash == std::string::npos || !parseInteger(text.substr(0, slash), &index) ||
      !parseInteger(text.substr(slash + 1), &count) || count < 1 || index < 0 || index >= count) {
    throw Error("fit: --shard '" + text + "' is not I/N with 0 <= I < N (e.g. 0/4 ... 3/4) or slurm");
  }
  shard.index = static_cast<int>(index);
  shard.count = static_cast<int>(count);
  return shard;
}

std::vector<std::string> shardInputs(const std::vector<std::string>& inputs, const Shard& shard) {
  std::vector<std::string> share;
  for (size_t k = shard.index; k < inputs.size(); k += shard.count) share.push_back(inputs[k]);
  return share;
}

}  // namespace kinefit::cli
