#include "fit_batch.hpp"

#include <algorithm>
#include <functional>
#include <filesystem>
#include <map>
#include <mutex>
#include <sstream>

#include <atomic>
#include <thread>

#include "kinefit/error.hpp"

namespace kinefit::cli {
namespace fs = std::filesystem;

std::vector<int> largestFirst(const std::vector<std::uintmax_t>& sizes) {
  std::vector<int> order(sizes.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return sizes[a] > sizes[b]; });
  return order;
}

namespace {

// Runs job(k) for k = 0, 1, ... on min(threads, count) threads, handing out k in increasing
// order as threads become free. Jobs must not throw.
void runJobs(int count, int threads, const std::function<void(int)>& job) {
  std::atomic<int> next{0};
  auto work = [&] {
    for (int k = next++; k < count; k = next++) job(k);
  };
  std::vector<std::thread> helpers;
  for (int t = 1; t < std::min(threads, count); ++t) helpers.emplace_back(work);
  work();
  for (std::thread& helper : helpers) helper.join();
}

}  // namespace

int runFitBatch(const FitCommand& command, const std::vector<std::string>& inputs, int threads, std::ostream& out,
                std::ostream& err) {
  if (threads < 1) throw Error("fit: --threads must be at least 1, got " + std::to_string(threads));
  if (inputs.empty()) throw Error("fit: no keypoint file given");
  if (inputs.size() == 1) {
    FitCommand single = command;
    single.keypoints = inputs.front();
    return runFit(single, out, err);
  }
  if (command.out.empty()) throw Error("fit: --out DIR is required");
  std::map<std::string, std::string> stems;
  for (const std::string& input : inputs) {
    const std::string stem = fs::path(input).stem().string();
    const auto [it, fresh] = stems.emplace(stem, input);
    if (!fresh) {
      throw Error("fit: " + it->second + " and " + input + " would both write " +
                  (fs::path(command.out) / stem).string() + "; rename one or fit them in separate runs");
    }
  }

  const int count = static_cast<int>(inputs.size());
  struct Job {
    std::ostringstream out, err;
    int status = 0;
    std::string error;  // empty when the fit succeeded
    bool done = false;
  };
  std::vector<Job> jobs(count);
  std::mutex print_mutex;
  int next_to_print = 0;
  // Called with print_mutex held: prints every finished job that no unfinished one precedes.
  auto printReady = [&]() {
    while (next_to_print < count && jobs[next_to_print].done) {
      Job& job = jobs[next_to_print];
      out << job.out.str() << std::flush;
      err << job.err.str();
      if (!job.error.empty()) err << "kinefit: error: " << inputs[next_to_print] << ": " << job.error << "\n";
      err << std::flush;
      ++next_to_print;
    }
  };
  // A file that cannot be sized (missing, say) counts as empty; its fit reports the error.
  std::vector<std::uintmax_t> sizes(count, 0);
  for (int i = 0; i < count; ++i) {
    std::error_code ec;
    const std::uintmax_t size = fs::file_size(inputs[i], ec);
    if (!ec) sizes[i] = size;
  }
  const std::vector<int> order = largestFirst(sizes);
  runJobs(count, threads, [&](int k) {
    const int i = order[k];
    Job& job = jobs[i];
    FitCommand one = command;
    one.keypoints = inputs[i];
    one.out = (fs::path(command.out) / fs::path(inputs[i]).stem()).string();
    try {
      job.status = runFit(one, job.out, job.err);
    } catch (const Error& e) {  // one bad file must not cost the others their results
      job.error = e.what();
      job.status = 2;
    } catch (const std::exception& e) {
      job.error = std::string("internal error: ") + e.what();
      job.status = 3;
    }
    std::lock_guard<std::mutex> lock(print_mutex);
    job.done = true;
    printReady();
  });

  int failed = 0, status = 0;
  std::string first_error;
  for (int i = 0; i < count; ++i) {
    status = std::max(status, jobs[i].status);
    if (jobs[i].error.empty()) continue;
    if (failed++ == 0) first_error = inputs[i];
  }
  if (failed > 0) {
    throw Error("fit: " + std::to_string(failed) + " of " + std::to_string(count) + " inputs failed (first: " +
                first_error + "); the others were written");
  }
  return status;
}

}  // namespace kinefit::cli
