// The scheduler of `equivbench run`: which cells are ours (stage, shard), DAG readiness, launching cell
// processes N at a time, committing their rows. Where results live is results_layout.h, what a run
// records run_context.h, one child process cell_process.h, the terminal output progress_display.h.
// Longer than most files here because the scheduler is one class: every step reads and writes the same
// per-cell state (state_, ours_, running_, the locks); what has state of its own lives beside it.
#include "runner.h"

#include <poll.h>
#include <signal.h>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <set>

#include "atomic_file.h"
#include "cache_entry.h"
#include "cell_process.h"
#include "eta.h"
#include "machine_share.h"
#include "plugin_loader.h"
#include "progress_display.h"
#include "results_layout.h"

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace equivbench {

std::atomic<bool> g_stop_requested{false};

static void on_stop_signal(int) { g_stop_requested = true; }

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

ThreadBudget thread_budget(const RunOptions& opt) {
  const int cores = machine_cores();
  ThreadBudget b;
  b.jobs = opt.jobs > 0 ? opt.jobs : cores;
  b.per_cell = std::max(1, (opt.threads > 0 ? opt.threads : cores) / b.jobs);
  return b;
}

namespace {

// elsewhere: another stage's or shard's cell; `done` instead when its outputs are on disk.
// waiting: ours, but an input is elsewhere and not produced yet.
enum class State { pending, running, done, failed, elsewhere, waiting };

struct Running {
  CellLock lock;  // held until the cell's row is committed
  std::unique_ptr<CellProcess> process;
};

// Cells that cost alike, for the ETA: data by task and kind, pre-training by task and recipe, training by
// method (its cost is per step, whatever the task), evaluation by task and method (episodes of the cloth
// tasks cost more).
EtaCell eta_cell(const CellSpec& s) {
  switch (s.stage) {
    case Stage::data:
      return {s.stage, s.task.name + "/" + s.kind};
    case Stage::pretrain:
      return {s.stage, s.task.name + "/" + s.recipe};
    case Stage::train:
      return {s.stage, s.method};
    case Stage::eval:
      return {s.stage, s.task.name + "/" + s.method};
  }
  return {s.stage};
}

double default_limit(Stage s) {
  switch (s) {
    case Stage::data:
      return 3 * 3600;
    case Stage::pretrain:
      return 12 * 3600;
    case Stage::train:
      return 12 * 3600;
    case Stage::eval:
      return 6 * 3600;
  }
  return 3600;
}

class Scheduler {
 public:
  Scheduler(const Study& study, const Plan& plan, const PluginRegistry& reg, ResultsStore& store, const RunOptions& opt)
      : study_(study),
        plan_(plan),
        reg_(reg),
        store_(store),
        opt_(opt),
        paths_(run_paths(study, opt.results_root)),
        display_(opt.progress_tty) {
    const ThreadBudget budget = thread_budget(opt);
    jobs_ = budget.jobs;
    threads_per_cell_ = budget.per_cell;
    fs::create_directories(paths_.logs);
    for (Stage s : {Stage::data, Stage::pretrain, Stage::train, Stage::eval})
      fs::create_directories(fs::path(paths_.cache) / stage_name(s));
    // ours_: the stage filter, then every N-th cell of what is left (by rank, so shards stay even)
    const Shard shard = opt.shard.value_or(Shard{});
    int rank = 0;
    ours_.assign(plan_.cells.size(), false);
    for (size_t i = 0; i < plan_.cells.size(); ++i) {
      if (opt.stage && plan_.cells[i].spec.stage != *opt.stage) continue;
      ours_[i] = rank++ % shard.count == shard.index;
    }
  }

  RunSummary run() {
    summary_.run_dir = paths_.run_dir;
    run_id_ = store_.begin_run(run_context(study_, reg_, opt_.command_line));
    state_.assign(plan_.cells.size(), State::pending);
    total_ = 0;
    for (size_t i = 0; i < plan_.cells.size(); ++i) total_ += ours_[i];
    for (size_t i = 0; i < plan_.cells.size(); ++i) {
      const Cell& c = plan_.cells[i];
      if (!ours_[i]) {
        // another stage's or shard's work: usable as an input once its outputs are on disk
        state_[i] = fs::exists(cell_dir(paths_, c) / "done.json") ? State::done : State::elsewhere;
        continue;
      }
      std::string st = cell_state(c, store_, paths_);
      if (st == "done") {
        state_[i] = State::done;
        ++summary_.skipped_cached;
        note_earlier_time(i);
      } else if (st == "failed" && !opt_.retry_failed) {
        state_[i] = State::failed;
      } else if (st == "cached") {
        import_cached(i);
        note_earlier_time(i);
      }
    }
    try {
      while (true) {
        if (g_stop_requested) {
          stop_all("interrupted: running cells stopped; run the same command again to resume");
          summary_.interrupted = true;
          break;
        }
        if (!summary_.out_of_space.empty()) {
          stop_all("no space left on device: running cells stopped; free space and run the same command again");
          break;
        }
        launch_ready();
        if (running_.empty() && held_elsewhere_.empty()) break;
        wait_some();  // with nothing of ours running, a pause before asking for the held cells again
        display();
      }
    } catch (...) {  // the store itself failed (a full disk among other causes): no orphaned cells
      stop_all("stopping: running cells stopped");
      throw;
    }
    display_.finish();
    store_.end_run(run_id_, summary_.interrupted             ? "interrupted"
                            : !summary_.out_of_space.empty() ? "stopped: no space left on device"
                            : summary_.failed                ? "finished with failures"
                                                             : "finished");
    return summary_;
  }

 private:
  std::vector<InputCell> input_cells(const Cell& c) const {
    std::vector<InputCell> out;
    for (const auto& k : c.spec.inputs) {
      const Cell& in = plan_.at(k);
      InputCell ic;
      ic.key = k;
      ic.stage = in.spec.stage;
      ic.kind = in.kind;
      ic.dir = cell_dir(paths_, in).string();
      std::ifstream f(fs::path(ic.dir) / "done.json");
      const json done = json::parse(f, nullptr, false);
      if (done.is_object()) ic.outputs = done.value("outputs", json::object());
      out.push_back(std::move(ic));
    }
    return out;
  }

  std::map<std::string, std::string> plugin_files(const Cell& c) const {
    std::map<std::string, std::string> files;
    auto add = [&](const char* role, PluginKind kind, const PluginRef& ref) {
      if (ref.empty()) return;
      if (const LoadedPlugin* p = reg_.find(kind, ref.name)) files[role] = p->path;
    };
    add("task", PluginKind::task, c.spec.task);
    add("backend", PluginKind::backend, c.spec.backend);
    add("policy", PluginKind::policy, c.spec.policy);
    return files;
  }

  CellRow row_for(const Cell& c, const std::string& status, const std::string& reason, double wall,
                  const json& outputs) {
    CellRow r;
    r.key = c.spec.key;
    r.stage = stage_name(c.spec.stage);
    r.task = c.task;
    r.method = c.method;
    r.setup = c.setup;
    r.seed = c.seed;
    r.status = status;
    r.reason = reason;
    r.wall_s = wall;
    r.spec = c.spec;
    r.outputs = outputs;
    r.run_id = run_id_;
    return r;
  }

  // Whether the outputs of cell i are what its done.json promises; a damaged entry is moved aside and
  // the cell goes back to pending (or to elsewhere, when another stage or shard owns it).
  bool intact(size_t i) {
    if (verified_.count(i)) return true;
    const Cell& c = plan_.cells[i];
    const fs::path dir = cell_dir(paths_, c);
    const std::string problem = verify_cell_files(dir);
    if (problem.empty()) {
      verified_.insert(i);
      return true;
    }
    std::string moved;
    try {
      moved = quarantine_cell(dir).string();
    } catch (const std::exception& e) {
      moved = std::string("not moved: ") + e.what();
    }
    print_line(
        fmt::format("DAMAGED {}: {}; the entry is moved to {} and the cell computed again", c.label(), problem, moved));
    state_[i] = ours_[i] ? State::pending : State::elsewhere;
    return false;
  }

  // Outputs exist (a killed parent, or another study made them): commit without recomputing.
  void import_cached(size_t i) {
    const Cell& c = plan_.cells[i];
    if (!intact(i)) return;
    fs::path dir = cell_dir(paths_, c);
    std::ifstream f(dir / "done.json");
    json done = json::parse(f, nullptr, false);
    if (!done.is_object()) return;  // unreadable marker: leave it pending, it will be redone
    if (finish_success(i, done.value("outputs", json::object()), 0.0)) ++summary_.imported;
  }

  bool finish_success(size_t i, const json& outputs, double wall) {
    const Cell& c = plan_.cells[i];
    std::vector<EpisodeRow> episodes;
    if (c.spec.stage == Stage::eval) {
      std::ifstream f(cell_dir(paths_, c) / outputs.value("episodes", "episodes.json"));
      json rows = json::parse(f, nullptr, false);
      if (!rows.is_array()) {
        finish_failure(i, "episodes.json is missing or unreadable", wall);
        return false;
      }
      for (const auto& r : rows) {
        EpisodeRow e;
        e.cell_key = c.spec.key;
        e.episode = r.at("episode");
        e.reward = r.at("reward").get<double>();
        e.steps = r.at("steps").get<int>();
        e.wall_s = r.at("wall_s").get<double>();
        e.failure = r.value("failure", "");
        e.info = r.value("info", json::object());
        episodes.push_back(e);
      }
    }
    store_.commit_cell(row_for(c, "done", "", wall, outputs), episodes);
    state_[i] = State::done;
    ++summary_.done;
    return true;
  }

  void finish_failure(size_t i, const std::string& reason, double wall) {
    const Cell& c = plan_.cells[i];
    std::vector<EpisodeRow> episodes;
    if (c.spec.stage == Stage::eval) {
      const int n = c.spec.episodes;
      for (int e = 0; e < n; ++e) {
        EpisodeRow row;
        row.cell_key = c.spec.key;
        row.episode = e;
        row.failure = "cell failed: " + reason;
        episodes.push_back(row);  // NULL reward: missing, never dropped
      }
    }
    store_.commit_cell(row_for(c, "failed", reason, wall, json::object()), episodes);
    state_[i] = State::failed;
    ++summary_.failed;
    print_line(fmt::format("FAILED {}: {}", c.label(), reason));
  }

  void launch_ready() {
    for (size_t i = 0; i < plan_.cells.size() && static_cast<int>(running_.size()) < jobs_ && !g_stop_requested &&
                       summary_.out_of_space.empty();
         ++i) {
      if (state_[i] != State::pending) continue;
      const Cell& c = plan_.cells[i];
      bool ready = true;
      std::string failed_input, missing_input;
      for (const auto& k : c.spec.inputs) {
        const size_t in = plan_.index.at(k);
        if (state_[in] == State::done && !intact(in)) ready = false;  // redone first, then this one
        State s = state_[in];
        if (s == State::failed) failed_input = plan_.at(k).label();
        if (s == State::elsewhere || s == State::waiting) missing_input = plan_.at(k).label();
        ready &= s == State::done;
      }
      if (!failed_input.empty()) {
        finish_failure(i, "input failed: " + failed_input, 0.0);
        continue;
      }
      if (!missing_input.empty()) {
        // nothing recorded: the cell runs once the other stage or shard has made its input
        state_[i] = State::waiting;
        ++summary_.waiting;
        print_line(fmt::format("WAITING {}: input '{}' belongs to another stage or shard and has not run", c.label(),
                               missing_input));
        continue;
      }
      if (ready) launch(i);
    }
  }

  void launch(size_t i) {
    const Cell& c = plan_.cells[i];
    CellLock lock(paths_, c);
    if (!lock.held()) {  // another run on this results root computes it: use its outputs when they are there
      if (held_elsewhere_.insert(i).second)
        print_line(
            fmt::format("BUSY   {}: another run on this results root is computing it; waiting for it", c.label()));
      return;
    }
    held_elsewhere_.erase(i);
    if (fs::exists(cell_dir(paths_, c) / "done.json")) {  // it finished while we waited
      import_cached(i);
      if (state_[i] == State::done) print_line(fmt::format("import {} (computed by another run)", c.label()));
      return;
    }
    const fs::path final_dir = cell_dir(paths_, c);
    const fs::path work = cell_work_dir(paths_, c);
    std::error_code ec;
    fs::remove_all(work, ec);
    CellRun run;
    run.spec = c.spec;
    run.work_dir = work.string();
    run.final_dir = final_dir.string();
    run.input_cells = input_cells(c);
    run.plugin_files = plugin_files(c);
    run.threads = threads_per_cell_;
    run.videos = study_.report.videos;  // not part of the key: a film of the episodes, not a result
    const std::string spec_path = (work / "cell.json").string();
    try {
      fs::create_directories(work);
      write_file_atomic(spec_path, to_document(run).dump(1));
    } catch (const std::exception& e) {
      cell_failed(i, e.what(), 0.0);
      return;
    }
    CellLaunch launch;
    launch.spec_path = spec_path;
    launch.log = (fs::path(paths_.logs) / fmt::format("{}-{}.log", stage_name(c.spec.stage), c.spec.key)).string();
    auto it = study_.limits.cell_seconds.find(stage_name(c.spec.stage));
    launch.limit_s = it != study_.limits.cell_seconds.end() ? it->second : default_limit(c.spec.stage);
    launch.memory_mb = study_.limits.cell_memory_mb;
    launch.threads = threads_per_cell_;
    Running r;
    r.lock = std::move(lock);
    try {
      r.process = std::make_unique<CellProcess>(launch);
    } catch (const std::exception& e) {
      cell_failed(i, e.what(), 0.0);
      return;
    }
    display_.started(i);
    state_[i] = State::running;
    running_[i] = std::move(r);
    if (!display_.tty()) print_line(fmt::format("start  {} [{}]", c.label(), c.spec.key.substr(0, 8)));
  }

  void wait_some() {
    std::vector<pollfd> fds;
    for (auto& [i, r] : running_) fds.push_back({r.process->progress_fd(), POLLIN, 0});
    poll(fds.data(), fds.size(), 200);
    std::vector<size_t> finished;
    for (auto& [i, r] : running_) {
      if (!r.process->poll()) continue;
      finished.push_back(i);
      const Cell& c = plan_.cells[i];
      const double elapsed = r.process->elapsed_s();
      if (r.process->stopped_from_outside()) {
        // Slurm signals every process of a preempted or requeued job, the cells' own process groups too,
        // and the runner may see a cell die before its own signal arrives: recorded failed, the cell would
        // stay failed after the requeue. It is stopped like the others instead, nothing recorded.
        unrecord(i);
        print_line(fmt::format("stopped {}: a signal from outside the runner ({})", c.label(), r.process->failure()));
        g_stop_requested = true;
        continue;
      }
      if (const std::string why = r.process->failure(); !why.empty()) {
        cell_failed(i, why, elapsed);
        continue;
      }
      // the child renamed its work dir into place: commit the row
      std::ifstream f(cell_dir(paths_, c) / "done.json");
      json done = json::parse(f, nullptr, false);
      if (!done.is_object()) {
        finish_failure(i, "the cell exited cleanly but left no done.json (log: " + r.process->log() + ")", elapsed);
      } else if (finish_success(i, done.value("outputs", json::object()), elapsed)) {
        eta_.finished(eta_cell(c.spec), elapsed);
        print_line(fmt::format("done   {} in {}", c.label(), format_duration(elapsed)));
      }
    }
    for (size_t i : finished) running_.erase(i);
  }

  // A cell that could not start or did not finish: recorded failed, unless the disk was full.
  void cell_failed(size_t i, const std::string& why, double wall) {
    if (out_of_space(why, cell_dir(paths_, plan_.cells[i]).parent_path().string()))
      stop_for_space(i, why);
    else
      finish_failure(i, why, wall);
  }

  // A full disk is the machine's trouble, not the cell's: recording the cell failed would keep it failed
  // after space is freed. Its half-written work directory goes (it holds the space), nothing is recorded.
  void stop_for_space(size_t i, const std::string& why) {
    const Cell& c = plan_.cells[i];
    unrecord(i);
    print_line(fmt::format("NO SPACE {}: {}", c.label(), why));
    if (summary_.out_of_space.empty())
      summary_.out_of_space =
          fmt::format("{} (under {}): {}", c.label(), cell_dir(paths_, c).parent_path().string(), why);
  }

  // A cell stopped before it finished: nothing recorded, so the next run redoes it, and its half-written
  // work goes (on a full disk it holds the space).
  void unrecord(size_t i) {
    state_[i] = State::pending;
    std::error_code ec;
    fs::remove_all(cell_work_dir(paths_, plan_.cells[i]), ec);
  }

  void stop_all(const std::string& message) {
    for (auto& [i, r] : running_) r.process->terminate();
    const auto deadline = Clock::now() + std::chrono::seconds(5);
    for (auto& [i, r] : running_) {
      r.process->reap(deadline);
      unrecord(i);
    }
    running_.clear();
    print_line(message);
  }

  EtaEstimator::Estimate eta() const {
    std::vector<EtaCell> pending;
    std::vector<EtaEstimator::RunningCell> running;
    for (size_t i = 0; i < plan_.cells.size(); ++i)
      if (state_[i] == State::pending) pending.push_back(eta_cell(plan_.cells[i].spec));
    for (const auto& [i, r] : running_) {
      const EtaCell c = eta_cell(plan_.cells[i].spec);
      running.push_back({c.stage, r.process->elapsed_s(), r.process->fraction, c.kind});
    }
    return eta_.remaining(pending, running, jobs_);
  }

  // The compute time an earlier run recorded in a finished cell's done.json, for the ETA.
  void note_earlier_time(size_t i) {
    std::ifstream f(cell_dir(paths_, plan_.cells[i]) / "done.json");
    const json done = json::parse(f, nullptr, false);
    if (done.is_object() && done.value("compute_s", 0.0) > 0)
      eta_.computed_earlier(eta_cell(plan_.cells[i].spec), done["compute_s"].get<double>());
  }

  int settled() const {
    int n = 0;
    for (size_t i = 0; i < plan_.cells.size(); ++i)
      n += ours_[i] && (state_[i] == State::done || state_[i] == State::failed || state_[i] == State::waiting);
    return n;
  }

  void print_line(const std::string& text) { display_.line(settled(), total_, text); }

  void display() {
    std::vector<ProgressDisplay::Running> rows;
    for (const auto& [i, r] : running_) {
      const CellProcess& p = *r.process;
      rows.push_back({i, plan_.cells[i].label(), p.message, p.fraction, p.loss});
    }
    const std::string stage = running_.empty() ? "-" : stage_name(plan_.cells[running_.begin()->first].spec.stage);
    display_.update(stage, settled(), total_, summary_.failed, eta().text(), rows);
  }

  const Study& study_;
  const Plan& plan_;
  const PluginRegistry& reg_;
  ResultsStore& store_;
  RunOptions opt_;
  RunPaths paths_;
  int jobs_ = 1, threads_per_cell_ = 1;
  long long run_id_ = 0;
  std::vector<State> state_;
  std::vector<bool> ours_;  // cells this invocation runs (stage filter and shard)
  std::map<size_t, Running> running_;
  std::set<size_t> held_elsewhere_;  // ready cells another run holds the lock of
  std::set<size_t> verified_;        // cells whose outputs were checked against their done.json this run
  EtaEstimator eta_;
  RunSummary summary_;
  int total_ = 0;
  ProgressDisplay display_;
};

}  // namespace

RunSummary run_plan(const Study& study, const Plan& plan, const PluginRegistry& registry, ResultsStore& store,
                    const RunOptions& options) {
  Scheduler s(study, plan, registry, store, options);
  return s.run();
}

}  // namespace equivbench
