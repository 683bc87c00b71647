// Where a study's results live (docs/results.md): the results root's cache of cell outputs, shared by
// studies and keyed by content; the study's folder with its store, logs and report; the shard stores of
// a sharded run; and a cell's state as the planner sees it.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "plan.h"
#include "store.h"

namespace equivbench {

// Paths of a study's run.
struct RunPaths {
  std::string root, cache, run_dir, store, logs, report;
};
RunPaths run_paths(const Study& study, const std::string& results_root);

// A shard "i/N" (0 <= i < N); throws std::invalid_argument naming the problem otherwise.
struct Shard {
  int index = 0, count = 1;
};
Shard parse_shard(const std::string& text);

// Where a shard writes its own results store (docs/cluster.md): <run_dir>/shards/<stage>-<i>-of-<N>.sqlite;
// `merge` folds these into the study's store.
std::string shard_store_path(const RunPaths& paths, std::optional<Stage> stage, const Shard& shard);

// A cell's folder in the cache: <cache>/<stage>/<key>; written as <folder>.partial, renamed when complete.
std::filesystem::path cell_dir(const RunPaths& paths, const Cell& cell);
std::filesystem::path cell_dir(const RunPaths& paths, const std::string& stage, const std::string& key);
// <folder>.partial: where a running cell writes; removed whenever the cell stops unfinished.
std::filesystem::path cell_work_dir(const RunPaths& paths, const Cell& cell);

// An exclusive claim on a cell of the cache, held while one run computes it: two runs on one results
// root (two studies sharing cells, two terminals, two Slurm jobs on a shared file system) never write
// the same cell folder at once. flock(2) on <cache>/<stage>/<key>.lock, released when the object dies
// or the process does (also by SIGKILL), so a crash never leaves a stale claim. On NFS, Linux maps
// flock to byte-range locks, which the server arbitrates between nodes.
class CellLock {
 public:
  CellLock() = default;
  // Tries once, without waiting; held() says whether the claim is ours.
  CellLock(const RunPaths& paths, const Cell& cell);
  CellLock(CellLock&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }
  CellLock& operator=(CellLock&& other) noexcept;
  CellLock(const CellLock&) = delete;
  CellLock& operator=(const CellLock&) = delete;
  ~CellLock();
  bool held() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

// Cell status as the planner sees it: done (row committed), cached (outputs exist, no row yet),
// failed (row says failed), pending.
std::string cell_state(const Cell& cell, const ResultsStore& store, const RunPaths& paths);

}  // namespace equivbench
