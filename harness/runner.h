// The runner: executes a plan's cells in child processes, N at a time, resumably.
#pragma once

#include <atomic>
#include <optional>
#include <string>

#include "plan.h"
#include "results_layout.h"
#include "run_context.h"
#include "store.h"

namespace equivbench {

class PluginRegistry;

struct RunOptions {
  std::string results_root = "results";  // cache/ (shared by studies) and <study>/ live here
  int jobs = 0;                          // cells at once; 0 = number of cores
  int threads = 0;                       // total thread budget; 0 = number of cores
  bool retry_failed = false;
  std::optional<Stage> stage;  // only this stage's cells (default: every stage)
  std::optional<Shard> shard;  // only the cells whose rank (within `stage`) % N == i; into its own store
  std::string command_line;
  bool progress_tty = false;  // redraw a status block instead of printing lines
};

// How a run divides its thread budget: `jobs` cells at once with `per_cell` threads each (a zero in
// RunOptions reads as the machine's cores).
struct ThreadBudget {
  int jobs = 1, per_cell = 1;
  int total() const { return jobs * per_cell; }
};
ThreadBudget thread_budget(const RunOptions& opt);

struct RunSummary {
  int done = 0, failed = 0, skipped_cached = 0, imported = 0;
  int waiting = 0;  // cells whose inputs belong to another stage or shard that has not produced them
  bool interrupted = false;
  // The disk filled: the run stopped, recording nothing for the cells it stopped (they are not at
  // fault). The text names the cell and what it said; empty otherwise.
  std::string out_of_space;
  std::string run_dir;
};

// Set by a SIGINT/SIGTERM handler: stop launching, end running cells, record nothing for them.
extern std::atomic<bool> g_stop_requested;
void install_stop_handlers();

RunSummary run_plan(const Study& study, const Plan& plan, const PluginRegistry& registry, ResultsStore& store,
                    const RunOptions& options);

}  // namespace equivbench
