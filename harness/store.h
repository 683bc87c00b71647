// The results store: one SQLite file per run directory (docs/results.md). The parent process is its
// only writer; a cell counts as done only once its row is committed here.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cell_spec.h"

struct sqlite3;

namespace equivbench {

struct EpisodeRow {
  std::string cell_key;
  int episode = 0;
  std::optional<double> reward;  // NULL when the episode never ran or its cell failed
  std::optional<int> steps;
  std::optional<double> wall_s;
  std::string failure;                             // "", "physics_failure: ...", "cell failed: ..."
  nlohmann::json info = nlohmann::json::object();  // reward curve summary, empty-cloud events, ...

  // The sampled scene values (info.scene: psi, dx, dy, scale_*) as the task wrote them, exact text; numbers
  // of older rows as their JSON text. Empty when the episode records none.
  std::map<std::string, std::string> scene() const;
};

struct CellRow {
  std::string key, stage, task, method, setup, status;  // status: done | failed
  int seed = 0;
  std::string reason;
  double wall_s = 0;
  CellSpec spec;  // as stored: a row whose spec does not parse keeps only its stage
  nlohmann::json outputs;
  long long run_id = 0;
};

class ResultsStore {
 public:
  explicit ResultsStore(const std::string& path);  // creates the schema if new; throws on failure
  ~ResultsStore();
  ResultsStore(const ResultsStore&) = delete;
  ResultsStore& operator=(const ResultsStore&) = delete;

  // A run of `equivbench` against this store: its context (git revision, versions, host, ...).
  long long begin_run(const nlohmann::json& context);
  void end_run(long long run_id, const std::string& outcome);
  nlohmann::json first_context() const;  // the context of the run that created the store

  // Commits a cell and its episodes in one transaction (replacing any earlier rows of that key).
  void commit_cell(const CellRow& cell, const std::vector<EpisodeRow>& episodes);
  std::optional<CellRow> cell(const std::string& key) const;
  std::vector<CellRow> cells() const;
  std::vector<EpisodeRow> episodes(const std::string& cell_key) const;
  long long count_episode_rows() const;

  const std::string& path() const { return path_; }

 private:
  void exec(const std::string& sql);
  sqlite3* db_ = nullptr;
  std::string path_;
};

}  // namespace equivbench
