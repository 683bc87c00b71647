// The runner: executes a plan's cells in child processes, N at a time, resumably.
#pragma once

#include <atomic>
#include <string>

#include "plan.h"
#include "store.h"

namespace equivbench {

class PluginRegistry;

struct RunOptions {
  std::string results_root = "results";  // cache/ (shared by studies) and <study>/ live here
  int jobs = 0;                          // cells at once; 0 = number of cores
  int threads = 0;                       // total thread budget; 0 = number of cores
  bool retry_failed = false;
  std::string stage;                     // "": every stage; else only this stage's cells
  std::string shard;                     // "i/N": only the cells whose rank (within `stage`) % N == i
  std::string command_line;
  bool progress_tty = false;             // redraw a status block instead of printing lines
};

struct RunSummary {
  int done = 0, failed = 0, skipped_cached = 0, imported = 0;
  int waiting = 0;  // cells whose inputs belong to another stage or shard that has not produced them
  bool interrupted = false;
  std::string run_dir;
};

// Paths of a study's run.
struct RunPaths {
  std::string root, cache, run_dir, store, logs, report;
};
RunPaths run_paths(const Study& study, const std::string& results_root);

// The --stage option: false for "" (every stage), else true with *stage set; throws
// std::invalid_argument naming the option when the text is not a stage.
bool parse_stage_option(const std::string& text, Stage* stage);

// A shard "i/N" (0 <= i < N); throws std::invalid_argument naming the problem otherwise.
struct Shard {
  int index = 0, count = 1;
};
Shard parse_shard(const std::string& text);

// Where a shard writes its own results store (docs/cluster.md): <run_dir>/shards/<stage>-<i>-of-<N>.sqlite;
// `merge` folds these into the study's store.
std::string shard_store_path(const RunPaths& paths, const std::string& stage, const Shard& shard);

// Cell status as the planner sees it: done (row committed), cached (outputs exist, no row yet),
// failed (row says failed), pending.
std::string cell_state(const Cell& cell, const ResultsStore& store, const RunPaths& paths);

// The collected context of this run (git revision, versions, host, cores, date, command line).
nlohmann::json run_context(const Study& study, const PluginRegistry& registry, const std::string& command_line);

// Set by a SIGINT/SIGTERM handler: stop launching, end running cells, record nothing for them.
extern std::atomic<bool> g_stop_requested;
void install_stop_handlers();

RunSummary run_plan(const Study& study, const Plan& plan, const PluginRegistry& registry, ResultsStore& store,
                    const RunOptions& options);

}  // namespace equivbench
