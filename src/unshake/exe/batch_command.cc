// unshake batch: run a jobs file of photo jobs (pipeline/batch.h); prints one JSON line per job.
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "unshake/exe/commands.h"
#include "unshake/pipeline/batch.h"
#include "unshake/util/errors.h"

namespace unshake::cli {

namespace {
struct BatchArgs {
  std::string jobs_file, shard = "0/1";
  int jobs = 1;
};

void RunBatchCommand(const BatchArgs& a) {
  BatchOptions options;
  options.shard = Shard::Parse(a.shard);
  options.jobs = a.jobs;
  Require(a.jobs >= 1, "--jobs must be at least 1");
  // The whole file is read and checked first: a bad file runs nothing (exit status 2).
  const std::vector<BatchJob> jobs = ReadBatchJobs(a.jobs_file);
  options.on_outcome = [](const BatchOutcome& o) {
    std::printf("%s\n", o.ToJson().dump().c_str());
    std::fflush(stdout);
  };
  const std::vector<BatchOutcome> outcomes = RunBatch(jobs, options);
  int done = 0, skipped = 0, failed = 0;
  for (const BatchOutcome& o : outcomes) {
    done += o.status == "done";
    skipped += o.status == "skipped";
    if (o.status == "failed") {
      ++failed;
      std::fprintf(stderr, "unshake: batch: %s line %d: %s\n", a.jobs_file.c_str(), o.line,
                   o.error.c_str());
    }
  }
  std::fprintf(stderr, "unshake: batch: shard %s: %d rows, %d done, %d skipped, %d failed\n",
               a.shard.c_str(), static_cast<int>(outcomes.size()), done, skipped, failed);
  // Exit status 1 when a row failed (2 stays for bad input, from main).
  if (failed > 0) std::exit(1);
}
}  // namespace

void AddBatchCommand(CLI::App& app) {
  auto args = std::make_shared<BatchArgs>();
  CLI::App* cmd = app.add_subcommand(
      "batch", "run one photo job per row of a CSV, resumable and shardable (docs/batch.md)");
  cmd->add_option("JOBS", args->jobs_file,
                  "CSV with a header: input,output,imu,camera,exposure_start[,exposure,report,"
                  "method,...] (paths relative to the CSV's folder)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--shard", args->shard, "I/N: run rows I, I+N, I+2N, ... (default 0/1: all)");
  cmd->add_option("--jobs", args->jobs, "rows run at once (default 1; they share the threads)");
  cmd->callback([args] { RunBatchCommand(*args); });
}

}  // namespace unshake::cli
