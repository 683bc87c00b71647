// One cell's child process (docs/architecture.md): `equivbench exec-cell SPEC` in its own process
// group, dying with the runner, with the cell's memory limit, thread budget, log file and progress pipe,
// and a time limit enforced by SIGTERM and, 5 s later, SIGKILL. The exit statuses are cell_exec.h's.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <string>

namespace equivbench {

struct CellLaunch {
  std::string spec_path;  // the cell's cell.json, in its work directory
  std::string log;        // the child's standard output and error
  double limit_s = 3600;  // wall-clock limit
  int memory_mb = 0;      // address-space limit; 0 = none
  int threads = 1;        // OMP / OpenBLAS / MKL threads
};

class CellProcess {
 public:
  using Clock = std::chrono::steady_clock;

  // Starts the child; throws std::runtime_error when the pipe or the fork fails.
  explicit CellProcess(const CellLaunch& launch);
  CellProcess(const CellProcess&) = delete;
  CellProcess& operator=(const CellProcess&) = delete;
  ~CellProcess();

  int progress_fd() const { return progress_fd_; }
  // Reads the progress lines sent so far, enforces the time limit and reaps the child: true once it
  // has exited (then failure() says how).
  bool poll();
  // "" when the child exited with status 0, else the reason the cell failed (the signal, the time
  // limit, memory, or the log's last error line), naming the log.
  std::string failure() const;
  // True when the child died of SIGTERM, SIGINT or SIGHUP that the runner did not send (neither its time
  // limit nor terminate()): a stop from outside, such as Slurm signalling every process of a preempted or
  // requeued job, or a kill of the whole cgroup. Such a cell was stopped, not broken.
  bool stopped_from_outside() const;
  // Stops the child: SIGTERM now (terminate), SIGKILL if it is still there at `deadline` (reap).
  void terminate();
  void reap(Clock::time_point deadline);

  double elapsed_s() const { return std::chrono::duration<double>(Clock::now() - started_).count(); }
  const std::string& log() const { return launch_.log; }
  // the last progress line: fraction done, loss (< 0: none), message
  double fraction = 0, loss = -1;
  std::string message;

 private:
  void read_progress();
  CellLaunch launch_;
  pid_t pid_ = -1;
  int progress_fd_ = -1;
  std::string buffer_;
  Clock::time_point started_, kill_sent_{};
  bool timed_out_ = false, exited_ = false, terminate_sent_ = false;
  int status_ = 0;
};

}  // namespace equivbench
