// The machine-readable files of a report, results.json, results.csv and episodes.csv (docs/results.md,
// section of that name), all built from the same ReportData as report.md and report.html.
#include <fmt/format.h>

#include <set>

#include "report_parts.h"

using nlohmann::json;

namespace equivbench {

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

namespace report {

namespace {

// Numbers stored as text become JSON numbers; anything else stays a string.
json scene_value(const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  return !text.empty() && end && *end == '\0' && std::isfinite(v) ? json(v) : json(text);
}

json cell_json(const Study& study, const Artefact& a, const std::string& task, const std::string& m,
               const std::string& s, const CellStats& st) {
  json metrics = json::object();
  for (const auto& [name, ms] : st.metrics)
    metrics[name] = {{"mean", ms.mean}, {"ci", json::array({ms.ci_lo, ms.ci_hi})}, {"episodes", ms.episodes}};
  return {{"artefact", a.name},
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
          {"wall_s", st.wall_s},
          {"metrics", metrics}};
}

// every cell of every artefact, in the order of the report's tables
json tables_json(const Study& study, const ReportData& data) {
  json tables = json::array();
  for (const auto& a : study.artefacts) {
    const auto& by_task = data.stats.at(a.name);
    for (const auto& m : rows_of(study, a))
      for (const auto& task : a.tasks)
        for (const auto& s : a.setups) tables.push_back(cell_json(study, a, task, m, s, by_task.at(task).at(m).at(s)));
  }
  return tables;
}

json aggregates_json(const Study& study, const ReportData& data) {
  json aggregates = json::array();
  for (const auto& a : study.artefacts) {
    if (!data.aggregates.count(a.name)) continue;
    const auto& agg = data.aggregates.at(a.name);
    for (const auto& m : rows_of(study, a)) {
      auto it = agg.find(m);
      if (it == agg.end()) continue;
      const Aggregate& g = it->second;
      json j = {
          {"artefact", a.name}, {"method", m}, {"strata", g.strata}, {"iqm", g.iqm}, {"iqm_ci", {g.iqm_lo, g.iqm_hi}}};
      if (g.improvement) {
        j["improvement_over_equivact"] = *g.improvement;
        j["improvement_ci"] = {*g.improvement_lo, *g.improvement_hi};
      }
      aggregates.push_back(j);
    }
  }
  return aggregates;
}

json claims_json(const ReportData& data) {
  json claims = json::array();
  for (const auto& c : data.claims) {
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
    claims.push_back(
        {{"claim", c.id}, {"statement", c.statement}, {"supported", c.supported}, {"tests", tests}, {"note", c.note}});
  }
  return claims;
}

json curves_json(const ReportData& data) {
  json curves = json::array();
  for (const auto& [task, by_method] : data.curves)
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
  return curves;
}

}  // namespace

std::string results_json(const Study& study, const ReportData& data, const std::vector<CopiedVideo>& videos) {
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
  for (const auto& e : data.episodes) {
    json scene = json::object();
    for (const auto& [k, v] : e.scene) scene[k] = scene_value(v);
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
                        {"scene", scene},
                        {"metrics", e.metrics}});
  }
  json video_list = json::array();
  for (const auto& [v, file] : videos)
    video_list.push_back({{"task", v.task},
                          {"method", v.method},
                          {"setup", v.setup},
                          {"seed", v.seed},
                          {"episode", v.episode},
                          {"role", v.role},
                          {"reward", v.reward},
                          {"file", file}});
  // a context block with a schema version; readers ignore unknown fields
  const json out = {{"schema_version", 2},
                    {"context", data.context},
                    {"study",
                     {{"name", study.name},
                      {"profile", profile_name(study.profile)},
                      {"backend", study.backend},
                      {"seeds", study.seeds},
                      {"episodes", study.episodes},
                      {"success_threshold", study.report.success_threshold}}},
                    {"rows", rows},
                    {"tables", tables_json(study, data)},
                    {"aggregates", aggregates_json(study, data)},
                    {"claims", claims_json(data)},
                    {"curves", curves_json(data)},
                    {"videos", video_list},
                    {"episodes", episodes}};
  return out.dump(1) + "\n";
}

// RFC 4180: CRLF line ends, quoted fields where needed; one row per cell and seed
std::string results_csv(const ReportData& data) {
  std::string csv = "backend,task,method,setup,seed,episodes,failed,mean,std,wall_s,status,cell\r\n";
  for (const auto& r : data.rows)
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{}\r\n", csv_field(r.backend), csv_field(r.task),
                       csv_field(r.method), csv_field(r.setup), r.seed, r.episodes, r.failed,
                       r.mean ? fmt::format("{:.17g}", *r.mean) : "", fmt::format("{:.17g}", r.std),
                       fmt::format("{:.6g}", r.wall_s), csv_field(r.status), r.cell_key);
  return csv;
}

// one row per stored episode; a column per sampled scene value and per task metric (empty where a task
// has no such value, or the episode failed)
std::string episodes_csv(const ReportData& data) {
  std::set<std::string> scene_keys, metric_keys;
  for (const auto& e : data.episodes) {
    for (const auto& kv : e.scene) scene_keys.insert(kv.first);
    for (const auto& kv : e.metrics) metric_keys.insert(kv.first);
  }
  std::string ecsv = "backend,task,method,setup,seed,episode,episode_seed,reward,steps,wall_s,failure,cell";
  for (const auto& k : scene_keys) {
    ecsv += ',';
    ecsv += csv_field("scene_" + k);
  }
  for (const auto& k : metric_keys) {
    ecsv += ',';
    ecsv += csv_field("metric_" + k);
  }
  ecsv += "\r\n";
  for (const auto& e : data.episodes) {
    ecsv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{}", csv_field(e.backend), csv_field(e.task),
                        csv_field(e.method), csv_field(e.setup), e.seed, e.episode, e.episode_seed,
                        e.reward ? fmt::format("{:.17g}", *e.reward) : "", e.steps ? std::to_string(*e.steps) : "",
                        e.wall_s ? fmt::format("{:.6g}", *e.wall_s) : "", csv_field(e.failure), e.cell_key);
    for (const auto& k : scene_keys) {
      ecsv += ',';  // appended in two steps: GCC 12 misreads "," + string here (a -Wrestrict false positive)
      if (auto it = e.scene.find(k); it != e.scene.end()) ecsv += csv_field(it->second);
    }
    for (const auto& k : metric_keys) {
      ecsv += ',';
      if (auto it = e.metrics.find(k); it != e.metrics.end()) ecsv += fmt::format("{:.17g}", it->second);
    }
    ecsv += "\r\n";
  }
  return ecsv;
}

}  // namespace report

}  // namespace equivbench
