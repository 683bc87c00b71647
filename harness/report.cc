#include "report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

#include "atomic_file.h"
#include "plan.h"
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

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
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

// The best mean per (task, setup) column, oracle excluded.
std::optional<double> best_in_column(const std::map<std::string, std::map<std::string, CellStats>>& by_method,
                                     const std::vector<std::string>& rows, const std::string& setup) {
  std::optional<double> best;
  for (const auto& m : rows) {
    if (m == "oracle") continue;
    auto it = by_method.find(m);
    if (it == by_method.end()) continue;
    auto s = it->second.find(setup);
    if (s == it->second.end() || s->second.n == 0) continue;
    if (!best || s->second.mean > *best) best = s->second.mean;
  }
  return best;
}

Entry cell_text(const CellStats& s, bool bold) {
  if (s.n == 0) return Entry(s.expected > 0 ? fmt::format("— ({} failed)", s.failed) : "—");
  const std::string v = num(s.mean) + " ± " + num(s.std);
  std::string extra = fmt::format("n={} {}", s.n, interval(s.ci_lo, s.ci_hi));
  if (s.failed > 0) extra += fmt::format(", {} failed", s.failed);
  return Entry((bold ? "**" + v + "**" : v) + " <sub>" + extra + "</sub>",
               (bold ? "<b>" + v + "</b>" : v) + "<br><small>" + extra + "</small>");
}

// The runs of a cell for the aggregates: per-seed means with several seeds, else the episodes.
stats::Group runs_of(const CellStats& s) {
  if (s.unit == "seeds") return s.seed_means;
  stats::Group g;
  for (const auto& [seed, by_episode] : s.rewards)
    for (const auto& [episode, reward] : by_episode) g.push_back(reward);
  return g;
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

// Numbers stored as text become JSON numbers; anything else stays a string.
json scene_value(const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  return !text.empty() && end && *end == '\0' && std::isfinite(v) ? json(v) : json(text);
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
void collect_curves(const Study& study, const std::vector<CellRow>& cells, ReportData* d) {
  const std::set<int> seeds(study.seeds.begin(), study.seeds.end());
  for (const auto& a : study.artefacts)
    for (const auto& task : a.tasks)
      for (const auto& m : a.methods) {
        auto def = study.methods.find(m);
        if (def == study.methods.end() || def->second.oracle || d->curves[task].count(m)) continue;
        auto& out = d->curves[task][m];
        const MethodDef& md = def->second;
        for (const auto& c : cells) {
          if (c.task != task || !seeds.count(c.seed)) continue;
          const bool train = c.stage == "train" && c.method == m;
          const bool pretrain = c.stage == "pretrain" && !md.recipe.empty() && c.spec.recipe == md.recipe &&
                                c.spec.params == md.recipe_params && c.spec.policy.name == md.plugin;
          if (train || pretrain)
            if (auto curve = curve_of(c)) out.push_back(std::move(*curve));
        }
      }
}

}  // namespace

ReportData collect_report(const Study& study, const ResultsStore& store, const RunPaths* paths) {
  ReportData data;
  data.context = store.first_context();
  // index eval cells by (backend, task, method, setup, seed)
  using Key = std::tuple<std::string, std::string, std::string, std::string, int>;
  std::map<Key, CellRow> evals;
  const std::vector<CellRow> cells = store.cells();
  for (const auto& c : cells) {
    if (c.stage != "eval") continue;
    evals[{c.spec.backend.name, c.task, c.method, c.setup, c.seed}] = c;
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
          std::vector<double> pooled;  // all scored episodes (the sample when there is one seed)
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
                if (e.info.contains("scene") && e.info["scene"].is_object())
                  for (const auto& [k, v] : e.info["scene"].items())
                    x.scene[k] = v.is_string() ? v.get<std::string>() : v.dump();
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
          data.stats[a.name][task][m][setup] = st;
        }
      }
  }
  aggregate(study, &data);
  data.claims = check_claims(study, data);
  collect_curves(study, cells, &data);
  return data;
}

std::vector<std::string> write_report(const Study& study, const ReportData& data, const std::string& dir) {
  fs::create_directories(dir);
  std::vector<std::string> written;
  auto put = [&](const std::string& name, const std::string& content) {
    const std::string path = (fs::path(dir) / name).string();
    write_file_atomic(path, content);
    written.push_back(path);
  };
  const json& ctx = data.context;
  std::ostringstream md, html;
  const std::string title = study.title.empty() ? "EquivBench study " + study.name : study.title;
  const std::string provenance = fmt::format(
      "Study `{}`, profile `{}`, backend `{}`, seeds {}, {} episodes per cell. Revision `{}`, harness {}, host `{}` "
      "({} cores), first run {}.",
      study.name, profile_name(study.profile), study.backend, json(study.seeds).dump(), study.episodes,
      ctx.value("git_revision", "?"), ctx.value("harness_version", "?"), ctx.value("host", "?"), ctx.value("cores", 0),
      ctx.value("date", "?"));
  const std::string reading = fmt::format(
      "Each cell: mean ± std of the final reward, with n and the 95% bootstrap interval of the mean (over seeds, then "
      "episodes within a seed, when the study has several; else over episodes). Best per column in bold (oracle "
      "excluded). Failed or missing episodes are counted; physics failures score 0. An episode succeeds at a reward "
      "of at least {}. The statistics are defined in docs/results.md.",
      num(study.report.success_threshold, 2));
  md << "# " << title << "\n\n" << provenance << "\n\n" << reading << "\n\n";
  auto plain = [](std::string s) {  // the Markdown backticks are not wanted in the HTML
    s.erase(std::remove(s.begin(), s.end(), '`'), s.end());
    return s;
  };
  html << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << html_escape(title)
       << "</title>\n<style>body{font-family:Helvetica,Arial,sans-serif;max-width:1200px;margin:2em auto;padding:0 "
          "1em;color:#222}"
          "table{border-collapse:collapse;margin:1em 0;font-size:13px}th,td{border:1px solid #ccc;padding:4px "
          "8px;text-align:center}"
          "th{background:#f3f3f3}td.m{text-align:left;white-space:nowrap}small{color:#666}.swatch{display:inline-block;"
          "width:10px;"
          "height:10px;margin-right:6px}.gallery{display:flex;flex-wrap:wrap;gap:8px}figure{margin:4px}"
          "figcaption{font-size:11px;color:#444;max-width:256px}</style></head><body>\n";
  html << "<h1>" << html_escape(title) << "</h1>\n<p>" << html_escape(plain(provenance)) << "</p>\n<p>"
       << html_escape(reading) << "</p>\n";
  auto emit = [&](const Table& t) {
    md << to_markdown(t);
    html << to_html(t);
  };

  json tables = json::array();
  json aggregates = json::array();
  for (const auto& a : study.artefacts) {
    const auto rows = rows_of(study, a);
    const auto& by_task = data.stats.at(a.name);
    const std::string heading = a.title.empty() ? a.name : a.title;
    md << "## " << heading << "\n\n";
    html << "<h2>" << html_escape(heading) << "</h2>\n";
    if (a.backend != study.backend) {
      md << "Backend: `" << a.backend << "`.\n\n";
      html << "<p>Backend: " << html_escape(a.backend) << ".</p>\n";
    }
    // the results: column groups tasks, sub-columns setups
    Table results, success;
    results.head = success.head = {"method"};
    for (const auto& task : a.tasks) {
      results.groups.push_back({task, static_cast<int>(a.setups.size())});
      for (const auto& s : a.setups) results.head.push_back(setup_label(s));
    }
    success.groups = results.groups;
    success.head = results.head;
    success.caption = fmt::format(
        "Success rate (final reward at least {}): successes / scored episodes and the Wilson 95% interval, "
        "episodes of every seed pooled.",
        num(study.report.success_threshold, 2));
    for (const auto& m : rows) {
      std::vector<Entry> row{Entry(label_of(study, m))}, srow{Entry(label_of(study, m))};
      for (const auto& task : a.tasks) {
        const auto& by_method = by_task.at(task);
        for (const auto& s : a.setups) {
          const CellStats& st = by_method.at(m).at(s);
          auto best = best_in_column(by_method, rows, s);
          const bool bold = m != "oracle" && st.n > 0 && best && st.mean == *best;
          row.push_back(cell_text(st, bold));
          srow.push_back(st.episodes ? Entry(fmt::format("{}/{} {}", st.successes, st.episodes,
                                                         interval(st.success_lo, st.success_hi)))
                                     : Entry("—"));
          tables.push_back({{"artefact", a.name},
                            {"backend", a.backend},
                            {"task", task},
                            {"method", m},
                            {"setup", s},
                            {"n", st.n},
                            {"unit", st.unit},
                            {"mean", st.n ? json(st.mean) : json(nullptr)},
                            {"std", st.std},
                            {"ci95", st.ci95},
                            {"ci", st.n ? json::array({st.ci_lo, st.ci_hi}) : json(nullptr)},
                            {"success",
                             {{"threshold", study.report.success_threshold},
                              {"successes", st.successes},
                              {"episodes", st.episodes},
                              {"ci", json::array({st.success_lo, st.success_hi})}}},
                            {"episodes", st.episodes},
                            {"failed", st.failed},
                            {"expected", st.expected},
                            {"seed_means", st.seed_means},
                            {"wall_s", st.wall_s}});
        }
      }
      results.rows.push_back(row);
      results.row_colors.push_back(color_of(study, m));
      success.rows.push_back(srow);
    }
    emit(results);
    emit(success);
    // across tasks and setups: IQM and the probability of improvement over EquivAct
    if (data.aggregates.count(a.name)) {
      const auto& agg = data.aggregates.at(a.name);
      Table t;
      t.caption = fmt::format(
          "Across the {} tasks and {} setups: the interquartile mean of the runs (per-seed means, or episodes with "
          "one seed) with a stratified bootstrap 95% interval, and the probability that the method beats EquivAct "
          "on a run of the same task and setup.",
          a.tasks.size(), a.setups.size());
      t.head = {"method", "IQM", "P(method > EquivAct)"};
      for (const auto& m : rows) {
        auto it = agg.find(m);
        if (it == agg.end()) continue;
        const Aggregate& g = it->second;
        t.rows.push_back(
            {Entry(label_of(study, m)), Entry(num(g.iqm) + " " + interval(g.iqm_lo, g.iqm_hi)),
             Entry(g.improvement ? num(*g.improvement, 2) + " " + interval(*g.improvement_lo, *g.improvement_hi)
                                 : "—")});
        t.row_colors.push_back(color_of(study, m));
        json j = {{"artefact", a.name},
                  {"method", m},
                  {"strata", g.strata},
                  {"iqm", g.iqm},
                  {"iqm_ci", {g.iqm_lo, g.iqm_hi}}};
        if (g.improvement) {
          j["improvement_over_equivact"] = *g.improvement;
          j["improvement_ci"] = {*g.improvement_lo, *g.improvement_hi};
        }
        aggregates.push_back(j);
      }
      emit(t);
    }
    // cost: mean wall time per episode, method x task (over setups and seeds)
    Table cost;
    cost.caption = "Wall time per episode (s, policy and simulation):";
    cost.head = {"method"};
    for (const auto& task : a.tasks) cost.head.push_back(task);
    for (const auto& m : rows) {
      std::vector<Entry> row{Entry(label_of(study, m))};
      for (const auto& task : a.tasks) {
        double sum = 0;
        int n = 0;
        for (const auto& [setup, st] : by_task.at(task).at(m))
          if (st.wall_s > 0) {
            sum += st.wall_s;
            ++n;
          }
        row.push_back(Entry(n ? num(sum / n, 2) : "—"));
      }
      cost.rows.push_back(row);
    }
    emit(cost);
    // the paper's numbers beside ours
    if (a.paper.is_object() && !a.paper.empty()) {
      Table paper;
      paper.caption = "The paper's values beside ours (mean and 95% interval):";
      paper.head = {"method", "task", "setup", "paper", "ours"};
      for (auto m = a.paper.begin(); m != a.paper.end(); ++m)
        for (auto t = m.value().begin(); t != m.value().end(); ++t)
          for (auto s = t.value().begin(); s != t.value().end(); ++s) {
            std::string ours = "—";
            if (by_task.count(t.key()) && by_task.at(t.key()).count(m.key()) &&
                by_task.at(t.key()).at(m.key()).count(s.key())) {
              const CellStats& st = by_task.at(t.key()).at(m.key()).at(s.key());
              if (st.n) ours = num(st.mean) + " " + interval(st.ci_lo, st.ci_hi);
            }
            paper.rows.push_back({Entry(label_of(study, m.key())), Entry(t.key()), Entry(setup_label(s.key())),
                                  Entry(num(s.value().get<double>(), 2)), Entry(ours)});
          }
      emit(paper);
    }
    for (const auto& task : a.tasks) {
      const std::string svg = svg_chart(study, a, task, by_task.at(task));
      const std::string name = fmt::format("{}-{}.svg", a.name, task);
      put(name, svg);
      md << fmt::format("![{} {}]({})\n\n", a.name, task, name);
      html << "<figure>" << svg << "</figure>\n";  // inline: the HTML stands alone
    }
  }
  // learning curves, one figure per task
  json curves = json::array();
  bool curves_heading = false;
  for (const auto& [task, by_method] : data.curves) {
    for (const auto& [m, list] : by_method)
      for (const auto& c : list) {
        json series = json::object();
        for (const auto& [name, pts] : c.series) {
          json p = json::array();
          for (const auto& [x, y] : pts) p.push_back({x, y});
          series[name] = p;
        }
        curves.push_back({{"task", task},
                          {"method", m},
                          {"stage", c.stage},
                          {"seed", c.seed},
                          {"cell", c.cell_key},
                          {"series", series}});
      }
    const std::string svg = svg_curves(study, task, by_method);
    if (svg.empty()) continue;
    if (!curves_heading) {
      const std::string intro =
          "Losses as the training cells reported them, and the pre-training's correspondence "
          "accuracy on held-out pairs (measured every 10% of its steps); one line per training cell, coloured by "
          "method. A pre-training "
          "cell shared by several methods is drawn once for each.";
      md << "## Learning curves\n\n" << intro << "\n\n";
      html << "<h2>Learning curves</h2>\n<p>" << html_escape(intro) << "</p>\n";
      curves_heading = true;
    }
    const std::string name = fmt::format("curves-{}.svg", task);
    put(name, svg);
    md << fmt::format("![learning curves {}]({})\n\n", task, name);
    html << "<figure>" << svg << "</figure>\n";
  }
  // rollout videos: the first and the worst episode of each evaluation cell, by task and setup
  json videos = json::array();
  if (!data.videos.empty()) {
    const fs::path vdir = fs::path(dir) / "videos";
    fs::create_directories(vdir);
    std::map<std::pair<std::string, std::string>, std::vector<std::pair<RolloutVideo, std::string>>> gallery;
    for (const auto& v : data.videos) {
      const std::string name = fmt::format("{}-{}-{}-seed{}-episode{}-{}-reward{:.2f}.webm", v.task, v.setup, v.method,
                                           v.seed, v.episode, v.role, v.reward);
      std::error_code ec;
      fs::copy_file(v.source, vdir / name, fs::copy_options::overwrite_existing, ec);
      if (ec) continue;  // a cell whose folder is gone (another results root): no video, no broken link
      written.push_back((vdir / name).string());
      gallery[{v.task, v.setup}].push_back({v, "videos/" + name});
      videos.push_back({{"task", v.task},
                        {"method", v.method},
                        {"setup", v.setup},
                        {"seed", v.seed},
                        {"episode", v.episode},
                        {"role", v.role},
                        {"reward", v.reward},
                        {"file", "videos/" + name}});
    }
    if (!gallery.empty()) {
      const std::string intro =
          "The first and the worst episode of every evaluation cell, as the camera saw them: the observed points, "
          "each end effector as a ring (filled while it grips), the step and the reward in the corner; 5 frames a "
          "second, real time.";
      md << "## Rollout videos\n\n" << intro << "\n\n";
      html << "<h2>Rollout videos</h2>\n<p>" << html_escape(intro) << "</p>\n";
      for (const auto& [where, clips] : gallery) {
        md << "- " << where.first << " " << setup_label(where.second) << ":";
        html << "<h3>" << html_escape(where.first + " " + setup_label(where.second))
             << "</h3>\n<div class=\"gallery\">";
        for (const auto& [v, file] : clips) {
          const std::string caption = fmt::format("{} seed {}, episode {} ({}): reward {:.2f}",
                                                  label_of(study, v.method), v.seed, v.episode, v.role, v.reward);
          md << fmt::format(" [{}]({})", caption, file);
          html << fmt::format(
              "<figure><video src=\"{}\" controls muted loop preload=\"metadata\" width=\"256\"></video>"
              "<figcaption>{}</figcaption></figure>",
              html_escape(file), html_escape(caption));
        }
        md << "\n";
        html << "</div>\n";
      }
      md << "\n";
    }
  }
  // the claims the study's artefacts state (the paper's, in the shipped studies), one by one
  json claims = json::array();
  if (!data.claims.empty()) {
    const std::string intro =
        "The claims the study file states (its artefacts' claims blocks). Each threshold a claim states is tested "
        "one-sided by bootstrap (paired where the methods saw the same scenes); the p-values are Holm-corrected "
        "over every test below, and a claim is supported when each of its tests is, at 0.05.";
    md << "## Claims against this run\n\n" << intro << "\n\n";
    html << "<h2>Claims against this run</h2>\n<p>" << html_escape(intro) << "</p>\n<ul>\n";
    for (const auto& c : data.claims) {
      const std::string text = claim_text(c);
      md << "- " << text << "\n";
      std::string h = html_escape(text);
      for (bool open = true;; open = !open) {  // **x** -> <b>x</b>
        const size_t p = h.find("**");
        if (p == std::string::npos) break;
        h.replace(p, 2, open ? "<b>" : "</b>");
      }
      html << "<li>" << h << "</li>\n";
      json tests = json::array();
      for (const auto& t : c.tests)
        tests.push_back({{"what", t.what},
                         {"side", t.side},
                         {"threshold", t.threshold},
                         {"measured", t.measured},
                         {"effect", t.effect},
                         {"ci", {t.lo, t.hi}},
                         {"paired", t.paired},
                         {"p", t.p},
                         {"p_holm", t.p_holm}});
      claims.push_back({{"claim", c.id},
                        {"statement", c.statement},
                        {"supported", c.supported},
                        {"tests", tests},
                        {"note", c.note}});
    }
    md << "\n";
    html << "</ul>\n";
  }
  html << "</body></html>\n";
  put("report.md", md.str());
  put("report.html", html.str());

  // results.json: a context block with a schema version; readers ignore unknown fields
  json rows = json::array();
  for (const auto& r : data.rows)
    rows.push_back({{"backend", r.backend},
                    {"task", r.task},
                    {"method", r.method},
                    {"setup", r.setup},
                    {"seed", r.seed},
                    {"episodes", r.episodes},
                    {"failed", r.failed},
                    {"mean", r.mean ? json(*r.mean) : json(nullptr)},
                    {"std", r.std},
                    {"wall_s", r.wall_s},
                    {"cell", r.cell_key},
                    {"status", r.status}});
  json episodes = json::array();
  std::set<std::string> scene_keys;
  for (const auto& e : data.episodes) {
    json scene = json::object();
    for (const auto& [k, v] : e.scene) {
      scene[k] = scene_value(v);
      scene_keys.insert(k);
    }
    episodes.push_back({{"backend", e.backend},
                        {"task", e.task},
                        {"method", e.method},
                        {"setup", e.setup},
                        {"seed", e.seed},
                        {"episode", e.episode},
                        {"episode_seed", e.episode_seed},
                        {"reward", e.reward ? json(*e.reward) : json(nullptr)},
                        {"steps", e.steps ? json(*e.steps) : json(nullptr)},
                        {"wall_s", e.wall_s ? json(*e.wall_s) : json(nullptr)},
                        {"failure", e.failure},
                        {"cell", e.cell_key},
                        {"scene", scene}});
  }
  json out = {{"schema_version", 2},
              {"context", ctx},
              {"study",
               {{"name", study.name},
                {"profile", profile_name(study.profile)},
                {"backend", study.backend},
                {"seeds", study.seeds},
                {"episodes", study.episodes},
                {"success_threshold", study.report.success_threshold}}},
              {"rows", rows},
              {"tables", tables},
              {"aggregates", aggregates},
              {"claims", claims},
              {"curves", curves},
              {"videos", videos},
              {"episodes", episodes}};
  put("results.json", out.dump(1) + "\n");

  // results.csv (RFC 4180: CRLF line ends, quoted fields where needed), one row per cell and seed
  std::string csv = "backend,task,method,setup,seed,episodes,failed,mean,std,wall_s,status,cell\r\n";
  for (const auto& r : data.rows)
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{}\r\n", csv_field(r.backend), csv_field(r.task),
                       csv_field(r.method), csv_field(r.setup), r.seed, r.episodes, r.failed,
                       r.mean ? fmt::format("{:.17g}", *r.mean) : "", fmt::format("{:.17g}", r.std),
                       fmt::format("{:.6g}", r.wall_s), csv_field(r.status), r.cell_key);
  put("results.csv", csv);

  // episodes.csv: one row per stored episode; a column per sampled scene value (empty where a task
  // has no such value)
  std::string ecsv = "backend,task,method,setup,seed,episode,episode_seed,reward,steps,wall_s,failure,cell";
  for (const auto& k : scene_keys) ecsv += "," + csv_field("scene_" + k);
  ecsv += "\r\n";
  for (const auto& e : data.episodes) {
    ecsv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{}", csv_field(e.backend), csv_field(e.task),
                        csv_field(e.method), csv_field(e.setup), e.seed, e.episode, e.episode_seed,
                        e.reward ? fmt::format("{:.17g}", *e.reward) : "", e.steps ? std::to_string(*e.steps) : "",
                        e.wall_s ? fmt::format("{:.6g}", *e.wall_s) : "", csv_field(e.failure), e.cell_key);
    for (const auto& k : scene_keys) {
      auto it = e.scene.find(k);
      ecsv += "," + (it == e.scene.end() ? std::string() : csv_field(it->second));
    }
    ecsv += "\r\n";
  }
  put("episodes.csv", ecsv);
  return written;
}

}  // namespace equivbench
