#include "fit_batch.hpp"

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "fit_request.hpp"
#include "kinefit/error.hpp"
#include "kinefit/interrupt.hpp"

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

enum class Outcome { NotStarted, Written, Skipped, Failed, Stopped };

struct Job {
  std::ostringstream out, err;
  int status = 0;
  std::string error;  // empty unless the fit failed
  Outcome outcome = Outcome::NotStarted;
  bool printed = false;
};

// Up to five names of the inputs with an outcome, "a, b, c and 4 more".
std::string someInputs(const std::vector<std::string>& inputs, const std::vector<Job>& jobs, Outcome outcome) {
  std::string text;
  int listed = 0, more = 0;
  for (size_t i = 0; i < inputs.size(); ++i) {
    if (jobs[i].outcome != outcome) continue;
    if (listed++ < 5) {
      text += (text.empty() ? "" : ", ") + inputs[i];
    } else {
      ++more;
    }
  }
  return more ? text + " and " + std::to_string(more) + " more" : text;
}

// The message of a stopped batch: what was finished and what was not.
std::string stopReport(const std::vector<std::string>& inputs, const std::vector<Job>& jobs, const std::string& out) {
  std::map<Outcome, int> counts;
  for (const Job& job : jobs) ++counts[job.outcome];
  std::string text = "finished " + std::to_string(counts[Outcome::Written] + counts[Outcome::Skipped] + counts[Outcome::Failed]) +
                     " of " + std::to_string(inputs.size()) + " inputs";
  if (counts[Outcome::Written]) text += "; written to " + out + ": " + someInputs(inputs, jobs, Outcome::Written);
  if (counts[Outcome::Skipped]) text += "; complete before: " + someInputs(inputs, jobs, Outcome::Skipped);
  if (counts[Outcome::Failed]) text += "; failed: " + someInputs(inputs, jobs, Outcome::Failed);
  if (counts[Outcome::Stopped]) text += "; stopped, nothing written: " + someInputs(inputs, jobs, Outcome::Stopped);
  if (counts[Outcome::NotStarted]) text += "; not started: " + someInputs(inputs, jobs, Outcome::NotStarted);
  if (counts[Outcome::Stopped] + counts[Outcome::NotStarted]) text += " (--resume fits only these)";
  return text;
}

// One input into its own folder: runFit, or nothing when --resume finds it complete.
void runOne(const FitCommand& command, bool resume, Job* job) {
  try {
    if (resume) {
      const std::string reason = incompleteReason(command.out, fitRequest(command));
      if (reason.empty()) {
        job->err << "skipped " << command.keypoints << ": " << command.out
                 << " is complete for this input and these options (--resume)\n";
        job->outcome = Outcome::Skipped;
        return;
      }
      if (!command.quiet) job->err << "fitting " << command.keypoints << " (--resume: " << reason << ")\n";
    }
    job->status = runFit(command, job->out, job->err);
    job->outcome = Outcome::Written;
  } catch (const Interrupted&) {
    job->outcome = Outcome::Stopped;
  } catch (const Error& e) {  // one bad file must not cost the others their results
    job->error = e.what();
    job->status = 2;
    job->outcome = Outcome::Failed;
  } catch (const std::exception& e) {
    job->error = std::string("internal error: ") + e.what();
    job->status = 3;
    job->outcome = Outcome::Failed;
  }
}

void printJob(const std::string& input, Job& job, std::ostream& out, std::ostream& err) {
  out << job.out.str() << std::flush;
  err << job.err.str();
  if (!job.error.empty()) err << "kinefit: error: " << input << ": " << job.error << "\n";
  err << std::flush;
  job.printed = true;
}

}  // namespace

int runFitBatch(const FitCommand& command, const std::vector<std::string>& inputs, const BatchOptions& options,
                std::ostream& out, std::ostream& err) {
  if (options.threads < 1) throw Error("fit: --threads must be at least 1, got " + std::to_string(options.threads));
  if (inputs.empty()) throw Error("fit: no keypoint file given");
  if (inputs.size() == 1 && !options.folder_per_input) {
    FitCommand single = command;
    single.keypoints = inputs.front();
    if (options.resume && incompleteReason(single.out, fitRequest(single)).empty()) {
      err << "skipped " << single.keypoints << ": " << single.out
          << " is complete for this input and these options (--resume)\n";
      return 0;
    }
    int status = 0;
    try {
      status = runFit(single, out, err);
    } catch (const Interrupted& e) {
      throw Interrupted(e.signal(), "stopped during the fit of " + single.keypoints + "; nothing was written to " +
                                        single.out);
    }
    if (const int signal = stopRequested()) {
      throw Interrupted(signal, "the fit of " + single.keypoints + " had finished and was written to " + single.out);
    }
    return status;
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
  std::vector<Job> jobs(count);
  std::mutex print_mutex;
  int next_to_print = 0;
  // Called with print_mutex held: prints every finished job that no unfinished one precedes.
  auto printReady = [&]() {
    while (next_to_print < count && jobs[next_to_print].outcome != Outcome::NotStarted) {
      printJob(inputs[next_to_print], jobs[next_to_print], out, err);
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
  runJobs(count, options.threads, [&](int k) {
    if (stopRequested()) return;  // after a stop no fit starts
    const int i = order[k];
    FitCommand one = command;
    one.keypoints = inputs[i];
    one.out = (fs::path(command.out) / fs::path(inputs[i]).stem()).string();
    Job result;
    runOne(one, options.resume, &result);
    std::lock_guard<std::mutex> lock(print_mutex);
    Job& job = jobs[i];
    job.out << result.out.str();
    job.err << result.err.str();
    job.status = result.status;
    job.error = result.error;
    job.outcome = result.outcome;
    if (!stopRequested()) printReady();
  });

  if (const int signal = stopRequested()) {
    // The finished fits are printed even when one before them in input order was stopped.
    for (int i = 0; i < count; ++i) {
      if (!jobs[i].printed && jobs[i].outcome != Outcome::NotStarted && jobs[i].outcome != Outcome::Stopped) {
        printJob(inputs[i], jobs[i], out, err);
      }
    }
    throw Interrupted(signal, stopReport(inputs, jobs, command.out));
  }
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
