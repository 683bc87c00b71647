// Renders a report: report.md and report.html from one table model (report_parts.h), the figures, the
// video gallery and the claims; the machine-readable files are report_export.cc.
#include "report.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "atomic_file.h"
#include "report_parts.h"
#include "strata.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace equivbench {

namespace {

using namespace report;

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

// report.md and report.html, written side by side so that the two cannot disagree
struct Page {
  std::ostringstream md, html;
  void emit(const Table& t) {
    md << to_markdown(t);
    html << to_html(t);
  }
  void section(const std::string& heading, const std::string& intro = "") {
    md << "## " << heading << "\n\n";
    html << "<h2>" << html_escape(heading) << "</h2>\n";
    if (intro.empty()) return;
    md << intro << "\n\n";
    html << "<p>" << inline_html(intro) << "</p>\n";
  }
};

// The files of one report folder, each written atomically and listed.
struct Files {
  std::string dir;
  std::vector<std::string> written;
  void put(const std::string& name, const std::string& content) {
    const std::string path = (fs::path(dir) / name).string();
    write_file_atomic(path, content);
    written.push_back(path);
  }
};

void write_head(const Study& study, const ReportData& data, Page& page) {
  const json& ctx = data.context;
  const std::string title = study.title.empty() ? "EquivBench study " + study.name : study.title;
  std::string provenance = fmt::format(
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
  // the demonstrations' protocol, said only where the study departs from the defaults (the paper's one
  // camera, the expert's sketch, its noise), so that such a report cannot pass for one of the defaults'
  std::vector<std::string> departures;
  if (study.demo_views != 1)
    departures.push_back(fmt::format("recorded by {} cameras around the scene (`data.demo_views`)", study.demo_views));
  if (study.demos_to_horizon) departures.push_back("recorded to the task's horizon (`data.demo_length`)");
  if (study.demo_noise != kDemoExecutionNoise)
    departures.push_back(fmt::format("execution noise {} m/s (`data.demo_noise`)", study.demo_noise));
  if (!departures.empty()) {
    provenance +=
        fmt::format(" The demonstrations differ from the defaults (one camera, the expert's sketch, {} m/s): {}.",
                    kDemoExecutionNoise, english_list(departures));
  }
  page.md << "# " << title << "\n\n" << provenance << "\n\n" << reading << "\n\n";
  page.html
      << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << html_escape(title)
      << "</title>\n<style>body{font-family:Helvetica,Arial,sans-serif;max-width:1200px;margin:2em auto;padding:0 "
         "1em;color:#222}"
         "table{border-collapse:collapse;margin:1em 0;font-size:13px}th,td{border:1px solid #ccc;padding:4px "
         "8px;text-align:center}"
         "th{background:#f3f3f3}td.m{text-align:left;white-space:nowrap}small{color:#666}.swatch{display:inline-"
         "block;"
         "width:10px;"
         "height:10px;margin-right:6px}.gallery{display:flex;flex-wrap:wrap;gap:8px}figure{margin:4px}"
         "figcaption{font-size:11px;color:#444;max-width:256px}</style></head><body>\n";
  page.html << "<h1>" << html_escape(title) << "</h1>\n<p>" << inline_html(provenance) << "</p>\n<p>"
            << inline_html(reading) << "</p>\n";
}

// One table per task metric the artefact's cells recorded (Task::metrics: Table I's flaps_closed and
// top_covered), over the tasks that have it.
void write_task_metrics(const Study& study, const Artefact& a,
                        const std::map<std::string, std::map<std::string, std::map<std::string, CellStats>>>& by_task,
                        const std::vector<std::string>& rows, Page& page) {
  std::map<std::string, std::vector<std::string>> tasks_of;  // metric -> tasks with it
  for (const auto& task : a.tasks) {
    std::set<std::string> names;
    for (const auto& [m, by_setup] : by_task.at(task))
      for (const auto& [setup, st] : by_setup)
        for (const auto& [name, ms] : st.metrics) names.insert(name);
    for (const auto& name : names) tasks_of[name].push_back(task);
  }
  for (const auto& [name, tasks] : tasks_of) {
    Table t;
    t.caption = fmt::format(
        "Task metric `{}` (docs/tasks.md): mean and 95% bootstrap interval, failed episodes counted 0.", name);
    t.head = {"method"};
    for (const auto& task : tasks) {
      t.groups.push_back({task, static_cast<int>(a.setups.size())});
      for (const auto& s : a.setups) t.head.push_back(setup_label(s));
    }
    for (const auto& m : rows) {
      std::vector<Entry> row{Entry(label_of(study, m))};
      for (const auto& task : tasks)
        for (const auto& s : a.setups) {
          const auto& metrics = by_task.at(task).at(m).at(s).metrics;
          auto it = metrics.find(name);
          row.push_back(it == metrics.end() || it->second.episodes == 0
                            ? Entry("—")
                            : Entry(num(it->second.mean) + " " + interval(it->second.ci_lo, it->second.ci_hi)));
        }
      t.rows.push_back(row);
      t.row_colors.push_back(color_of(study, m));
    }
    page.emit(t);
  }
}

// The setups that turn the scene (some scored scene beyond 90 degrees of the demonstrations' yaw), each split
// at 90 degrees: a Rot setup's mean is mostly the share of its scenes the policies hold, those within 90
// degrees (the fidelity investigation, H44), which a draw of ten scenes sets as much as the training does.
void write_yaw_split(const Study& study, const ReportData& data, const Artefact& a,
                     const std::vector<std::string>& rows, Page& page) {
  const std::set<std::string> tasks(a.tasks.begin(), a.tasks.end()), methods(rows.begin(), rows.end()),
      setups(a.setups.begin(), a.setups.end());
  std::vector<StrataEpisode> episodes;
  for (const auto& e : data.episodes)
    if (e.reward && e.backend == a.backend && tasks.count(e.task) && methods.count(e.method) && setups.count(e.setup))
      episodes.push_back({e.backend, e.task, e.method, e.setup, e.seed, *e.reward, e.scene});
  const Strata st = strata_of(episodes, "angle:psi", {90});
  std::map<std::tuple<std::string, std::string, std::string, int>, const StratumRow*> at;  // task, method, setup, bin
  std::map<std::string, std::set<std::string>> turned;  // task -> its setups with a scene beyond 90 degrees
  for (const auto& r : st.rows) {
    at[{r.task, r.method, r.setup, r.bin}] = &r;
    if (r.bin == 1) turned[r.task].insert(r.setup);
  }
  if (turned.empty()) return;
  Table t;
  t.caption =
      "The setups that turn the scene, split by how far each scene is turned from the demonstrations' view (the yaw's "
      "distance from 0, in degrees): mean final reward with its 95% bootstrap interval (seeds, then episodes) and the "
      "scored episodes. A setup's mean mixes the two in the proportions its draw gave; `equivbench strata --by "
      "angle:psi` splits any store finer.";
  t.head = {"method"};
  std::vector<std::pair<std::string, std::string>> columns;  // (task, setup)
  for (const auto& task : a.tasks) {
    std::vector<std::string> list;
    for (const auto& s : a.setups)  // in the artefact's order
      if (turned.count(task) && turned[task].count(s)) list.push_back(s);
    if (list.empty()) continue;
    t.groups.push_back({task, static_cast<int>(2 * list.size())});
    for (const auto& s : list) {
      columns.push_back({task, s});
      t.head.push_back(setup_label(s) + ", within 90°");
      t.head.push_back(setup_label(s) + ", beyond 90°");
    }
  }
  for (const auto& m : rows) {
    std::vector<Entry> row{Entry(label_of(study, m))};
    bool any = false;
    for (const auto& [task, setup] : columns)
      for (int bin : {0, 1}) {
        auto it = at.find({task, m, setup, bin});
        if (it == at.end()) {
          row.push_back(Entry("—"));
          continue;
        }
        any = true;
        const StratumRow& r = *it->second;
        row.push_back(
            Entry(fmt::format("{} {} <sub>n={}</sub>", num(r.mean), interval(r.lo, r.hi), r.episodes),
                  fmt::format("{} {}<br><small>n={}</small>", num(r.mean), interval(r.lo, r.hi), r.episodes)));
      }
    if (!any) continue;
    t.rows.push_back(row);
    t.row_colors.push_back(color_of(study, m));
  }
  page.emit(t);
}

// One artefact: its results and success tables, the task metrics, the aggregates, the cost, the paper's
// numbers and a bar chart per task.
void write_artefact(const Study& study, const ReportData& data, const Artefact& a, Page& page, Files& files) {
  const auto rows = rows_of(study, a);
  const auto& by_task = data.stats.at(a.name);
  const std::string heading = a.title.empty() ? a.name : a.title;
  page.section(heading);
  if (a.backend != study.backend) {
    page.md << "Backend: `" << a.backend << "`.\n\n";
    page.html << "<p>Backend: " << html_escape(a.backend) << ".</p>\n";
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
      }
    }
    results.rows.push_back(row);
    results.row_colors.push_back(color_of(study, m));
    success.rows.push_back(srow);
  }
  page.emit(results);
  page.emit(success);
  write_task_metrics(study, a, by_task, rows, page);
  write_yaw_split(study, data, a, rows, page);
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
           Entry(g.improvement ? num(*g.improvement, 2) + " " + interval(*g.improvement_lo, *g.improvement_hi) : "—")});
      t.row_colors.push_back(color_of(study, m));
    }
    page.emit(t);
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
  page.emit(cost);
  // the paper's numbers beside ours
  if (a.paper.is_object() && !a.paper.empty()) {
    Table paper;
    paper.caption = "The paper's values beside ours (mean and 95% interval):";
    paper.head = {"method", "task", "setup", "paper", "ours", "ours, task metric"};
    for (auto m = a.paper.begin(); m != a.paper.end(); ++m)
      for (auto t = m.value().begin(); t != m.value().end(); ++t)
        for (auto s = t.value().begin(); s != t.value().end(); ++s) {
          std::string ours = "—", metric = "—";
          if (by_task.count(t.key()) && by_task.at(t.key()).count(m.key()) &&
              by_task.at(t.key()).at(m.key()).count(s.key())) {
            const CellStats& st = by_task.at(t.key()).at(m.key()).at(s.key());
            if (st.n) ours = num(st.mean) + " " + interval(st.ci_lo, st.ci_hi);
            for (const auto& [name, ms] : st.metrics)
              metric =
                  (metric == "—" ? "" : metric + "; ") + name + " " + num(ms.mean) + " " + interval(ms.ci_lo, ms.ci_hi);
          }
          paper.rows.push_back({Entry(label_of(study, m.key())), Entry(t.key()), Entry(setup_label(s.key())),
                                Entry(num(s.value().get<double>(), 2)), Entry(ours), Entry(metric)});
        }
    page.emit(paper);
  }
  for (const auto& task : a.tasks) {
    const std::string svg = svg_chart(study, a, task, by_task.at(task));
    const std::string name = fmt::format("{}-{}.svg", a.name, task);
    files.put(name, svg);
    page.md << fmt::format("![{} {}]({})\n\n", a.name, task, name);
    page.html << "<figure>" << svg << "</figure>\n";  // inline: the HTML stands alone
  }
}

// Learning curves, one figure per task.
void write_curves(const Study& study, const ReportData& data, Page& page, Files& files) {
  bool curves_heading = false;
  for (const auto& [task, by_method] : data.curves) {
    const std::string svg = svg_curves(study, task, by_method);
    if (svg.empty()) continue;
    if (!curves_heading) {
      const std::string intro =
          "Losses as the training cells reported them, and the pre-training's correspondence "
          "accuracy on held-out pairs (measured every 10% of its steps); one line per training cell, coloured by "
          "method. A pre-training "
          "cell shared by several methods is drawn once for each.";
      page.section("Learning curves", intro);
      curves_heading = true;
    }
    const std::string name = fmt::format("curves-{}.svg", task);
    files.put(name, svg);
    page.md << fmt::format("![learning curves {}]({})\n\n", task, name);
    page.html << "<figure>" << svg << "</figure>\n";
  }
}

// Rollout videos: the first and the worst episode of each evaluation cell, by task and setup, copied into
// videos/; returns the copies.
std::vector<CopiedVideo> write_videos(const Study& study, const ReportData& data, Page& page, Files& files) {
  std::vector<CopiedVideo> copied;
  if (!data.videos.empty()) {
    const fs::path vdir = fs::path(files.dir) / "videos";
    fs::create_directories(vdir);
    std::map<std::pair<std::string, std::string>, std::vector<std::pair<RolloutVideo, std::string>>> gallery;
    for (const auto& v : data.videos) {
      const std::string name = fmt::format("{}-{}-{}-seed{}-episode{}-{}-reward{:.2f}.webm", v.task, v.setup, v.method,
                                           v.seed, v.episode, v.role, v.reward);
      std::error_code ec;
      fs::copy_file(v.source, vdir / name, fs::copy_options::overwrite_existing, ec);
      if (ec) continue;  // a cell whose folder is gone (another results root): no video, no broken link
      files.written.push_back((vdir / name).string());
      gallery[{v.task, v.setup}].push_back({v, "videos/" + name});
      copied.push_back({v, "videos/" + name});
    }
    if (!gallery.empty()) {
      const std::string intro =
          "The first and the worst episode of every evaluation cell, as the camera saw them: the observed points, "
          "each end effector as a ring (filled while it grips), the step and the reward in the corner; 5 frames a "
          "second, real time.";
      page.section("Rollout videos", intro);
      for (const auto& [where, clips] : gallery) {
        page.md << "- " << where.first << " " << setup_label(where.second) << ":";
        page.html << "<h3>" << html_escape(where.first + " " + setup_label(where.second))
                  << "</h3>\n<div class=\"gallery\">";
        for (const auto& [v, file] : clips) {
          const std::string caption = fmt::format("{} seed {}, episode {} ({}): reward {:.2f}",
                                                  label_of(study, v.method), v.seed, v.episode, v.role, v.reward);
          page.md << fmt::format(" [{}]({})", caption, file);
          page.html << fmt::format(
              "<figure><video src=\"{}\" controls muted loop preload=\"metadata\" width=\"256\"></video>"
              "<figcaption>{}</figcaption></figure>",
              html_escape(file), html_escape(caption));
        }
        page.md << "\n";
        page.html << "</div>\n";
      }
      page.md << "\n";
    }
  }
  return copied;
}

// The claims the study's artefacts state, one by one, against this run.
void write_claims(const ReportData& data, Page& page) {
  if (!data.claims.empty()) {
    const std::string intro =
        "The claims the study file states (its artefacts' claims blocks). Each threshold a claim states is tested "
        "one-sided by bootstrap (paired where the methods saw the same scenes); the p-values are Holm-corrected "
        "over every test below, and a claim is supported when each of its tests is, at 0.05.";
    page.section("Claims against this run", intro);
    page.html << "<ul>\n";
    for (const auto& c : data.claims) {
      const std::string text = claim_text(c);
      page.md << "- " << text << "\n";
      page.html << "<li>" << inline_html(text) << "</li>\n";
    }
    page.md << "\n";
    page.html << "</ul>\n";
  }
}

}  // namespace

std::vector<std::string> write_report(const Study& study, const ReportData& data, const std::string& dir) {
  fs::create_directories(dir);
  Files files{dir, {}};
  Page page;
  write_head(study, data, page);
  for (const auto& a : study.artefacts) write_artefact(study, data, a, page, files);
  write_curves(study, data, page, files);
  const std::vector<CopiedVideo> videos = write_videos(study, data, page, files);
  write_claims(data, page);
  page.html << "</body></html>\n";
  files.put("report.md", page.md.str());
  files.put("report.html", page.html.str());
  files.put("results.json", results_json(study, data, videos));
  files.put("results.csv", results_csv(data));
  files.put("episodes.csv", episodes_csv(data));
  return files.written;
}

}  // namespace equivbench
