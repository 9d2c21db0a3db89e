// Running a jobs file (pipeline/batch_jobs.h): this machine's shard of the rows, K at a time,
// skipping rows whose outputs already exist (each is written atomically, so existing means
// complete). Shards need no coordination: shard I of N is the rows r with r % N == I.
#pragma once

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "unshake/pipeline/batch_jobs.h"

namespace unshake {

struct Shard {
  int index = 0, count = 1;
  // "I/N" with 0 <= I < N; throws std::invalid_argument otherwise.
  static Shard Parse(const std::string& text);
  bool Holds(int row) const { return row % count == index; }
};

struct BatchOutcome {
  int row = 0, line = 0;
  std::string input, output, report;  // report empty: none
  std::string status;                 // "done", "skipped" (already complete) or "failed"
  double seconds = 0;
  std::string decision;  // the guard's (done rows): deblurred, skipped or kept-input
  std::string error;     // failed rows
  nlohmann::json ToJson() const;
};

struct BatchOptions {
  Shard shard;
  int jobs = 1;  // rows run at once; each gets this machine's threads / jobs
  // Called once per row of the shard as it ends, from one thread at a time.
  std::function<void(const BatchOutcome&)> on_outcome;
};

// Runs the shard's rows; returns their outcomes in row order. Never throws for a row: its
// error is in its outcome.
std::vector<BatchOutcome> RunBatch(const std::vector<BatchJob>& jobs, const BatchOptions& options);

}  // namespace unshake
