// Reports from a results store: report.md, a self-contained report.html, one SVG bar chart per
// artefact and task (the style of the paper's Fig. 5 and 6), results.json, results.csv (per seed) and
// episodes.csv (per episode).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "study.h"

namespace equivbench {

class ResultsStore;

// Statistics of one (task, method, setup) over seeds (docs/results.md, "Statistics").
// A task metric of a cell (Task::metrics, e.g. Table I's flaps_closed), summarised as the reward is:
// failed episodes score 0, the mean is over seeds when there are several, the bootstrap interval over
// seeds, then episodes. Kept only when every scored episode that did not fail recorded it.
struct MetricStats {
  std::map<int, std::map<int, double>> values;  // seed -> episode -> value
  double mean = 0, ci_lo = 0, ci_hi = 0;
  int episodes = 0;
};

struct CellStats {
  int n = 0;                              // seeds with at least one scored episode (or episodes, when one seed)
  std::string unit;                       // "seeds" or "episodes"
  double mean = 0, std = 0;               // of the per-seed means (or of the episodes, when one seed)
  double ci_lo = 0, ci_hi = 0;            // 95% bootstrap interval of the mean: seeds, then episodes within a seed
  double ci95 = 0;                        // half-width of the 95% Student-t interval (results.json schema 1)
  int successes = 0;                      // scored episodes with reward >= the study's success threshold
  double success_lo = 0, success_hi = 1;  // Wilson 95% interval of successes / episodes
  int episodes = 0;                       // scored episodes
  int failed = 0;                         // failed (physics, policy) or missing episodes
  int expected = 0;
  std::vector<double> seed_means;                // per seed, in seed order
  std::map<int, std::map<int, double>> rewards;  // seed -> episode index -> reward, scored episodes only
  double wall_s = 0;                             // mean wall time per scored episode
  std::map<std::string, MetricStats> metrics;    // by metric name; empty for tasks without metrics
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

// One row per stored evaluation episode: what episodes.csv holds.
struct EpisodeExport {
  std::string backend, task, method, setup;
  int seed = 0, episode = 0;
  uint64_t episode_seed = 0;  // the same scene for every method and training seed
  std::optional<double> reward;
  std::optional<int> steps;
  std::optional<double> wall_s;
  std::string failure, cell_key;
  std::map<std::string, std::string> scene;  // sampled values (psi, dx, dy, scale_*); empty for older cells
  std::map<std::string, double> metrics;     // Task::metrics of the final state; empty when failed or older
};

// One claim of a study's artefact (ClaimSpec), checked by one-sided bootstrap tests of its thresholds
// (Holm-adjusted over every test of the report).
struct ClaimTest {
  std::string what;                   // "EquivAct, Rot minus Original, mean over tasks"
  std::string side;                   // "above" or "below"
  double threshold = 0;               // the claim: the effect is on `side` of this
  double effect = 0, lo = 0, hi = 0;  // estimate and 95% bootstrap interval
  bool paired = false;                // the per-episode differences of the same scenes
  bool measured = false;              // false when the cells it needs have no scored episode
  double p = 1, p_holm = 1;
};
struct Claim {
  std::string id, statement;  // "(a)", "All methods do well in Original ..."
  std::vector<ClaimTest> tests;
  bool supported = false;  // every test rejects at 0.05 after Holm's correction
  bool leaning = false;    // not supported, but every estimate lies on the claimed side
  std::string note;        // a descriptive addendum (e.g. where the largest drop is)
};

// Across the tasks and setups of an artefact, per method (Agarwal et al. 2021).
struct Aggregate {
  double iqm = 0, iqm_lo = 0, iqm_hi = 0;
  std::optional<double> improvement, improvement_lo, improvement_hi;  // P(method > EquivAct)
  int strata = 0;
};

// The learning curve of one training cell: series name ("loss", "held_out_accuracy", ...) -> points
// (fraction of the cell's work, value).
struct LearningCurve {
  std::string stage;  // "pretrain" or "train"
  int seed = 0;
  std::string cell_key;
  std::map<std::string, std::vector<std::pair<double, double>>> series;
};

// A filmed evaluation episode (the first of its cell, or the worst): the video in the cache.
struct RolloutVideo {
  std::string task, method, setup, role;  // role: "first" or "worst"
  int seed = 0, episode = 0;
  double reward = 0;
  std::string source;  // path of the WebM file in the cell's folder
};

struct ReportData {
  nlohmann::json context;
  std::vector<SeedRow> rows;
  std::vector<EpisodeExport> episodes;
  // artefact -> task -> method -> setup -> stats
  std::map<std::string, std::map<std::string, std::map<std::string, std::map<std::string, CellStats>>>> stats;
  std::map<std::string, std::map<std::string, Aggregate>> aggregates;  // artefact -> method
  std::vector<Claim> claims;
  std::map<std::string, std::map<std::string, std::vector<LearningCurve>>> curves;  // task -> method -> curves
  std::vector<RolloutVideo> videos;
};

struct RunPaths;
struct Plan;
// `paths` locates the cells' folders (for their videos); without it the report has no videos. A store
// can hold several cells at one task, method, setup and seed (a study whose recipe changed, rerun on the
// same results root); with `plan`, the study as it is now, the report takes the cells the plan names
// wherever the store has them, and otherwise the one the store lists last.
ReportData collect_report(const Study& study, const ResultsStore& store, const RunPaths* paths = nullptr,
                          const Plan* plan = nullptr);
// Writes every report file into `dir` (atomically each); returns the paths written.
std::vector<std::string> write_report(const Study& study, const ReportData& data, const std::string& dir);

// Two-sided 95% Student-t quantile for `df` degrees of freedom.
double t95(int df);
// RFC 4180 field quoting.
std::string csv_field(const std::string& text);

}  // namespace equivbench
