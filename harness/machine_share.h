// Runs of equivbench that share one machine. Each run registers its thread budget while it lasts, so that
// a run started beside another can say that together they ask for more threads than the machine has
// cores: OpenMP threads that outnumber the cores spin against each other, and a cell can then run ten to
// sixty times slower (docs/performance.md, "Whole studies"). The runner only warns; it does not change the
// budget the user asked for.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace equivbench {

// A run registered on this machine, as another run sees it.
struct RegisteredRun {
  long pid = 0;
  int threads = 0;  // its thread budget: cells at once times threads per cell
  std::string study;
};

// This run's entry in the registry (a directory of one file per live run). The entry holds an exclusive
// flock(2) for as long as the object lives, and the kernel drops it when the process ends, however it
// ends; an entry whose lock can be taken belongs to a run that is gone, and is removed when seen.
class RunRegistration {
 public:
  // Registers pid `getpid()` with `threads` and `study` under `dir` (created if missing), then reads the
  // other live entries. Throws std::runtime_error naming the path if the registry cannot be written.
  RunRegistration(const std::string& dir, int threads, const std::string& study);
  RunRegistration(const RunRegistration&) = delete;
  RunRegistration& operator=(const RunRegistration&) = delete;
  ~RunRegistration();
  // The other runs that were live just after this one registered.
  const std::vector<RegisteredRun>& others() const { return others_; }

 private:
  int fd_ = -1;
  std::string path_;
  std::vector<RegisteredRun> others_;
};

// The machine's cores as std::thread reports them, at least 1: what a run's default budget divides.
int machine_cores();

// The registry every run of this user on this machine shares: $EQUIVBENCH_RUNS_DIR, or
// /tmp/equivbench-runs-<uid>.
std::string default_run_registry();

// The live runs registered under `dir`, except this process's; removes the entries of runs that are gone.
std::vector<RegisteredRun> live_runs(const std::string& dir);

// A warning when this run's `threads` and the others' together exceed `cores`; nothing otherwise.
std::optional<std::string> oversubscription_warning(const std::vector<RegisteredRun>& others, int threads, int cores);

}  // namespace equivbench
