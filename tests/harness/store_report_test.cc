// The results store keeps every episode (failed ones as NULL), and reports are golden-checked and
// parse back to the stored numbers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "plan.h"
#include "plugin_loader.h"
#include "report.h"
#include "report_parts.h"
#include "store.h"
#include "strata.h"
#include "study.h"

namespace fs = std::filesystem;
using namespace equivbench;
using nlohmann::json;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A synthetic store for the fixture study: deterministic rewards, one failed cell, one missing. With
// `yaws`, the episodes record their scene's yaw as the tasks do: 0 in Original and Scale, and in Rot 30,
// 120 and 200 degrees for episodes 0, 1 and 2.
constexpr double kRotYawsDegrees[] = {30, 120, 200};
struct SyntheticResults {
  fs::path dir;
  Study study;
  std::unique_ptr<ResultsStore> store;
  std::map<std::tuple<std::string, std::string, int>, std::vector<double>> rewards;  // (method, setup, seed)

  explicit SyntheticResults(bool yaws = false) {
    dir = fs::temp_directory_path() / ("eb_report_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    PluginRegistry reg;
    reg.scan({FIXTURE_PLUGIN_DIR, MAIN_PLUGIN_DIR});
    study = load_study(std::string(FIXTURE_DIR) + "/studies/fixture.yaml", &reg);
    store = std::make_unique<ResultsStore>((dir / "results.sqlite").string());
    json ctx = {{"git_revision", "0123abcd"},     {"harness_version", "0.1.0"},
                {"host", "golden-host"},          {"cores", 2},
                {"date", "2026-01-01T00:00:00Z"}, {"command", "equivbench run fixture.yaml"}};
    const long long run = store->begin_run(ctx);
    int k = 0;
    for (const std::string method : {"knn", "faulty_ok", "oracle"})
      for (const std::string setup : {"original", "rot", "scale"})
        for (int seed : method == std::string("oracle") ? std::vector<int>{0} : std::vector<int>{0, 1}) {
          ++k;
          if (method == "faulty_ok" && setup == "scale" && seed == 1) continue;  // missing: never ran
          CellRow c;
          c.key = "cell" + std::to_string(k);
          c.stage = "eval";
          c.task = "fixture_reach";
          c.method = method;
          c.setup = setup;
          c.seed = seed;
          c.run_id = run;
          c.spec.stage = Stage::eval;
          c.spec.backend = {"fixture_points", "1.0.0"};
          std::vector<EpisodeRow> eps;
          const bool failed = method == "faulty_ok" && setup == "rot" && seed == 0;
          c.status = failed ? "failed" : "done";
          c.reason = failed ? "crashed: killed by SIGSEGV" : "";
          for (int e = 0; e < 3; ++e) {
            EpisodeRow r;
            r.episode = e;
            if (failed) {
              r.failure = "cell failed: " + c.reason;
            } else {
              const double v = std::fmod(0.37 * k + 0.11 * e + (method == "oracle" ? 0.6 : 0.0), 1.0);
              r.reward = v;
              if (yaws)
                r.info["scene"]["psi"] = setup == "rot" ? fmt::format("{:.17g}", kRotYawsDegrees[e] * M_PI / 180) : "0";
              r.steps = 12;
              r.wall_s = 0.5;
              if (method == "knn") r.info["metrics"]["fixture_measure"] = v / 2;  // a task metric (Task::metrics)
              if (method == "knn" && setup == "scale" && e == 2) {
                r.reward = 0.0;
                r.failure = "physics_failure: fixture";
                r.info.erase("metrics");  // a failed episode measures nothing
              }
              rewards[{method, setup, seed}].push_back(*r.reward);
            }
            eps.push_back(r);
          }
          store->commit_cell(c, eps);
        }
  }
  ~SyntheticResults() { fs::remove_all(dir); }
};

TEST(ResultsStore, CommitReplacesRowsOfTheSameKeyAndKeepsNulls) {
  const fs::path dir = fs::temp_directory_path() / ("eb_store_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  {
    ResultsStore s((dir / "r.sqlite").string());
    CellRow c;
    c.key = "k1";
    c.stage = "eval";
    c.status = "failed";
    c.reason = "boom";
    std::vector<EpisodeRow> eps(3);
    for (int i = 0; i < 3; ++i) eps[i].episode = i;
    s.commit_cell(c, eps);
    s.commit_cell(c, eps);  // again: no duplicates
    EXPECT_EQ(s.count_episode_rows(), 3);
    auto back = s.episodes("k1");
    ASSERT_EQ(back.size(), 3u);
    EXPECT_FALSE(back[0].reward.has_value());
    EXPECT_EQ(s.cell("k1")->reason, "boom");
  }
  ResultsStore reopened((dir / "r.sqlite").string());
  EXPECT_EQ(reopened.cells().size(), 1u);
  fs::remove_all(dir);
}

// A finished EquivAct evaluation cell on Bullet, for the strata tests' hand-made stores.
CellRow done_eval_cell(const std::string& key, const std::string& task, const std::string& setup, int seed) {
  CellRow c;
  c.key = key;
  c.stage = "eval";
  c.status = "done";
  c.task = task;
  c.method = "equivact";
  c.setup = setup;
  c.seed = seed;
  c.spec.stage = Stage::eval;
  c.spec.backend = {"bullet", "1.0.0"};
  return c;
}

// `strata` puts each scored episode in the bin of its scene's ratio and means over seeds, then episodes:
// hand-computed here for two seeds whose episodes alternate long and wide scenes.
TEST(Strata, BinsEpisodesByASceneRatioAndMeansOverSeedsThenEpisodes) {
  const fs::path dir = fs::temp_directory_path() / ("eb_strata_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  {
    ResultsStore s((dir / "r.sqlite").string());
    for (int seed : {0, 1}) {
      const CellRow c = done_eval_cell("eval" + std::to_string(seed), "cloth_fold", "scale", seed);
      std::vector<EpisodeRow> eps;
      for (int e = 0; e < 4; ++e) {
        EpisodeRow r;
        r.episode = e;
        const bool long_y = e % 2 == 0;  // y / x = 1.25 (long along y) or 0.8
        r.info["scene"]["scale_cloth_x"] = long_y ? "1.2" : "1.5";
        r.info["scene"]["scale_cloth_y"] = long_y ? "1.5" : "1.2";
        r.reward = long_y ? 0.1 * (seed + 1) + 0.01 * e : 0.9;
        eps.push_back(r);
      }
      EpisodeRow unscored;  // a failed cell's episode: no reward, not counted
      unscored.episode = 4;
      unscored.info["scene"]["scale_cloth_x"] = "1.0";
      eps.push_back(unscored);
      EpisodeRow no_scene;  // a scored episode whose scene lacks the keys
      no_scene.episode = 5;
      no_scene.reward = 1.0;
      eps.push_back(no_scene);
      s.commit_cell(c, eps);
    }
    const Strata st = strata_of(s, "scale_cloth_y/scale_cloth_x", {0.909, 1.1});
    ASSERT_EQ(st.labels, (std::vector<std::string>{"< 0.909", "[0.909, 1.1)", ">= 1.1"}));
    ASSERT_EQ(st.rows.size(), 2u);  // the middle bin is empty and left out
    EXPECT_EQ(st.rows[0].bin, 0);
    EXPECT_EQ(st.rows[0].episodes, 4);
    EXPECT_EQ(st.rows[0].seeds, 2);
    EXPECT_NEAR(st.rows[0].mean, 0.9, 1e-12);
    EXPECT_EQ(st.rows[1].bin, 2);
    // seed 0: (0.10 + 0.12) / 2 = 0.11; seed 1: (0.20 + 0.22) / 2 = 0.21; mean over seeds 0.16
    EXPECT_NEAR(st.rows[1].mean, 0.16, 1e-12);
    EXPECT_LE(st.rows[1].lo, st.rows[1].mean);
    EXPECT_GE(st.rows[1].hi, st.rows[1].mean);
    EXPECT_EQ(st.without_value, 2);
    EXPECT_NE(strata_text(st).find(">= 1.1"), std::string::npos);
    EXPECT_TRUE(strata_of(s, "scale_cloth_y", {1.0}, "box_close").rows.empty());
    EXPECT_THROW(strata_of(s, "a//b", {1.0}), std::runtime_error);
    EXPECT_THROW(strata_of(s, "scale_cloth_y", {1.1, 0.9}), std::runtime_error);
    EXPECT_THROW(strata_of(s, "scale_cloth_y", {}), std::runtime_error);
  }
  fs::remove_all(dir);
}

// angle:psi reads a yaw in radians as its distance from 0 in degrees, either way round: 10 and 350 deg
// are both 10 from the view, 170 and 190 both 170; hand-binned at 90.
TEST(Strata, AnAngleIsBinnedByItsDistanceFromZeroEitherWay) {
  const fs::path dir = fs::temp_directory_path() / ("eb_strata_angle_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  {
    ResultsStore s((dir / "r.sqlite").string());
    const CellRow c = done_eval_cell("eval_rot", "object_cover", "rot", 0);
    const double degrees[] = {10, 350, 170, 190, 89, 271};
    const double rewards[] = {1.0, 0.8, 0.0, 0.2, 0.6, 0.1};  // 271 deg is 89 from the view
    std::vector<EpisodeRow> eps;
    for (int e = 0; e < 6; ++e) {
      EpisodeRow r;
      r.episode = e;
      r.info["scene"]["psi"] = fmt::format("{:.17g}", degrees[e] * M_PI / 180);
      r.reward = rewards[e];
      eps.push_back(r);
    }
    s.commit_cell(c, eps);
    const Strata st = strata_of(s, "angle:psi", {90});
    ASSERT_EQ(st.rows.size(), 2u);
    EXPECT_EQ(st.rows[0].episodes, 4);  // 10, 350, 89, 271
    EXPECT_NEAR(st.rows[0].mean, (1.0 + 0.8 + 0.6 + 0.1) / 4, 1e-12);
    EXPECT_EQ(st.rows[1].episodes, 2);  // 170, 190
    EXPECT_NEAR(st.rows[1].mean, 0.1, 1e-12);
    EXPECT_EQ(st.without_value, 0);
    EXPECT_THROW(strata_of(s, "angle:psi/psi", {90}), std::runtime_error);
    EXPECT_THROW(strata_of(s, "angle:", {90}), std::runtime_error);
  }
  fs::remove_all(dir);
}

TEST(ResultsStore, RefusesAFileThatIsNotADatabase) {
  const fs::path dir = fs::temp_directory_path() / ("eb_store_bad_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "r.sqlite") << "garbage garbage garbage garbage garbage garbage garbage garbage";
  try {
    ResultsStore s((dir / "r.sqlite").string());
    FAIL() << "opened a garbage file";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "r.sqlite").string()), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(Report, MatchesGoldenFiles) {
  SyntheticResults r;
  const fs::path out = r.dir / "report";
  write_report(r.study, collect_report(r.study, *r.store), out.string());
  const fs::path golden = fs::path(FIXTURE_DIR) / "golden";
  const bool update = std::getenv("EQUIVBENCH_UPDATE_GOLDEN") != nullptr;
  for (const char* name : {"report.md", "report.html", "results.csv", "fig_fixture-fixture_reach.svg"}) {
    std::string got = slurp(out / name);
    // the study file's absolute path differs between machines; nothing else may
    if (update) {
      fs::create_directories(golden);
      std::ofstream(golden / name, std::ios::binary) << got;
      continue;
    }
    ASSERT_TRUE(fs::exists(golden / name))
        << "missing golden file " << (golden / name) << " (regenerate with EQUIVBENCH_UPDATE_GOLDEN=1)";
    EXPECT_EQ(got, slurp(golden / name)) << name << " differs from " << (golden / name);
  }
}

// The report splits the setups that turn the scene at 90 degrees of yaw, each part's mean over seeds of
// the mean over episodes, hand-computed here; Original and Scale turn nothing and get no column.
TEST(Report, SplitsTheSetupsThatTurnTheSceneAt90DegreesOfYaw) {
  SyntheticResults r(true);
  const fs::path out = r.dir / "report";
  write_report(r.study, collect_report(r.study, *r.store), out.string());
  const std::string md = slurp(out / "report.md");
  const size_t table = md.find("split by how far each scene is turned");
  ASSERT_NE(table, std::string::npos) << md;
  const size_t head = md.find("Rot, within 90°", table);
  ASSERT_NE(head, std::string::npos);
  EXPECT_NE(md.find("Rot, beyond 90°", head), std::string::npos);
  const size_t table_end = md.find("\n\n", head);
  EXPECT_EQ(md.substr(table, table_end - table).find("Original"), std::string::npos);
  EXPECT_EQ(md.substr(table, table_end - table).find("Scale"), std::string::npos);
  for (const std::string method : {"knn", "faulty_ok"}) {
    double within = 0, beyond = 0;
    int seeds = 0;
    for (int seed : {0, 1}) {
      auto it = r.rewards.find({method, "rot", seed});
      if (it == r.rewards.end()) continue;            // faulty_ok's seed 0 failed: no scored episode
      within += it->second[0];                        // 30 degrees
      beyond += (it->second[1] + it->second[2]) / 2;  // 120 and 200 (160 from the view)
      ++seeds;
    }
    const size_t row = md.find("| " + report::label_of(r.study, method) + " |", head);
    ASSERT_NE(row, std::string::npos) << method;
    const std::string line = md.substr(row, md.find('\n', row) - row);
    const size_t a = line.find(report::num(within / seeds) + " ["), b = line.find(report::num(beyond / seeds) + " [");
    EXPECT_NE(a, std::string::npos) << line;
    EXPECT_NE(b, std::string::npos) << line;
    EXPECT_LT(a, b) << line;
    EXPECT_NE(line.find(fmt::format("n={}", seeds)), std::string::npos) << line;
    EXPECT_NE(line.find(fmt::format("n={}", 2 * seeds)), std::string::npos) << line;
  }
}

// A study whose demonstrations differ from the defaults says so in the report's head, each difference
// named by its key; the default study's head says nothing of them (the golden files).
TEST(Report, SaysWhereTheDemonstrationsDifferFromTheDefaults) {
  SyntheticResults r;
  r.study.demo_views = 4;
  r.study.demo_noise = 0.06;
  const fs::path out = r.dir / "report";
  write_report(r.study, collect_report(r.study, *r.store), out.string());
  const std::string md = slurp(out / "report.md");
  const std::string head = md.substr(0, md.find("Each cell:"));
  EXPECT_NE(head.find("The demonstrations differ from the defaults (one camera, the expert's sketch, 0.02 m/s): "
                      "recorded by 4 cameras around the scene (`data.demo_views`) and execution noise 0.06 m/s "
                      "(`data.demo_noise`)."),
            std::string::npos)
      << head;
  EXPECT_NE(slurp(out / "report.html").find("recorded by 4 cameras around the scene (<code>data.demo_views</code>)"),
            std::string::npos);
}

// The HTML report renders the Markdown's inline marks: escaped first, then pairs of ** and ` in order; an
// unpaired last mark stays as typed.
TEST(Report, InlineMarkdownBecomesHtml) {
  EXPECT_EQ(report::inline_html("a **b** `c<d>` e"), "a <b>b</b> <code>c&lt;d&gt;</code> e");
  EXPECT_EQ(report::inline_html("**x** and **y**: `z`, `w"), "<b>x</b> and <b>y</b>: <code>z</code>, `w");
  EXPECT_EQ(report::inline_html("no marks & more"), "no marks &amp; more");
}

TEST(Report, JsonAndCsvParseBackToTheStoredNumbers) {
  SyntheticResults r;
  const fs::path out = r.dir / "report";
  write_report(r.study, collect_report(r.study, *r.store), out.string());
  json j = json::parse(slurp(out / "results.json"));
  EXPECT_EQ(j.at("schema_version"), 2);
  EXPECT_EQ(j.at("context").at("git_revision"), "0123abcd");
  int checked = 0;
  for (const auto& row : j.at("rows")) {
    auto it = r.rewards.find({row.at("method"), row.at("setup"), row.at("seed")});
    if (it == r.rewards.end()) {
      EXPECT_TRUE(row.at("mean").is_null()) << row.dump();
      continue;
    }
    double mean = 0;
    for (double v : it->second) mean += v;
    mean /= it->second.size();
    EXPECT_NEAR(row.at("mean").get<double>(), mean, 1e-12) << row.dump();
    ++checked;
  }
  EXPECT_EQ(checked, 13);  // 2 methods x 3 setups x 2 seeds + oracle x 3, less one failed and one missing
  // the missing cell and the failed cell are counted, not dropped
  bool saw_missing = false, saw_failed = false;
  for (const auto& row : j.at("rows")) {
    saw_missing |= row.at("status") == "missing" && row.at("failed") == 3;
    saw_failed |= row.at("status") == "failed" && row.at("failed") == 3;
  }
  EXPECT_TRUE(saw_missing);
  EXPECT_TRUE(saw_failed);

  // CSV: RFC 4180 with CRLF; the means round-trip at full precision
  std::istringstream csv(slurp(out / "results.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "backend,task,method,setup,seed,episodes,failed,mean,std,wall_s,status,cell\r");
  int rows = 0;
  while (std::getline(csv, line)) {
    ASSERT_FALSE(line.empty());
    ASSERT_EQ(line.back(), '\r');
    line.pop_back();
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string field;
    while (std::getline(ss, field, ',')) f.push_back(field);
    if (line.back() == ',') f.push_back("");
    ASSERT_EQ(f.size(), 12u) << line;
    EXPECT_EQ(f[0], "fixture_points");
    auto it = r.rewards.find({f[2], f[3], std::stoi(f[4])});
    if (it != r.rewards.end()) {
      double mean = 0;
      for (double v : it->second) mean += v;
      EXPECT_DOUBLE_EQ(std::stod(f[7]), mean / it->second.size());
    } else {
      EXPECT_EQ(f[7], "");
    }
    ++rows;
  }
  EXPECT_EQ(rows, 15);
}

// A study whose recipe changed, rerun on the same results root, leaves the old cells beside the new ones at
// the same task, method, setup and seed: the report takes the cell the study's plan names, not the other.
TEST(Report, TakesThePlansCellWhereTheStoreHoldsSeveralAtOneCoordinate) {
  SyntheticResults r;
  Plan plan;  // the study as it is now: the synthetic cells
  for (const auto& c : r.store->cells()) {
    Cell planned;
    planned.spec.key = c.key;
    plan.index[c.key] = plan.cells.size();
    plan.cells.push_back(planned);
  }
  // another configuration's cell at knn / original / seed 0 (cell1), recorded after the plan's
  CellRow other = *r.store->cell("cell1");
  other.key = "zz_other_recipe";
  std::vector<EpisodeRow> eps(3);
  for (int e = 0; e < 3; ++e) {
    eps[e].episode = e;
    eps[e].reward = 0.0;
  }
  r.store->commit_cell(other, eps);
  const auto first_reward = [](const ReportData& d) {
    return d.stats.at("fig_fixture").at("fixture_reach").at("knn").at("original").rewards.at(0).at(0);
  };
  EXPECT_DOUBLE_EQ(first_reward(collect_report(r.study, *r.store, nullptr, &plan)),
                   r.rewards.at({"knn", "original", 0}).front());
}

TEST(Report, StatisticsUseSeedsWhenThereAreSeveral) {
  SyntheticResults r;
  ReportData d = collect_report(r.study, *r.store);
  const CellStats& st = d.stats.at("fig_fixture").at("fixture_reach").at("knn").at("original");
  EXPECT_EQ(st.unit, "seeds");
  ASSERT_EQ(st.n, 2);
  double m0 = 0, m1 = 0;
  for (double v : r.rewards.at({"knn", "original", 0})) m0 += v / 3;
  for (double v : r.rewards.at({"knn", "original", 1})) m1 += v / 3;
  EXPECT_NEAR(st.mean, (m0 + m1) / 2, 1e-12);
  EXPECT_NEAR(st.std, std::abs(m0 - m1) / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(st.ci95, 12.706 * st.std / std::sqrt(2.0), 1e-9);
  const CellStats& failed = d.stats.at("fig_fixture").at("fixture_reach").at("knn").at("scale");
  EXPECT_EQ(failed.failed, 2);  // one physics failure per seed, scored 0 and counted
  EXPECT_EQ(csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_DOUBLE_EQ(t95(1), 12.706);
  EXPECT_DOUBLE_EQ(t95(1000), 1.96);
}

TEST(Report, TaskMetricsAreSummarisedAsTheRewardIsWithFailuresCountedZero) {
  SyntheticResults r;
  ReportData d = collect_report(r.study, *r.store);
  const auto& knn = d.stats.at("fig_fixture").at("fixture_reach").at("knn");
  // two seeds: the mean of the seed means of reward / 2
  const MetricStats& m = knn.at("original").metrics.at("fixture_measure");
  double m0 = 0, m1 = 0;
  for (double v : r.rewards.at({"knn", "original", 0})) m0 += v / 2 / 3;
  for (double v : r.rewards.at({"knn", "original", 1})) m1 += v / 2 / 3;
  EXPECT_NEAR(m.mean, (m0 + m1) / 2, 1e-12);
  EXPECT_EQ(m.episodes, 6);
  EXPECT_LE(m.ci_lo, m.mean);
  EXPECT_GE(m.ci_hi, m.mean);
  // the physics failure of episode 2 counts 0, as its reward does
  const MetricStats& f = knn.at("scale").metrics.at("fixture_measure");
  EXPECT_EQ(f.values.at(0).at(2), 0.0);
  EXPECT_EQ(f.episodes, 6);
  // methods whose episodes recorded none have none
  EXPECT_TRUE(d.stats.at("fig_fixture").at("fixture_reach").at("oracle").at("original").metrics.empty());
  // exported per episode, and as a table of the report
  const fs::path out = r.dir / "report";
  write_report(r.study, d, out.string());
  const std::string csv = slurp(out / "episodes.csv");
  EXPECT_NE(csv.find(",metric_fixture_measure\r\n"), std::string::npos) << csv.substr(0, 300);
  const std::string md = slurp(out / "report.md");
  EXPECT_NE(md.find("Task metric `fixture_measure`"), std::string::npos);
  const json results = json::parse(slurp(out / "results.json"));
  bool found = false;
  for (const auto& e : results.at("episodes"))
    found |= e.at("method") == "knn" && e.at("metrics").contains("fixture_measure");
  EXPECT_TRUE(found);
}

TEST(Report, IntervalsStayInsideTheRewardRangeAndSuccessesAreCounted) {
  SyntheticResults r;
  ReportData d = collect_report(r.study, *r.store);
  int cells = 0;
  for (const auto& [task, by_method] : d.stats.at("fig_fixture"))
    for (const auto& [method, by_setup] : by_method)
      for (const auto& [setup, st] : by_setup) {
        if (!st.n) continue;
        ++cells;
        EXPECT_LE(0.0, st.ci_lo) << method << " " << setup;
        EXPECT_LE(st.ci_lo, st.mean) << method << " " << setup;
        EXPECT_LE(st.mean, st.ci_hi) << method << " " << setup;
        EXPECT_LE(st.ci_hi, 1.0) << method << " " << setup;
        int successes = 0, scored = 0;
        for (const auto& [seed, by_episode] : st.rewards)
          for (const auto& [episode, reward] : by_episode) {
            successes += reward >= r.study.report.success_threshold;
            ++scored;
          }
        EXPECT_EQ(st.successes, successes);
        EXPECT_EQ(st.episodes, scored);
        EXPECT_LE(st.success_lo, static_cast<double>(successes) / scored);
        EXPECT_GE(st.success_hi, static_cast<double>(successes) / scored);
      }
  EXPECT_EQ(cells, 9);
  // one exported row per stored episode of the study's cells, failed ones included with no reward
  size_t stored = 0;
  for (const auto& c : r.store->cells())
    if (c.stage == "eval") stored += r.store->episodes(c.key).size();
  EXPECT_EQ(d.episodes.size(), stored);
  EXPECT_TRUE(std::any_of(d.episodes.begin(), d.episodes.end(), [](const EpisodeExport& e) { return !e.reward; }));
  // the same episode index is the same scene for every method and seed
  for (const auto& a : d.episodes)
    for (const auto& b : d.episodes)
      if (a.setup == b.setup && a.episode == b.episode) {
        EXPECT_EQ(a.episode_seed, b.episode_seed);
      }
}

}  // namespace

namespace {

// A cell of 10 episodes of one seed around `level`, the same small scene effect in every cell.
CellStats cell_around(double level) {
  CellStats s;
  s.unit = "episodes";
  for (int i = 0; i < 10; ++i) s.rewards[0][i] = std::clamp(level + 0.02 * ((i % 5) - 2), 0.0, 1.0);
  s.n = s.episodes = 10;
  double sum = 0;
  for (const auto& [i, r] : s.rewards[0]) sum += r;
  s.mean = sum / 10;
  return s;
}

// Fig. 5 as the paper reports it: everyone good in Original; PointNet falls under every shift, with
// or without augmentation; PointContrast holds under Rot only; EquivAct holds everywhere.
ReportData paper_like_fig5() {
  ReportData d;
  for (const std::string task : {"cloth_fold", "object_cover", "box_close"})
    for (const std::string setup : {"original", "rot", "scale", "rot_scale"}) {
      const bool shifted = setup != "original";
      auto& t = d.stats["fig5"][task];
      t["equivact"][setup] = cell_around(0.9);
      t["pointnet_bc"][setup] = cell_around(shifted ? 0.3 : 0.9);
      t["pointnet_bc_aug"][setup] = cell_around(shifted ? 0.5 : 0.9);
      t["pointcontrast_bc"][setup] = cell_around(setup == "original" || setup == "rot" ? 0.9 : 0.4);
      t["pointcontrast_aug_bc"][setup] = cell_around(0.85);
    }
  return d;
}

}  // namespace

// The paper's claims as the shipped Fig. 5 study states them, on data shaped like the paper's figure.
TEST(Report, ClaimsArePairedHolmCorrectedTestsOfTheirStatedThresholds) {
  const Study study = load_study((fs::path(PROJECT_SOURCE_DIR) / "studies" / "fig5-baselines.yaml").string(), nullptr);
  ReportData d = paper_like_fig5();
  std::vector<Claim> claims = report::check_claims(study, d);
  ASSERT_EQ(claims.size(), 4u);  // (a)-(d): there is no fig6 here
  for (const auto& c : claims) {
    EXPECT_TRUE(c.supported) << report::claim_text(c);
    for (const auto& t : c.tests) {
      EXPECT_TRUE(t.measured) << t.what;
      EXPECT_GE(t.p_holm, t.p) << t.what;
      EXPECT_LE(t.lo, t.effect) << t.what;
      EXPECT_GE(t.hi, t.effect) << t.what;
    }
  }
  // the comparison with EquivAct in the same setup is paired: same scenes, so the scene effect cancels
  const ClaimTest& aug = claims[1].tests[3];
  EXPECT_TRUE(aug.paired);
  EXPECT_NEAR(aug.effect, -0.4, 1e-9);
  EXPECT_NEAR(aug.lo, -0.4, 1e-9);  // every per-episode difference is exactly -0.4
  EXPECT_NEAR(aug.hi, -0.4, 1e-9);
  // EquivAct losing 0.3 under Rot in one task: the mean over tasks drops 0.1, the claim is no longer shown
  d.stats["fig5"]["box_close"]["equivact"]["rot"] = cell_around(0.6);
  claims = report::check_claims(study, d);
  EXPECT_FALSE(claims[3].supported) << report::claim_text(claims[3]);
  EXPECT_NE(report::claim_text(claims[3]).find("**not supported**"), std::string::npos);
  EXPECT_TRUE(claims[0].supported);
  // no data is never support
  d.stats["fig5"]["cloth_fold"].erase("pointcontrast_bc");
  d.stats["fig5"]["object_cover"].erase("pointcontrast_bc");
  d.stats["fig5"]["box_close"].erase("pointcontrast_bc");
  claims = report::check_claims(study, d);
  EXPECT_FALSE(claims[2].supported);
  EXPECT_FALSE(claims[2].tests[0].measured);
}
