#include "unshake/pipeline/batch.h"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>

#include "unshake/util/errors.h"

namespace unshake {

Shard Shard::Parse(const std::string& text) {
  Shard s;
  const auto slash = text.find('/');
  const auto whole = [](const std::string& t, int* v) {
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), *v);
    return !t.empty() && ec == std::errc() && end == t.data() + t.size();
  };
  Require(slash != std::string::npos && whole(text.substr(0, slash), &s.index) &&
              whole(text.substr(slash + 1), &s.count) && s.count >= 1 && s.index >= 0 &&
              s.index < s.count,
          "--shard \"" + text + "\" must be I/N with 0 <= I < N (e.g. 0/4)");
  return s;
}

nlohmann::json BatchOutcome::ToJson() const {
  nlohmann::json j = {{"row", row},
                      {"line", line},
                      {"input", input},
                      {"output", output},
                      {"status", status},
                      {"seconds", std::round(seconds * 1000) / 1000},
                      {"report", report.empty() ? nlohmann::json() : nlohmann::json(report)}};
  if (!decision.empty()) j["decision"] = decision;
  if (!error.empty()) j["error"] = error;
  return j;
}

namespace {

BatchOutcome RunRow(const BatchJob& j) {
  const auto start = std::chrono::steady_clock::now();
  BatchOutcome o;
  o.row = j.row;
  o.line = j.line;
  o.input = j.job.input.string();
  o.output = j.job.output.string();
  o.report = j.job.report.string();
  try {
    if (j.job.Complete()) {
      o.status = "skipped";
    } else {
      const PhotoJobResult r = RunPhotoJob(j.job);
      o.status = "done";
      o.decision = r.report.value("/guard/decision"_json_pointer, std::string());
    }
  } catch (const std::exception& e) {
    o.status = "failed";
    o.error = e.what();
  }
  o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return o;
}

}  // namespace

std::vector<BatchOutcome> RunBatch(const std::vector<BatchJob>& jobs, const BatchOptions& options) {
  Require(options.jobs >= 1, "--jobs must be at least 1");
  std::vector<const BatchJob*> mine;
  for (const BatchJob& j : jobs) {
    if (options.shard.Holds(j.row)) mine.push_back(&j);
  }
  std::vector<BatchOutcome> outcomes(mine.size());
  std::atomic<std::size_t> next{0};
  std::mutex report_mutex;
  // Each worker restores with its share of the threads (OpenMP's count is per thread).
  const int workers = std::max(1, std::min<int>(options.jobs, static_cast<int>(mine.size())));
  const int threads = std::max(1, omp_get_max_threads() / workers);
  const auto work = [&] {
    omp_set_num_threads(threads);
    for (std::size_t i; (i = next++) < mine.size();) {
      outcomes[i] = RunRow(*mine[i]);
      std::lock_guard<std::mutex> lock(report_mutex);
      if (options.on_outcome) options.on_outcome(outcomes[i]);
    }
  };
  if (workers == 1) {
    work();
  } else {
    std::vector<std::thread> pool;
    for (int w = 0; w < workers; ++w) pool.emplace_back(work);
    for (std::thread& t : pool) t.join();
  }
  return outcomes;
}

}  // namespace unshake
