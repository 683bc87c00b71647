// Reports from a results store: report.md, a self-contained report.html, one SVG bar chart per
// artefact and task (the style of the paper's Fig. 5 and 6), results.json and results.csv.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "study.h"

namespace equivbench {

class ResultsStore;

// Statistics of one (task, method, setup) over seeds.
struct CellStats {
  int n = 0;                           // seeds with at least one scored episode (or episodes, when one seed)
  std::string unit;                    // "seeds" or "episodes"
  double mean = 0, std = 0, ci95 = 0;  // ci95: half-width of the 95% t interval
  int episodes = 0;                    // scored episodes
  int failed = 0;                      // failed (physics, policy) or missing episodes
  int expected = 0;
  std::vector<double> seed_means;  // per seed, in seed order
  double wall_s = 0;               // mean wall time per scored episode
};

// One row per (task, method, setup, seed): what results.csv holds.
struct SeedRow {
  std::string backend, task, method, setup;
  int seed = 0;
  int episodes = 0, failed = 0;
  std::optional<double> mean;
  double std = 0;
  double wall_s = 0;  // mean wall time per scored episode
  std::string cell_key, status;
};

struct ReportData {
  nlohmann::json context;
  std::vector<SeedRow> rows;
  // artefact -> task -> method -> setup -> stats
  std::map<std::string, std::map<std::string, std::map<std::string, std::map<std::string, CellStats>>>> stats;
};

ReportData collect_report(const Study& study, const ResultsStore& store);
// Writes every report file into `dir` (atomically each); returns the paths written.
std::vector<std::string> write_report(const Study& study, const ReportData& data, const std::string& dir);

// Two-sided 95% Student-t quantile for `df` degrees of freedom.
double t95(int df);
// RFC 4180 field quoting.
std::string csv_field(const std::string& text);

}  // namespace equivbench
