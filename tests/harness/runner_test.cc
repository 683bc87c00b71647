// The runner end to end, through the real `equivbench` command and child processes: a faulty
// plugin fails only its cell, a killed run resumes to the same results, a finished run does no work.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "exit_status.h"
#include "plugin_loader.h"
#include "store.h"

namespace fs = std::filesystem;
using namespace equivbench;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A CSV text with one named column removed.
std::string without_column(const std::string& csv, const std::string& name) {
  std::istringstream in(csv);
  std::string line, out;
  int drop = -1;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string field;
    while (std::getline(ss, field, ',')) f.push_back(field);
    if (drop < 0)
      for (size_t i = 0; i < f.size(); ++i)
        if (f[i] == name) drop = static_cast<int>(i);
    for (size_t i = 0; i < f.size(); ++i)
      if (static_cast<int>(i) != drop) out += f[i] + ",";
    out += "\n";
  }
  return out;
}

class Runner : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("eb_runner_" + std::to_string(::getpid()) + "_" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  // Starts `equivbench ARGS` with the fixture plugins on the path; output to `log`.
  pid_t spawn(const std::vector<std::string>& args, const fs::path& log, const std::string& delay_ms = "") {
    std::vector<std::pair<std::string, std::string>> env;
    if (!delay_ms.empty()) env.emplace_back("EQUIVBENCH_TEST_CELL_DELAY_MS", delay_ms);
    return start(EQUIVBENCH_EXE, args, log, env);
  }
  // Runs a shell script (a Slurm job script) the same way, with extra environment variables.
  pid_t spawn_script(const fs::path& script, const fs::path& log,
                     const std::vector<std::pair<std::string, std::string>>& env = {}) {
    return start("/bin/bash", {script.string()}, log, env);
  }
  pid_t start(const std::string& program, const std::vector<std::string>& args, const fs::path& log,
              const std::vector<std::pair<std::string, std::string>>& env) {
    pid_t pid = fork();
    if (pid == 0) {
      setpgid(0, 0);
      setenv("EQUIVBENCH_PLUGIN_PATH", FIXTURE_PLUGIN_DIR, 1);
      for (const auto& [k, v] : env) setenv(k.c_str(), v.c_str(), 1);
      FILE* f = std::fopen(log.c_str(), "w");
      dup2(fileno(f), 1);
      dup2(fileno(f), 2);
      std::vector<char*> argv = {const_cast<char*>(program.c_str())};
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      execv(program.c_str(), argv.data());
      _exit(127);
    }
    return pid;
  }
  int wait_exit(pid_t pid) {
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  int run(const std::string& study, const fs::path& results, const fs::path& log, std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"run", std::string(FIXTURE_DIR) + "/studies/" + study, "--results",
                                     results.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return wait_exit(spawn(args, log));
  }
  static int count(const std::string& text, const std::string& needle) {
    int n = 0;
    for (size_t p = text.find(needle); p != std::string::npos; p = text.find(needle, p + 1)) ++n;
    return n;
  }
  fs::path root_;
};

TEST_F(Runner, FixtureStudyRunsEndToEndAndASecondRunDoesNoWork) {
  const fs::path results = root_ / "results";
  ASSERT_EQ(run("fixture.yaml", results, root_ / "run1.log"), 0) << slurp(root_ / "run1.log");
  const fs::path report = results / "fixture" / "report";
  for (const char* f : {"report.md", "report.html", "results.json", "results.csv", "fig_fixture-fixture_reach.svg"})
    EXPECT_TRUE(fs::exists(report / f)) << f;
  ResultsStore store((results / "fixture" / "results.sqlite").string());
  int evals = 0;
  for (const auto& c : store.cells()) {
    EXPECT_EQ(c.status, "done") << c.key << " " << c.reason;
    evals += c.stage == "eval";
  }
  EXPECT_EQ(evals, 2 * 3 * 2 + 3);  // knn and faulty_ok x 3 setups x 2 seeds + the oracle x 3 setups
  EXPECT_EQ(store.count_episode_rows(), evals * 3);
  // the oracle solves the fixture task
  for (const auto& c : store.cells()) {
    if (c.method != "oracle") continue;
    for (const auto& e : store.episodes(c.key)) EXPECT_GT(*e.reward, 0.95);
  }
  // one log per cell
  size_t logs = 0;
  for (const auto& e : fs::directory_iterator(results / "fixture" / "logs")) logs += e.path().extension() == ".log";
  EXPECT_EQ(logs, store.cells().size());
  // every cell runs with huge pages for glibc's large allocations (harness/malloc_tunables.h)
  for (const auto& e : fs::directory_iterator(results / "fixture" / "logs"))
    EXPECT_NE(slurp(e.path()).find("glibc.malloc.hugetlb=1"), std::string::npos) << e.path();

  const std::string md = slurp(report / "report.md"), csv = slurp(report / "results.csv");
  ASSERT_EQ(run("fixture.yaml", results, root_ / "run2.log"), 0);
  const std::string second = slurp(root_ / "run2.log");
  EXPECT_NE(second.find("0 cells ran, 0 imported from the cache"), std::string::npos) << second;
  EXPECT_EQ(slurp(report / "report.md"), md);
  EXPECT_EQ(slurp(report / "results.csv"), csv);
}

TEST_F(Runner, PlanListsEveryCellAndItsState) {
  const fs::path results = root_ / "results";
  const fs::path log = root_ / "plan.log";
  ASSERT_EQ(wait_exit(spawn({"plan", std::string(FIXTURE_DIR) + "/studies/fixture.yaml", "--results", results.string()},
                            log)),
            0);
  const std::string before = slurp(log);
  // data x2, pretrain x2 seeds, train x4, eval x15 (one line each, plus the summary)
  EXPECT_EQ(count(before, " pending\n"), 23 + 1);
  EXPECT_NE(before.find("summary: 23 pending\n"), std::string::npos) << before;
  ASSERT_EQ(run("fixture.yaml", results, root_ / "run.log"), 0);
  ASSERT_EQ(wait_exit(spawn({"plan", std::string(FIXTURE_DIR) + "/studies/fixture.yaml", "--results", results.string()},
                            log)),
            0);
  EXPECT_NE(slurp(log).find("summary: 23 done\n"), std::string::npos) << slurp(log);
}

TEST_F(Runner, FaultyPluginsFailOnlyTheirOwnCells) {
  const fs::path results = root_ / "results";
  EXPECT_EQ(run("faults.yaml", results, root_ / "run.log", {"-j", "2"}), kExitCellsFailed) << slurp(root_ / "run.log");
  ResultsStore store((results / "faults" / "results.sqlite").string());
  std::map<std::pair<std::string, std::string>, CellRow> by;  // (stage, method)
  for (const auto& c : store.cells()) by[{c.stage, c.method}] = c;
  EXPECT_EQ(by.at({"train", "knn"}).status, "done");
  EXPECT_EQ(by.at({"eval", "knn"}).status, "done");
  EXPECT_NE(by.at({"train", "segv_train"}).reason.find("crashed: killed by SIGSEGV"), std::string::npos)
      << by.at({"train", "segv_train"}).reason;
  EXPECT_NE(by.at({"eval", "segv_train"}).reason.find("input failed"), std::string::npos);
  EXPECT_NE(by.at({"eval", "segv_act"}).reason.find("SIGSEGV"), std::string::npos)
      << by.at({"eval", "segv_act"}).reason;
  EXPECT_NE(by.at({"train", "hang_train"}).reason.find("time limit of 8 s exceeded"), std::string::npos)
      << by.at({"train", "hang_train"}).reason;
  EXPECT_NE(by.at({"train", "oom_train"}).reason.find("out of memory"), std::string::npos)
      << by.at({"train", "oom_train"}).reason;
  // a policy error is an episode outcome: the cell is done, every episode says why it scored 0
  ASSERT_EQ(by.at({"eval", "error_act"}).status, "done");
  for (const auto& e : store.episodes(by.at({"eval", "error_act"}).key))
    EXPECT_EQ(e.failure, "policy_error: fixture: acting refused on purpose");
  // failed cells keep their episode rows as NULL, and the report counts them
  for (const auto& e : store.episodes(by.at({"eval", "segv_act"}).key)) EXPECT_FALSE(e.reward.has_value());
  const std::string md = slurp(results / "faults" / "report" / "report.md");
  EXPECT_NE(md.find("— (2 failed)"), std::string::npos) << md;
}

TEST_F(Runner, SigkillMidMatrixThenResumeEqualsAnUninterruptedRun) {
  const fs::path straight = root_ / "straight", killed = root_ / "killed";
  ASSERT_EQ(run("fixture.yaml", straight, root_ / "straight.log", {"-j", "1"}), 0);

  // slow cells down, kill -9 the whole process group after a few cells finished
  const fs::path log = root_ / "killed1.log";
  pid_t pid = spawn(
      {"run", std::string(FIXTURE_DIR) + "/studies/fixture.yaml", "--results", killed.string(), "-j", "1"}, log, "150");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (count(slurp(log), "done   ") < 5 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  kill(-pid, SIGKILL);
  wait_exit(pid);
  ASSERT_GE(count(slurp(log), "done   "), 5);
  ASSERT_EQ(slurp(log).find("report:"), std::string::npos) << "the run finished before it was killed";

  ASSERT_EQ(run("fixture.yaml", killed, root_ / "killed2.log", {"-j", "1"}), 0) << slurp(root_ / "killed2.log");
  // the same results; only the measured wall times may differ
  EXPECT_EQ(without_column(slurp(straight / "fixture" / "report" / "results.csv"), "wall_s"),
            without_column(slurp(killed / "fixture" / "report" / "results.csv"), "wall_s"));
  ResultsStore a((straight / "fixture" / "results.sqlite").string()),
      b((killed / "fixture" / "results.sqlite").string());
  EXPECT_EQ(a.count_episode_rows(), b.count_episode_rows());  // no duplicate rows
  auto ca = a.cells(), cb = b.cells();
  ASSERT_EQ(ca.size(), cb.size());
  for (size_t i = 0; i < ca.size(); ++i) {
    ASSERT_EQ(ca[i].key, cb[i].key);
    auto ea = a.episodes(ca[i].key), eb = b.episodes(cb[i].key);
    ASSERT_EQ(ea.size(), eb.size());
    for (size_t k = 0; k < ea.size(); ++k) EXPECT_EQ(ea[k].reward, eb[k].reward) << ca[i].key;
  }
}

TEST_F(Runner, InterruptStopsCleanlyAndTheNextRunResumes) {
  const fs::path results = root_ / "results";
  const fs::path log = root_ / "int1.log";
  pid_t pid =
      spawn({"run", std::string(FIXTURE_DIR) + "/studies/fixture.yaml", "--results", results.string(), "-j", "1"}, log,
            "150");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (count(slurp(log), "done   ") < 3 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  kill(pid, SIGINT);
  EXPECT_EQ(wait_exit(pid), 130) << slurp(log);
  EXPECT_NE(slurp(log).find("Resume with the same command"), std::string::npos);
  ASSERT_EQ(run("fixture.yaml", results, root_ / "int2.log"), 0);
  const std::string second = slurp(root_ / "int2.log");
  EXPECT_EQ(second.find("FAILED"), std::string::npos) << second;
}

TEST_F(Runner, InvalidStudyRunsNothing) {
  const fs::path study = root_ / "bad.yaml";
  std::ofstream(study) << "study: bad\nbackend: fixture_points\nmethods_file: " << FIXTURE_DIR
                       << "/methods.yaml\nepisodes: many\nartefacts:\n  - name: a\n    tasks: [fixture_reach]\n"
                          "    methods: [knn]\n    setups: [original]\n";
  const fs::path log = root_ / "bad.log";
  // its own status, not that of failed cells: scripts tell "fix the study file" from "some cells failed"
  EXPECT_EQ(wait_exit(spawn({"run", study.string(), "--results", (root_ / "results").string()}, log)),
            kExitInvalidStudy);
  const std::string out = slurp(log);
  EXPECT_NE(out.find(fs::canonical(study).string() + ":4: 'episodes'"), std::string::npos) << out;
  EXPECT_NE(out.find("nothing was run"), std::string::npos);
  EXPECT_FALSE(fs::exists(root_ / "results" / "bad"));
}

// `submit --slurm --dry-run` writes one job array per stage and a merge job. Run here as Slurm would
// (every array task of a stage, stage after stage, then merge), the study ends with the same
// results as one uninterrupted run, every shard having written its own store.
TEST_F(Runner, SlurmJobArraysStageByStageThenMergeEqualAnUninterruptedRun) {
  const fs::path straight = root_ / "straight", sharded = root_ / "sharded";
  ASSERT_EQ(run("fixture.yaml", straight, root_ / "straight.log"), 0);
  const std::string study = std::string(FIXTURE_DIR) + "/studies/fixture.yaml";
  ASSERT_EQ(wait_exit(spawn({"submit", study, "--slurm", "--dry-run", "--shards", "3", "--results", sharded.string()},
                            root_ / "submit.log")),
            0)
      << slurp(root_ / "submit.log");
  const fs::path jobs = sharded / "fixture" / "slurm";
  int tasks_run = 0;
  for (const std::string stage : {"data", "pretrain", "train", "eval"}) {
    const std::string script = slurp(jobs / (stage + ".sbatch"));
    ASSERT_NE(script.find("#SBATCH --array=0-"), std::string::npos) << stage << ":\n" << script;
    ASSERT_NE(script.find("--stage " + stage), std::string::npos) << script;
    const int last = std::stoi(script.substr(script.find("--array=0-") + 10));
    EXPECT_LE(last, 2);
    for (int task = 0; task <= last; ++task) {
      const fs::path log = root_ / (stage + std::to_string(task) + ".log");
      pid_t pid = spawn_script(jobs / (stage + ".sbatch"), log, {{"SLURM_ARRAY_TASK_ID", std::to_string(task)}});
      ASSERT_EQ(wait_exit(pid), 0) << slurp(log);  // the faulty fixture's failed cells do not stop the chain
      ++tasks_run;
    }
  }
  EXPECT_GE(tasks_run, 8);
  EXPECT_FALSE(fs::exists(sharded / "fixture" / "results.sqlite")) << "shards must write their own stores";
  int shard_stores = 0;
  for (const auto& e : fs::directory_iterator(sharded / "fixture" / "shards"))
    shard_stores += e.path().extension() == ".sqlite";
  EXPECT_EQ(shard_stores, tasks_run);

  ASSERT_EQ(wait_exit(spawn_script(jobs / "merge.sbatch", root_ / "merge.log")), 0) << slurp(root_ / "merge.log");
  EXPECT_EQ(without_column(slurp(straight / "fixture" / "report" / "results.csv"), "wall_s"),
            without_column(slurp(sharded / "fixture" / "report" / "results.csv"), "wall_s"));
  ResultsStore a((straight / "fixture" / "results.sqlite").string()),
      b((sharded / "fixture" / "results.sqlite").string());
  EXPECT_EQ(a.count_episode_rows(), b.count_episode_rows());
  EXPECT_EQ(a.cells().size(), b.cells().size());
}

// A shard of a later stage that runs before its inputs exist waits (exit 3, nothing recorded); a
// malformed shard is refused; a shard store that is not a database is named by merge.
TEST_F(Runner, ShardsRefuseBadInputAndNeverRecordCellsWhoseInputsAreMissing) {
  const fs::path results = root_ / "results";
  const std::string study = std::string(FIXTURE_DIR) + "/studies/fixture.yaml";
  EXPECT_EQ(wait_exit(spawn({"run", study, "--results", results.string(), "--stage", "eval", "--shard", "0/2"},
                            root_ / "early.log")),
            3)
      << slurp(root_ / "early.log");
  EXPECT_NE(slurp(root_ / "early.log").find("WAITING"), std::string::npos);
  {
    // only the expert's evaluations (no inputs) ran; the policies' wait for their training
    ResultsStore shard((results / "fixture" / "shards" / "eval-0-of-2.sqlite").string());
    for (const auto& c : shard.cells()) EXPECT_EQ(c.method, "oracle") << c.key << " ran without its inputs";
  }
  EXPECT_NE(wait_exit(spawn({"run", study, "--results", results.string(), "--shard", "2/2"}, root_ / "bad.log")), 0);
  EXPECT_NE(slurp(root_ / "bad.log").find("--shard '2/2'"), std::string::npos) << slurp(root_ / "bad.log");
  { std::ofstream(results / "fixture" / "shards" / "zz.sqlite") << "not a database"; }
  EXPECT_NE(wait_exit(spawn({"merge", study, "--results", results.string()}, root_ / "merge.log")), 0);
  EXPECT_NE(slurp(root_ / "merge.log").find("zz.sqlite"), std::string::npos) << slurp(root_ / "merge.log");
}

// Imported demonstrations (data.demos_files) replace the generated ones, keyed by the file's content;
// a truncated or foreign file fails its data cell with a message naming it, and only its dependants.
TEST_F(Runner, ImportedDemonstrationsAreCheckedAndUsed) {
  const fs::path demos = root_ / "recorded.h5";
  ASSERT_EQ(wait_exit(spawn({"data", "--task", "fixture_reach", "--backend", "fixture_points", "--count", "3", "--out",
                             demos.string()},
                            root_ / "data.log")),
            0)
      << slurp(root_ / "data.log");
  auto study = [&](const fs::path& file) {
    const fs::path s = root_ / "imported.yaml";
    std::ofstream(s) << "study: imported\nprofile: smoke\nbackend: fixture_points\nmethods_file: " << FIXTURE_DIR
                     << "/methods.yaml\nseeds: [0]\nepisodes: 2\noracle: false\ndata: {demos: 5, pretrain: 4, "
                        "demos_files: {fixture_reach: '"
                     << file.string() << "'}}\ntasks: [fixture_reach]\nmethods: [knn]\nsetups: [original]\n";
    return s.string();
  };
  auto run_study = [&](const fs::path& file, const std::string& log) {
    return wait_exit(spawn({"run", study(file), "--results", (root_ / "r").string(), "--plain"}, root_ / log));
  };
  ASSERT_EQ(run_study(demos, "good.log"), 0) << slurp(root_ / "good.log");
  {
    ResultsStore store((root_ / "r" / "imported" / "results.sqlite").string());
    bool imported = false;
    for (const auto& c : store.cells())
      if (c.stage == "data" && !c.spec.demos_file.empty()) {
        imported = true;
        EXPECT_EQ(c.outputs.value("demos", 0), 3) << "all three recorded demonstrations, not the study's count of 5";
        EXPECT_EQ(c.outputs.value("imported_from", ""), demos.string());
      }
    EXPECT_TRUE(imported) << "no data cell imported the file";
  }
  // a truncated copy: another content, another cell, refused with the file named
  const fs::path cut = root_ / "cut.h5";
  const std::string bytes = slurp(demos);
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  EXPECT_EQ(run_study(cut, "cut.log"), kExitCellsFailed) << slurp(root_ / "cut.log");
  ResultsStore store((root_ / "r" / "imported" / "results.sqlite").string());
  bool refused = false;
  for (const auto& c : store.cells())
    if (c.stage == "data" && c.status == "failed") {
      refused = true;
      EXPECT_NE(c.reason.find(cut.string()), std::string::npos) << c.reason;
    }
  EXPECT_TRUE(refused);
}

}  // namespace

// `plan --estimate` runs a miniature of the study and prices the plan from it: the fixture's timed
// method sleeps 20 ms a step, so the fitted cost per step must come out near 20 ms, and the prediction
// must be near what the full study then takes.
TEST_F(Runner, EstimateRecoversAKnownCostPerStepAndPredictsTheRun) {
  const fs::path results = root_ / "results";
  const std::string study = std::string(FIXTURE_DIR) + "/studies/estimate.yaml";
  const fs::path json_file = root_ / "estimate.json", log = root_ / "estimate.log";
  ASSERT_EQ(
      wait_exit(spawn({"plan", study, "--estimate", "--json", json_file.string(), "--results", results.string()}, log)),
      0)
      << slurp(log);
  const auto e = nlohmann::json::parse(slurp(json_file));
  EXPECT_EQ(e["miniature"]["failed"], 0);
  double timed_train_s = 0;
  for (const auto& k : e["kinds"]) {
    const std::string kind = k["kind"];
    EXPECT_TRUE(k["measured"].get<bool>()) << kind;
    if (kind == "train fixture_reach/timed on fixture_points" ||
        kind == "pretrain fixture_reach/fixture_recipe on fixture_points") {
      EXPECT_GE(k["per_unit_s"].get<double>(), 0.019) << kind;  // a sleep is never shorter
      EXPECT_LE(k["per_unit_s"].get<double>(), 0.035) << kind;
      EXPECT_EQ(k["to_run"], 2) << kind;  // two seeds
      EXPECT_EQ(k["units_to_run"].get<double>(), kind[0] == 't' ? 80 : 60) << kind;
    }
    if (kind == "train fixture_reach/knn on fixture_points") {
      EXPECT_EQ(k["per_unit_s"].get<double>(), 0) << kind;  // priced per cell
    }
    if (kind == "train fixture_reach/timed on fixture_points") timed_train_s = k["core_s"];
  }
  for (const auto& s : e["stages"]) EXPECT_GT(s["core_hours"].get<double>(), 0) << s["stage"];
  const std::string text = slurp(log);
  EXPECT_NE(text.find("the costliest kinds of cell"), std::string::npos) << text;

  // the full study: its timed training cells take what was predicted
  ASSERT_EQ(run("estimate.yaml", results, root_ / "run.log"), 0) << slurp(root_ / "run.log");
  double actual_s = 0;
  for (const auto& d : fs::directory_iterator(results / "cache" / "train")) {
    if (!fs::exists(d.path() / "done.json")) continue;
    const auto spec = nlohmann::json::parse(slurp(d.path() / "cell.json"), nullptr, false);
    if (spec.dump().find("\"timed\"") == std::string::npos) continue;
    actual_s += nlohmann::json::parse(slurp(d.path() / "done.json"))["compute_s"].get<double>();
  }
  EXPECT_GT(actual_s, 1.6);  // 2 cells x 40 steps x 20 ms
  EXPECT_NEAR(timed_train_s, actual_s, 0.35 * actual_s);

  // a second estimate reuses the miniature, and prices nothing once the study is done
  ASSERT_EQ(
      wait_exit(spawn({"plan", study, "--estimate", "--json", json_file.string(), "--results", results.string()}, log)),
      0);
  const auto again = nlohmann::json::parse(slurp(json_file));
  EXPECT_EQ(again["miniature"]["ran"], 0);
  EXPECT_EQ(again["core_hours"].get<double>(), 0);
}

TEST_F(Runner, EstimateNamesTheKindsItCouldNotPriceAndFails) {
  const fs::path log = root_ / "estimate.log", json_file = root_ / "estimate.json";
  const int rc = wait_exit(spawn({"plan", std::string(FIXTURE_DIR) + "/studies/estimate-faults.yaml", "--estimate",
                                  "--json", json_file.string(), "--results", (root_ / "results").string()},
                                 log));
  const std::string text = slurp(log);
  EXPECT_EQ(rc, kExitCellsFailed) << text;
  // the crashing method's training and evaluation cells are left out of the total, and said to be
  EXPECT_NE(text.find("(1 of them unpriced)"), std::string::npos) << text;
  EXPECT_NE(text.find("2 cells to run are not in the total"), std::string::npos) << text;
  const auto e = nlohmann::json::parse(slurp(json_file));
  for (const auto& k : e["kinds"]) {
    const std::string kind = k["kind"];
    EXPECT_EQ(k["measured"].get<bool>(), kind.find("segv_train") == std::string::npos) << kind;
  }
}
