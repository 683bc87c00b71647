// Beyond one machine (docs/cluster.md): shards write their own results stores, `merge` folds them
// into the study's store, and `submit --slurm` writes and submits one job array per stage.
#pragma once

#include <string>
#include <vector>

#include "plan.h"
#include "runner.h"

namespace equivbench {

struct MergeSummary {
  std::vector<std::string> shard_files;
  int cells = 0;      // cell rows taken from the shards
  int kept_done = 0;  // failed shard rows not taken because the study's store has them done
};

// Folds every <run_dir>/shards/*.sqlite into the study's store. Idempotent: a cell's rows replace
// the store's, except that a failed row never replaces a done one. Throws naming a file it cannot read.
MergeSummary merge_shards(const RunPaths& paths, ResultsStore& into, long long run_id);

struct SlurmOptions {
  int shards = 4;         // array tasks per stage at most (fewer when a stage has fewer cells)
  int cpus_per_task = 2;  // each array task runs this many cells at once, one thread each
  std::string partition, account, time_limit, memory;
  std::vector<std::string> extra;  // more "#SBATCH" options, verbatim
  bool dry_run = false;            // write the scripts and print the sbatch commands, submit nothing
};

struct SlurmJob {
  std::string stage;  // or "merge"
  std::string script;
  int array_size = 0;  // 0 for the merge job
  std::string job_id;  // empty in a dry run
};

// Writes <run_dir>/slurm/<stage>.sbatch for every stage with work, and merge.sbatch; submits them
// chained with afterok (merge with afterany, so a report is written whatever happened).
// `run_args` are the options every job repeats (--results, --profile, --backend).
std::vector<SlurmJob> submit_slurm(const Study& study, const Plan& plan, const RunPaths& paths,
                                   const std::string& study_file, const std::vector<std::string>& run_args,
                                   const SlurmOptions& options);

}  // namespace equivbench
