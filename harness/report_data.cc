// What a report shows, gathered from a study's results store: per-cell statistics, the aggregates,
// learning curves, videos and claims (docs/results.md). Rendering is report.cc.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "plan.h"
#include "report.h"
#include "report_parts.h"
#include "results_layout.h"
#include "store.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace equivbench {

double t95(int df) {
  static const double table[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                 2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                                 2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (df < 1) return 0.0;
  if (df <= 30) return table[df - 1];
  if (df <= 60) return 2.000;
  if (df <= 120) return 1.980;
  return 1.960;
}

namespace {

using namespace report;

void mean_std(const std::vector<double>& v, double* mean, double* sd) {
  *mean = 0;
  *sd = 0;
  if (v.empty()) return;
  for (double x : v) *mean += x;
  *mean /= v.size();
  if (v.size() < 2) return;
  double ss = 0;
  for (double x : v) ss += (x - *mean) * (x - *mean);
  *sd = std::sqrt(ss / (v.size() - 1));
}

// The runs of a cell for the aggregates: per-seed means with several seeds, else the episodes.
stats::Group runs_of(const CellStats& s) {
  if (s.unit == "seeds") return s.seed_means;
  stats::Group g;
  for (const auto& [seed, by_episode] : s.rewards)
    for (const auto& [episode, reward] : by_episode) g.push_back(reward);
  return g;
}

// Mean (of seed means with several seeds, of the episodes with one) and bootstrap interval of a metric.
MetricStats summarise_metric(MetricStats ms) {
  stats::Stratum groups;
  std::vector<double> seed_means, pooled;
  for (const auto& [seed, by_episode] : ms.values) {
    stats::Group g;
    for (const auto& [episode, v] : by_episode) g.push_back(v);
    if (g.empty()) continue;
    double mean, sd;
    mean_std(g, &mean, &sd);
    seed_means.push_back(mean);
    pooled.insert(pooled.end(), g.begin(), g.end());
    groups.push_back(std::move(g));
  }
  ms.episodes = static_cast<int>(pooled.size());
  if (pooled.empty()) return ms;
  double sd;
  mean_std(seed_means.size() > 1 ? seed_means : pooled, &ms.mean, &sd);
  const stats::Interval ci = stats::bootstrap_mean({groups}).percentile();
  ms.ci_lo = ci.lo;
  ms.ci_hi = ci.hi;
  return ms;
}

void aggregate(const Study& study, ReportData* d) {
  for (const auto& a : study.artefacts) {
    const auto& by_task = d->stats.at(a.name);
    auto strata_of = [&](const std::string& m) {
      std::vector<stats::Group> strata;
      for (const auto& task : a.tasks)
        for (const auto& setup : a.setups) strata.push_back(runs_of(by_task.at(task).at(m).at(setup)));
      return strata;
    };
    const bool has_equivact = std::count(a.methods.begin(), a.methods.end(), "equivact") > 0;
    for (const auto& m : rows_of(study, a)) {
      const auto strata = strata_of(m);
      Aggregate g;
      for (const auto& s : strata) g.strata += !s.empty();
      if (!g.strata) continue;
      const stats::Distribution iqm = stats::bootstrap_iqm(strata);
      g.iqm = iqm.estimate;
      const stats::Interval ci = iqm.percentile();
      g.iqm_lo = ci.lo;
      g.iqm_hi = ci.hi;
      if (has_equivact && m != "equivact" && m != "oracle") {
        const stats::Distribution poi = stats::bootstrap_probability_of_improvement(strata, strata_of("equivact"));
        if (!poi.draws.empty()) {
          const stats::Interval pci = poi.percentile();
          g.improvement = poi.estimate;
          g.improvement_lo = pci.lo;
          g.improvement_hi = pci.hi;
        }
      }
      d->aggregates[a.name][m] = g;
    }
  }
}

// The curve a training cell stored with its outputs (none for cells run before the harness kept them).
std::optional<LearningCurve> curve_of(const CellRow& c) {
  if (c.status != "done" || !c.outputs.is_object() || !c.outputs.contains("curve")) return std::nullopt;
  LearningCurve curve;
  curve.stage = c.stage;
  curve.seed = c.seed;
  curve.cell_key = c.key;
  for (const auto& [name, points] : c.outputs["curve"].items()) {
    if (!points.is_array()) continue;
    for (const auto& pt : points)
      if (pt.is_array() && pt.size() == 2 && pt[0].is_number() && pt[1].is_number())
        curve.series[name].push_back({pt[0].get<double>(), pt[1].get<double>()});
  }
  if (curve.series.empty()) return std::nullopt;
  return curve;
}

// Per task and method: its training cells' curves, and those of the pre-training cells of its recipe
// (matched by plugin, recipe and recipe parameters, as the plan keys them).
// Whether the study's plan, as it is now, names this cell (false without a plan).
bool in_plan(const Plan* plan, const std::string& key) { return plan && plan->index.count(key); }

void collect_curves(const Study& study, const std::vector<CellRow>& cells, const Plan* plan, ReportData* d) {
  const std::set<int> seeds(study.seeds.begin(), study.seeds.end());
  // training cells the plan names, per (task, method, seed): where there are any, the others are stale
  std::set<std::tuple<std::string, std::string, int>> planned_train;
  for (const auto& c : cells)
    if (c.stage == "train" && in_plan(plan, c.key)) planned_train.insert({c.task, c.method, c.seed});
  for (const auto& a : study.artefacts)
    for (const auto& task : a.tasks)
      for (const auto& m : a.methods) {
        auto def = study.methods.find(m);
        if (def == study.methods.end() || def->second.oracle || d->curves[task].count(m)) continue;
        auto& out = d->curves[task][m];
        const MethodDef& md = def->second;
        const ParamMap recipe_params = md.recipe_params_for(task);
        for (const auto& c : cells) {
          if (c.task != task || !seeds.count(c.seed)) continue;
          const bool train =
              c.stage == "train" && c.method == m && (in_plan(plan, c.key) || !planned_train.count({task, m, c.seed}));
          const bool pretrain = c.stage == "pretrain" && !md.recipe.empty() && c.spec.recipe == md.recipe &&
                                c.spec.params == recipe_params && c.spec.policy.name == md.plugin;
          if (train || pretrain)
            if (auto curve = curve_of(c)) out.push_back(std::move(*curve));
        }
      }
}

}  // namespace

ReportData collect_report(const Study& study, const ResultsStore& store, const RunPaths* paths, const Plan* plan) {
  ReportData data;
  data.context = store.first_context();
  // index eval cells by (backend, task, method, setup, seed): the plan's cell where the store has it, else
  // the one the store lists last
  using Key = std::tuple<std::string, std::string, std::string, std::string, int>;
  std::map<Key, CellRow> evals;
  const std::vector<CellRow> cells = store.cells();
  for (const auto& c : cells) {
    if (c.stage != "eval") continue;
    const Key key{c.spec.backend.name, c.task, c.method, c.setup, c.seed};
    auto it = evals.find(key);
    if (it == evals.end() || in_plan(plan, c.key) || !in_plan(plan, it->second.key)) evals[key] = c;
  }
  std::map<Key, bool> row_done;
  for (const auto& a : study.artefacts) {
    const auto methods = rows_of(study, a);
    for (const auto& task : a.tasks)
      for (const auto& m : methods) {
        const auto def = study.methods.find(m);
        const bool oracle = def != study.methods.end() && def->second.oracle;
        const std::vector<int> seeds = oracle ? std::vector<int>{0} : study.seeds;
        for (const auto& setup : a.setups) {
          CellStats st;
          std::map<std::string, MetricStats> metrics;
          std::vector<std::pair<int, int>> failed_scored;  // (seed, episode) scored 0 for a failure
          int recorded = 0;                                // scored episodes that did not fail
          std::vector<double> pooled;                      // all scored episodes (the sample when there is one seed)
          double wall_sum = 0;
          int wall_n = 0;
          for (int seed : seeds) {
            const Key key{a.backend, task, m, setup, seed};
            const bool first_time = !row_done[key];
            row_done[key] = true;
            SeedRow row;
            row.backend = a.backend;
            row.task = task;
            row.method = m;
            row.setup = setup;
            row.seed = seed;
            st.expected += study.episodes;
            auto it = evals.find(key);
            std::vector<double> rewards;
            if (it != evals.end()) {
              row.cell_key = it->second.key;
              row.status = it->second.status;
              const json& films =
                  it->second.outputs.is_object() ? it->second.outputs.value("videos", json::array()) : json::array();
              if (paths && first_time && films.is_array())
                for (const auto& f : films) {
                  RolloutVideo v{
                      task, m, setup, f.value("role", ""), seed, f.value("episode", 0), f.value("reward", 0.0), ""};
                  v.source = (cell_dir(*paths, "eval", it->second.key) / f.value("file", "")).string();
                  data.videos.push_back(std::move(v));
                }
              double seed_wall = 0;
              const auto episodes = store.episodes(it->second.key);
              for (const auto& e : episodes) {
                if (!e.failure.empty() || !e.reward) ++row.failed;
                if (e.reward) {  // physics failures are scored 0, and counted
                  rewards.push_back(*e.reward);
                  st.rewards[seed][e.episode] = *e.reward;
                  st.successes += *e.reward >= study.report.success_threshold;
                  if (!e.failure.empty()) {
                    failed_scored.push_back({seed, e.episode});
                  } else {
                    ++recorded;
                    if (e.info.contains("metrics") && e.info["metrics"].is_object())
                      for (const auto& [name, v] : e.info["metrics"].items())
                        if (v.is_number()) metrics[name].values[seed][e.episode] = v.get<double>();
                  }
                }
                if (e.reward && e.wall_s) {
                  seed_wall += *e.wall_s;
                  wall_sum += *e.wall_s;
                  ++wall_n;
                }
                if (!first_time) continue;
                EpisodeExport x;
                x.backend = a.backend;
                x.task = task;
                x.method = m;
                x.setup = setup;
                x.seed = seed;
                x.episode = e.episode;
                x.episode_seed = EpisodeRequest::evaluation(study.seed, task, setup, e.episode).seed;
                x.reward = e.reward;
                x.steps = e.steps;
                x.wall_s = e.wall_s;
                x.failure = e.failure;
                x.cell_key = it->second.key;
                if (e.info.contains("metrics") && e.info["metrics"].is_object())
                  for (const auto& [name, v] : e.info["metrics"].items())
                    if (v.is_number()) x.metrics[name] = v.get<double>();
                x.scene = e.scene();
                data.episodes.push_back(std::move(x));
              }
              if (!rewards.empty()) row.wall_s = seed_wall / rewards.size();
              row.failed += std::max(0, study.episodes - static_cast<int>(episodes.size()));
            } else {
              row.status = "missing";
              row.failed = study.episodes;
            }
            row.episodes = static_cast<int>(rewards.size());
            if (!rewards.empty()) {
              double mean, sd;
              mean_std(rewards, &mean, &sd);
              row.mean = mean;
              row.std = sd;
              st.seed_means.push_back(mean);
              pooled.insert(pooled.end(), rewards.begin(), rewards.end());
            }
            st.failed += row.failed;
            st.episodes += row.episodes;
            if (first_time) data.rows.push_back(row);
          }
          st.wall_s = wall_n ? wall_sum / wall_n : 0.0;
          // over seeds when there are several; over episodes when one seed is all there is
          const std::vector<double>& sample = seeds.size() > 1 ? st.seed_means : pooled;
          st.unit = seeds.size() > 1 ? "seeds" : "episodes";
          st.n = static_cast<int>(sample.size());
          mean_std(sample, &st.mean, &st.std);
          st.ci95 = st.n > 1 ? t95(st.n - 1) * st.std / std::sqrt(static_cast<double>(st.n)) : 0.0;
          const stats::Distribution boot = stats::bootstrap_mean({groups_of(st)});
          const stats::Interval ci = boot.percentile();
          st.ci_lo = st.n ? ci.lo : 0.0;
          st.ci_hi = st.n ? ci.hi : 0.0;
          const stats::Interval w = stats::wilson(st.successes, st.episodes);
          st.success_lo = w.lo;
          st.success_hi = w.hi;
          for (auto& [name, ms] : metrics) {
            int n = 0;
            for (const auto& [seed, by_episode] : ms.values) n += static_cast<int>(by_episode.size());
            if (n != recorded) continue;  // some episodes (an older cell's) did not record it
            for (const auto& [seed, episode] : failed_scored) ms.values[seed][episode] = 0.0;
            st.metrics[name] = summarise_metric(std::move(ms));
          }
          data.stats[a.name][task][m][setup] = st;
        }
      }
  }
  aggregate(study, &data);
  data.claims = check_claims(study, data);
  collect_curves(study, cells, plan, &data);
  return data;
}

}  // namespace equivbench
