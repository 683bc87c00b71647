#include "runner.h"

#include "malloc_tunables.h"
#include "shell.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <H5public.h>
#include <fmt/format.h>
#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <thread>

#include "atomic_file.h"
#include "cell_exec.h"
#include "plugin_loader.h"

#ifndef EQUIVBENCH_SOURCE_DIR
#define EQUIVBENCH_SOURCE_DIR ""
#endif
#ifndef EQUIVBENCH_VERSION
#define EQUIVBENCH_VERSION "0.0.0"
#endif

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

RunPaths run_paths(const Study& study, const std::string& results_root) {
  RunPaths p;
  p.root = fs::absolute(results_root).lexically_normal().string();
  p.cache = (fs::path(p.root) / "cache").string();
  p.run_dir = (fs::path(p.root) / study.name).string();
  p.store = (fs::path(p.run_dir) / "results.sqlite").string();
  p.logs = (fs::path(p.run_dir) / "logs").string();
  p.report = (fs::path(p.run_dir) / "report").string();
  return p;
}

bool parse_stage_option(const std::string& text, Stage* stage) {
  if (text.empty()) return false;
  if (!parse_stage(text, stage)) throw std::invalid_argument("--stage '" + text + "': expected data, pretrain, train or eval");
  return true;
}

Shard parse_shard(const std::string& text) {
  Shard s;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%d/%d%c", &s.index, &s.count, &tail) != 2 || s.count < 1 || s.index < 0 ||
      s.index >= s.count)
    throw std::invalid_argument("--shard '" + text + "': expected i/N with 0 <= i < N, for example 0/4");
  return s;
}

std::string shard_store_path(const RunPaths& paths, const std::string& stage, const Shard& shard) {
  return (fs::path(paths.run_dir) / "shards" /
          fmt::format("{}-{}-of-{}.sqlite", stage.empty() ? "all" : stage, shard.index, shard.count))
      .string();
}

static fs::path cell_dir(const RunPaths& paths, const Cell& c) {
  return fs::path(paths.cache) / stage_name(c.stage) / c.key;
}

std::string cell_state(const Cell& cell, const ResultsStore& store, const RunPaths& paths) {
  auto row = store.cell(cell.key);
  const bool outputs = fs::exists(cell_dir(paths, cell) / "done.json");
  if (row && row->status == "done" && (outputs || cell.stage == Stage::eval)) return "done";
  if (row && row->status == "failed") return "failed";
  if (outputs) return "cached";
  return "pending";
}

json run_context(const Study& study, const PluginRegistry& registry, const std::string& command_line) {
  std::string src = EQUIVBENCH_SOURCE_DIR;
  const std::string git = "git -C " + shell_quote(src);
  std::string rev = src.empty() ? "" : run_captured(git + " rev-parse HEAD 2>/dev/null");
  if (!rev.empty() && !run_captured(git + " status --porcelain --untracked-files=no 2>/dev/null").empty())
    rev += "-dirty";
  char host[256] = {0};
  gethostname(host, sizeof host - 1);
  char date[32];
  std::time_t t = std::time(nullptr);
  std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  unsigned h5maj = 0, h5min = 0, h5rel = 0;
  H5get_libversion(&h5maj, &h5min, &h5rel);
  json plugins = json::array();
  for (const auto& p : registry.plugins())
    plugins.push_back({{"kind", kind_name(p.descriptor->kind)},
                       {"name", p.descriptor->name},
                       {"version", p.descriptor->version},
                       {"libraries", p.descriptor->libraries},
                       {"path", p.path}});
  return {{"schema_version", 1},
          {"harness_version", EQUIVBENCH_VERSION},
          {"abi_version", EQUIVBENCH_ABI_VERSION},
          {"git_revision", rev.empty() ? "unknown" : rev},
          {"host", host},
          {"cores", static_cast<int>(std::thread::hardware_concurrency())},
          {"date", date},
          {"command", command_line},
          {"study", study.name},
          {"study_file", study.file},
          {"profile", profile_name(study.profile)},
          {"backend", study.backend},
          {"libraries",
           {{"sqlite", sqlite3_libversion()},
            {"hdf5", fmt::format("{}.{}.{}", h5maj, h5min, h5rel)},
            {"fmt", std::to_string(FMT_VERSION)},
            {"nlohmann_json", fmt::format("{}.{}.{}", NLOHMANN_JSON_VERSION_MAJOR, NLOHMANN_JSON_VERSION_MINOR,
                                          NLOHMANN_JSON_VERSION_PATCH)}}},
          {"plugins", plugins}};
}

namespace {

// elsewhere: another stage's or shard's cell; `done` instead when its outputs are on disk.
// waiting: ours, but an input is elsewhere and not produced yet.
enum class State { pending, running, done, failed, elsewhere, waiting };

struct Running {
  pid_t pid = -1;
  int progress_fd = -1;
  std::string buffer;
  Clock::time_point started;
  double limit_s = 0;
  bool timed_out = false;
  Clock::time_point kill_sent{};
  double fraction = 0, loss = -1;
  std::string message;
  std::string log;
  Clock::time_point last_plain_print;
};

std::string signal_text(int sig) {
  const char* name = sigabbrev_np(sig);
  return std::string("SIG") + (name ? name : std::to_string(sig).c_str());
}

// The last line of a log that says "error:", else its last line.
std::string log_tail(const std::string& path) {
  std::ifstream in(path);
  std::string line, last, last_error;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
    if (line.rfind("error: ", 0) == 0) last_error = line.substr(7);
  }
  return last_error.empty() ? last : last_error;
}

std::string self_exe() {
  std::error_code ec;
  return fs::read_symlink("/proc/self/exe", ec).string();
}

double default_limit(Stage s) {
  switch (s) {
    case Stage::data: return 3 * 3600;
    case Stage::pretrain: return 12 * 3600;
    case Stage::train: return 12 * 3600;
    case Stage::eval: return 6 * 3600;
  }
  return 3600;
}

std::string fmt_duration(double s) {
  if (s < 0) return "?";
  int total = static_cast<int>(s + 0.5);
  if (total >= 3600) return fmt::format("{}h{:02d}m", total / 3600, (total % 3600) / 60);
  if (total >= 60) return fmt::format("{}m{:02d}s", total / 60, total % 60);
  return fmt::format("{}s", total);
}

class Scheduler {
 public:
  Scheduler(const Study& study, const Plan& plan, const PluginRegistry& reg, ResultsStore& store, const RunOptions& opt)
      : study_(study), plan_(plan), reg_(reg), store_(store), opt_(opt), paths_(run_paths(study, opt.results_root)) {
    jobs_ = opt.jobs > 0 ? opt.jobs : std::max(1u, std::thread::hardware_concurrency());
    int total_threads = opt.threads > 0 ? opt.threads : std::max(1u, std::thread::hardware_concurrency());
    threads_per_cell_ = std::max(1, total_threads / jobs_);
    fs::create_directories(paths_.logs);
    for (Stage s : {Stage::data, Stage::pretrain, Stage::train, Stage::eval})
      fs::create_directories(fs::path(paths_.cache) / stage_name(s));
    // ours_: the stage filter, then every N-th cell of what is left (by rank, so shards stay even)
    Stage only = Stage::data;
    const bool filter = parse_stage_option(opt.stage, &only);
    const Shard shard = opt.shard.empty() ? Shard{} : parse_shard(opt.shard);
    int rank = 0;
    ours_.assign(plan_.cells.size(), false);
    for (size_t i = 0; i < plan_.cells.size(); ++i) {
      if (filter && plan_.cells[i].stage != only) continue;
      ours_[i] = rank++ % shard.count == shard.index;
    }
  }

  RunSummary run() {
    summary_.run_dir = paths_.run_dir;
    run_id_ = store_.begin_run(run_context(study_, reg_, opt_.command_line));
    state_.assign(plan_.cells.size(), State::pending);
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
      } else if (st == "failed" && !opt_.retry_failed) {
        state_[i] = State::failed;
      } else if (st == "cached") {
        import_cached(i);
      }
    }
    total_ = 0;
    for (size_t i = 0; i < plan_.cells.size(); ++i) total_ += ours_[i];
    start_ = Clock::now();
    while (true) {
      if (g_stop_requested) {
        stop_all();
        summary_.interrupted = true;
        break;
      }
      launch_ready();
      if (running_.empty()) break;
      wait_some();
      display();
    }
    if (opt_.progress_tty) std::cout << std::endl;
    store_.end_run(run_id_, summary_.interrupted ? "interrupted" : summary_.failed ? "finished with failures" : "finished");
    return summary_;
  }

 private:
  json input_cells(const Cell& c) const {
    json out = json::array();
    for (const auto& k : c.inputs) {
      const Cell& in = plan_.at(k);
      fs::path dir = cell_dir(paths_, in);
      std::ifstream f(dir / "done.json");
      json done = json::parse(f, nullptr, false);
      out.push_back({{"key", k}, {"stage", stage_name(in.stage)}, {"kind", in.kind}, {"dir", dir.string()},
                     {"outputs", done.is_object() ? done.value("outputs", json::object()) : json::object()}});
    }
    return out;
  }

  json plugin_files(const Cell& c) const {
    json files = json::object();
    auto add = [&](const char* role, PluginKind kind, const std::string& name) {
      if (const LoadedPlugin* p = reg_.find(kind, name)) files[role] = p->path;
    };
    if (c.spec.contains("task")) {
      const auto& t = c.spec["task"];
      add("task", PluginKind::task, t.is_object() ? t.value("name", "") : t.get<std::string>());
    }
    if (c.spec.contains("backend")) add("backend", PluginKind::backend, c.spec["backend"].value("name", ""));
    if (c.spec.contains("policy")) add("policy", PluginKind::policy, c.spec["policy"].value("name", ""));
    return files;
  }

  CellRow row_for(const Cell& c, const std::string& status, const std::string& reason, double wall, const json& outputs) {
    CellRow r;
    r.key = c.key;
    r.stage = stage_name(c.stage);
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

  // Outputs exist (a killed parent, or another study made them): commit without recomputing.
  void import_cached(size_t i) {
    const Cell& c = plan_.cells[i];
    fs::path dir = cell_dir(paths_, c);
    std::ifstream f(dir / "done.json");
    json done = json::parse(f, nullptr, false);
    if (!done.is_object()) return;  // unreadable marker: leave it pending, it will be redone
    if (finish_success(i, done.value("outputs", json::object()), 0.0)) ++summary_.imported;
  }

  bool finish_success(size_t i, const json& outputs, double wall) {
    const Cell& c = plan_.cells[i];
    std::vector<EpisodeRow> episodes;
    if (c.stage == Stage::eval) {
      std::ifstream f(cell_dir(paths_, c) / outputs.value("episodes", "episodes.json"));
      json rows = json::parse(f, nullptr, false);
      if (!rows.is_array()) {
        finish_failure(i, "episodes.json is missing or unreadable", wall);
        return false;
      }
      for (const auto& r : rows) {
        EpisodeRow e;
        e.cell_key = c.key;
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
    if (c.stage == Stage::eval) {
      const int n = c.spec.value("episodes", 0);
      for (int e = 0; e < n; ++e) {
        EpisodeRow row;
        row.cell_key = c.key;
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
    for (size_t i = 0; i < plan_.cells.size() && static_cast<int>(running_.size()) < jobs_ && !g_stop_requested; ++i) {
      if (state_[i] != State::pending) continue;
      const Cell& c = plan_.cells[i];
      bool ready = true;
      std::string failed_input, missing_input;
      for (const auto& k : c.inputs) {
        State s = state_[plan_.index.at(k)];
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
    const fs::path final_dir = cell_dir(paths_, c);
    const fs::path work = final_dir.string() + ".partial";
    std::error_code ec;
    fs::remove_all(work, ec);
    fs::create_directories(work);
    json spec = c.spec;
    spec["work_dir"] = work.string();
    spec["final_dir"] = final_dir.string();
    spec["input_cells"] = input_cells(c);
    spec["plugin_files"] = plugin_files(c);
    spec["threads"] = threads_per_cell_;
    spec["method"] = c.method;
    const std::string spec_path = (work / "cell.json").string();
    write_file_atomic(spec_path, spec.dump(1));
    Running r;
    r.log = (fs::path(paths_.logs) / fmt::format("{}-{}.log", stage_name(c.stage), c.key)).string();
    auto it = study_.limits.cell_seconds.find(stage_name(c.stage));
    r.limit_s = it != study_.limits.cell_seconds.end() ? it->second : default_limit(c.stage);
    int pipefd[2];
    if (pipe2(pipefd, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
    const std::string exe = self_exe();
    const long long mem = static_cast<long long>(study_.limits.cell_memory_mb) * 1024 * 1024;
    const std::string threads = std::to_string(threads_per_cell_);
    const std::string tunables = glibc_tunables_with_huge_pages();
    pid_t pid = fork();
    if (pid == 0) {
      // child: own process group (Ctrl-C reaches only the parent), dies with the parent
      setpgid(0, 0);
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (getppid() == 1) _exit(kCellError);
      struct rlimit lim {static_cast<rlim_t>(mem), static_cast<rlim_t>(mem)};
      if (mem > 0) setrlimit(RLIMIT_AS, &lim);
      int logfd = ::open(r.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (logfd >= 0) {
        dup2(logfd, STDOUT_FILENO);
        dup2(logfd, STDERR_FILENO);
      }
      dup2(pipefd[1], 3);
      setenv("EQUIVBENCH_PROGRESS_FD", "3", 1);
      setenv("OMP_NUM_THREADS", threads.c_str(), 1);
      setenv("OPENBLAS_NUM_THREADS", threads.c_str(), 1);
      setenv("MKL_NUM_THREADS", threads.c_str(), 1);
      setenv("GLIBC_TUNABLES", tunables.c_str(), 1);  // training's big tensors on huge pages
      // /proc/self/exe is this very binary even if a rebuild has replaced the file on disk since
      execl("/proc/self/exe", exe.c_str(), "exec-cell", spec_path.c_str(), static_cast<char*>(nullptr));
      std::fprintf(stderr, "error: cannot execute %s: %s\n", exe.c_str(), std::strerror(errno));
      _exit(127);
    }
    ::close(pipefd[1]);
    if (pid < 0) {
      ::close(pipefd[0]);
      finish_failure(i, std::string("fork failed: ") + std::strerror(errno), 0.0);
      return;
    }
    r.pid = pid;
    r.progress_fd = pipefd[0];
    fcntl(r.progress_fd, F_SETFL, O_NONBLOCK);
    r.started = Clock::now();
    r.last_plain_print = r.started;
    state_[i] = State::running;
    running_[i] = std::move(r);
    if (!opt_.progress_tty) print_line(fmt::format("start  {} [{}]", c.label(), c.key.substr(0, 8)));
  }

  void read_progress(Running& r) {
    char buf[4096];
    while (true) {
      ssize_t n = ::read(r.progress_fd, buf, sizeof buf);
      if (n <= 0) break;
      r.buffer.append(buf, static_cast<size_t>(n));
    }
    size_t pos;
    while ((pos = r.buffer.find('\n')) != std::string::npos) {
      std::string line = r.buffer.substr(0, pos);
      r.buffer.erase(0, pos + 1);
      double f = 0, l = -1;
      char msg[512] = {0};
      if (std::sscanf(line.c_str(), "progress %lf %lf %511[^\n]", &f, &l, msg) >= 2) {
        r.fraction = f;
        r.loss = l;
        r.message = msg;
      }
    }
  }

  void wait_some() {
    std::vector<pollfd> fds;
    for (auto& [i, r] : running_) fds.push_back({r.progress_fd, POLLIN, 0});
    poll(fds.data(), fds.size(), 200);
    std::vector<size_t> finished;
    for (auto& [i, r] : running_) {
      read_progress(r);
      const double elapsed = std::chrono::duration<double>(Clock::now() - r.started).count();
      if (!r.timed_out && elapsed > r.limit_s) {
        r.timed_out = true;
        r.kill_sent = Clock::now();
        kill(-r.pid, SIGTERM);
      } else if (r.timed_out && Clock::now() - r.kill_sent > std::chrono::seconds(5)) {
        kill(-r.pid, SIGKILL);
      }
      int status = 0;
      pid_t w = waitpid(r.pid, &status, WNOHANG);
      if (w != r.pid) continue;
      read_progress(r);
      ::close(r.progress_fd);
      finished.push_back(i);
      const Cell& c = plan_.cells[i];
      if (r.timed_out) {
        finish_failure(i, fmt::format("time limit of {} s exceeded (log: {})", r.limit_s, r.log), elapsed);
      } else if (WIFSIGNALED(status)) {
        std::string tail = log_tail(r.log);
        finish_failure(i, fmt::format("crashed: killed by {}{} (log: {})", signal_text(WTERMSIG(status)),
                                      tail.empty() ? "" : "; last output: " + tail, r.log),
                       elapsed);
      } else if (WEXITSTATUS(status) == kCellOutOfMemory) {
        finish_failure(i, fmt::format("out of memory (limit {} MB; log: {})", study_.limits.cell_memory_mb, r.log), elapsed);
      } else if (WEXITSTATUS(status) != 0) {
        finish_failure(i, fmt::format("{} (exit {}; log: {})", log_tail(r.log), WEXITSTATUS(status), r.log), elapsed);
      } else {
        // outputs complete: move them into place, then commit the row
        const fs::path final_dir = cell_dir(paths_, c);  // the child renamed its work dir into place
        std::ifstream f(final_dir / "done.json");
        json done = json::parse(f, nullptr, false);
        if (!done.is_object()) {
          finish_failure(i, "the cell exited cleanly but left no done.json (log: " + r.log + ")", elapsed);
        } else if (finish_success(i, done.value("outputs", json::object()), elapsed)) {
          stage_time_[c.stage].first += elapsed;
          stage_time_[c.stage].second += 1;
          print_line(fmt::format("done   {} in {}", c.label(), fmt_duration(elapsed)));
        }
      }
    }
    for (size_t i : finished) running_.erase(i);
  }

  void stop_all() {
    for (auto& [i, r] : running_) kill(-r.pid, SIGTERM);
    auto deadline = Clock::now() + std::chrono::seconds(5);
    for (auto& [i, r] : running_) {
      int status;
      while (waitpid(r.pid, &status, WNOHANG) == 0) {
        if (Clock::now() > deadline) {
          kill(-r.pid, SIGKILL);
          waitpid(r.pid, &status, 0);
          break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
      ::close(r.progress_fd);
      state_[i] = State::pending;  // nothing recorded: the next run redoes it
    }
    running_.clear();
    print_line("interrupted: running cells stopped; run the same command again to resume");
  }

  double eta() const {
    double remaining = 0;
    for (size_t i = 0; i < plan_.cells.size(); ++i) {
      if (state_[i] != State::pending && state_[i] != State::running) continue;
      const Stage s = plan_.cells[i].stage;
      auto it = stage_time_.find(s);
      if (it == stage_time_.end() || it->second.second == 0) return -1;
      double mean = it->second.first / it->second.second;
      if (state_[i] == State::running) {
        const auto& r = running_.at(i);
        remaining += std::max(0.0, mean - std::chrono::duration<double>(Clock::now() - r.started).count());
      } else {
        remaining += mean;
      }
    }
    return remaining / jobs_;
  }

  int settled() const {
    int n = 0;
    for (size_t i = 0; i < plan_.cells.size(); ++i)
      n += ours_[i] && (state_[i] == State::done || state_[i] == State::failed || state_[i] == State::waiting);
    return n;
  }

  void print_line(const std::string& text) {
    if (opt_.progress_tty && drawn_lines_ > 0) {
      std::cout << "\x1b[" << drawn_lines_ << "F\x1b[J";
      drawn_lines_ = 0;
    }
    std::cout << fmt::format("[{:>4}/{}] ", settled(), total_) << text << std::endl;
  }

  void display() {
    const auto now = Clock::now();
    if (opt_.progress_tty) {
      if (drawn_lines_ > 0) std::cout << "\x1b[" << drawn_lines_ << "F\x1b[J";
      std::string stage = running_.empty() ? "-" : stage_name(plan_.cells[running_.begin()->first].stage);
      std::cout << fmt::format("stage {:<8} cells {}/{}  failed {}  elapsed {}  ETA {}\n", stage, settled(), total_,
                               summary_.failed, fmt_duration(std::chrono::duration<double>(now - start_).count()),
                               fmt_duration(eta()));
      drawn_lines_ = 1;
      for (const auto& [i, r] : running_) {
        std::string loss = r.loss >= 0 ? fmt::format(" loss {:.4g}", r.loss) : "";
        std::cout << fmt::format("  {:<48} {:5.1f}%{} {}\n", plan_.cells[i].label(), 100 * r.fraction, loss, r.message);
        ++drawn_lines_;
      }
      std::cout << std::flush;
      return;
    }
    for (auto& [i, r] : running_)
      if (now - r.last_plain_print > std::chrono::seconds(30)) {
        r.last_plain_print = now;
        std::string loss = r.loss >= 0 ? fmt::format(" loss {:.4g}", r.loss) : "";
        print_line(fmt::format("       {} {:.0f}%{} {} (ETA {})", plan_.cells[i].label(), 100 * r.fraction, loss, r.message,
                               fmt_duration(eta())));
      }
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
  std::map<Stage, std::pair<double, int>> stage_time_;
  RunSummary summary_;
  int total_ = 0;
  int drawn_lines_ = 0;
  Clock::time_point start_;
};

}  // namespace

RunSummary run_plan(const Study& study, const Plan& plan, const PluginRegistry& registry, ResultsStore& store,
                    const RunOptions& options) {
  Scheduler s(study, plan, registry, store, options);
  return s.run();
}

}  // namespace equivbench
