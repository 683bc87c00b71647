// equivbench: the command line (README.md, section "The command").
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "cell_exec.h"
#include "datagen.h"
#include "camera.h"
#include "episode.h"
#include "exit_status.h"
#include "fit.h"
#include "picture.h"
#include "equivbench/random.h"
#include "equivbench/params.h"
#include "plan.h"
#include "plugin_loader.h"
#include "report.h"
#ifdef EQUIVBENCH_WITH_REMOTE
#include "robot_protocol.h"
#include "robot_server.h"
#endif
#include "cluster.h"
#include "runner.h"
#include "store.h"
#include "study.h"

namespace fs = std::filesystem;
using namespace equivbench;

namespace {

std::string joined(const std::vector<std::string>& v, const char* sep = ", ") {
  std::string out;
  for (size_t i = 0; i < v.size(); ++i) out += (i ? sep : "") + v[i];
  return out;
}

int cmd_plugins(bool verbose) {
  PluginRegistry reg;
  reg.scan_default();
  std::cout << "plugin path:\n";
  for (const auto& d : reg.searched()) std::cout << "  " << d << (fs::is_directory(d) ? "" : "  (missing)") << "\n";
  for (PluginKind kind : {PluginKind::backend, PluginKind::task, PluginKind::policy}) {
    std::cout << "\n" << kind_name(kind) << " plugins:\n";
    for (const auto& p : reg.plugins()) {
      const auto& d = *p.descriptor;
      if (d.kind != kind) continue;
      std::cout << fmt::format("  {} {}  [{}]\n    {}\n    {}\n", d.name, d.version, joined(d.capabilities), d.doc, p.path);
      if (kind == PluginKind::task)
        std::cout << fmt::format("    evaluation setups: {}; needs a backend with: {}\n", joined(d.task.setups), joined(d.capabilities));
      if (!d.params.empty()) {
        std::cout << "    configuration keys:\n";
        for (const auto& s : d.params)
          std::cout << fmt::format("      {} ({}{}{}): {}\n", s.key, param_type_name(s.type),
                                   s.default_value.empty() ? "" : ", default ", s.default_value, s.doc);
      }
      for (const auto& r : d.recipes) {
        std::cout << fmt::format("    pre-training recipe {}: {}\n", r.name, r.doc);
        if (verbose)
          for (const auto& s : r.params)
            std::cout << fmt::format("      {} ({}, default {}): {}\n", s.key, param_type_name(s.type), s.default_value, s.doc);
      }
    }
  }
  if (!reg.refused().empty()) {
    std::cout << "\nrefused:\n";
    for (const auto& r : reg.refused()) std::cout << "  " << r.reason << "\n";
  }
  return 0;
}

struct StudyArgs {
  std::string file, backend, profile, results = "results";
};

Study load_or_explain(const StudyArgs& a, const PluginRegistry& reg) {
  return load_study(a.file, &reg, a.backend, a.profile);
}

int cmd_plan(const StudyArgs& a) {
  PluginRegistry reg;
  reg.scan_default();
  Study study = load_or_explain(a, reg);
  Plan plan = make_plan(study, reg);
  RunPaths paths = run_paths(study, a.results);
  std::unique_ptr<ResultsStore> store;
  if (fs::exists(paths.store)) store = std::make_unique<ResultsStore>(paths.store);
  std::cout << fmt::format("study {} ({}), profile {}, backend {}: {} cells\n", study.name, study.file,
                           profile_name(study.profile), study.backend, plan.cells.size());
  std::map<std::string, int> counts;
  for (const auto& c : plan.cells) {
    std::string state = "pending";
    if (store) state = cell_state(c, *store, paths);
    else if (fs::exists(fs::path(paths.cache) / stage_name(c.stage) / c.key / "done.json")) state = "cached";
    ++counts[state];
    std::cout << fmt::format("  {}  {:<8} {:<56} {}\n", c.key, stage_name(c.stage), c.label(), state);
  }
  std::cout << "summary:";
  for (const auto& [s, n] : counts) std::cout << " " << n << " " << s;
  std::cout << "\n";
  return 0;
}

int cmd_report(const StudyArgs& a, const std::string& out_dir, std::vector<std::string>* written) {
  PluginRegistry reg;
  reg.scan_default();
  Study study = load_or_explain(a, reg);
  RunPaths paths = run_paths(study, a.results);
  if (!fs::exists(paths.store)) throw std::runtime_error(paths.store + ": no results store (run the study first)");
  ResultsStore store(paths.store);
  *written = write_report(study, collect_report(study, store), out_dir.empty() ? paths.report : out_dir);
  return 0;
}

void print_report_paths(const RunPaths& paths) {
  std::cout << "report: " << (fs::path(paths.report) / "report.html").string() << "\n";
  std::cout << "        " << (fs::path(paths.report) / "report.md").string() << "\n";
}

// Exit status (exit_status.h): done, cells failed, cells waiting, or interrupted.
int cmd_run(const StudyArgs& a, RunOptions opt) {
  PluginRegistry reg;
  reg.scan_default();
  Study study = load_or_explain(a, reg);
  Plan plan = make_plan(study, reg);
  RunPaths paths = run_paths(study, a.results);
  Stage stage;
  parse_stage_option(opt.stage, &stage);  // refuse a bad --stage before any store file is made
  // a shard writes its own store (shared file systems and concurrent SQLite writers do not mix)
  const bool sharded = !opt.shard.empty();
  const std::string store_path = sharded ? shard_store_path(paths, opt.stage, parse_shard(opt.shard)) : paths.store;
  fs::create_directories(fs::path(store_path).parent_path());
  ResultsStore store(store_path);
  opt.results_root = a.results;
  install_stop_handlers();
  std::cout << fmt::format("study {}: {} cells (data {}, pretrain {}, train {}, eval {}), results in {}\n", study.name,
                           plan.cells.size(), plan.count(Stage::data), plan.count(Stage::pretrain),
                           plan.count(Stage::train), plan.count(Stage::eval), paths.run_dir);
  RunSummary s = run_plan(study, plan, reg, store, opt);
  if (s.interrupted) {
    std::cout << "stopped; nothing finished was lost. Resume with the same command.\n";
    return kExitInterrupted;
  }
  std::cout << fmt::format("{} cells ran, {} imported from the cache, {} already done, {} failed\n", s.done - s.imported,
                           s.imported, s.skipped_cached, s.failed);
  if (sharded) {
    std::cout << "shard store: " << store_path << "\nfold the shards with: equivbench merge " << a.file << "\n";
  } else {
    write_report(study, collect_report(study, store), paths.report);
    print_report_paths(paths);
  }
  if (s.waiting) {
    std::cout << s.waiting << " cells wait on inputs of another stage or shard: run those first\n";
    return kExitCellsWaiting;
  }
  return s.failed ? kExitCellsFailed : kExitOk;
}

int cmd_merge(const StudyArgs& a, const std::string& command_line) {
  PluginRegistry reg;
  reg.scan_default();
  Study study = load_or_explain(a, reg);
  RunPaths paths = run_paths(study, a.results);
  fs::create_directories(paths.run_dir);
  ResultsStore store(paths.store);
  const long long run_id = store.begin_run(run_context(study, reg, command_line));
  MergeSummary m = merge_shards(paths, store, run_id);
  store.end_run(run_id, "merged " + std::to_string(m.shard_files.size()) + " shard stores");
  std::cout << fmt::format("merged {} cell rows from {} shard stores into {}", m.cells, m.shard_files.size(), paths.store);
  if (m.kept_done) std::cout << fmt::format(" ({} failed rows not taken: the store has them done)", m.kept_done);
  std::cout << "\n";
  write_report(study, collect_report(study, store), paths.report);
  print_report_paths(paths);
  return 0;
}

int cmd_submit(const StudyArgs& a, bool slurm, const SlurmOptions& o) {
  if (!slurm)
    throw std::invalid_argument("submit needs a scheduler: --slurm (any other scheduler can run `run --stage S --shard i/N`)");
  PluginRegistry reg;
  reg.scan_default();
  Study study = load_or_explain(a, reg);
  Plan plan = make_plan(study, reg);
  RunPaths paths = run_paths(study, a.results);
  std::vector<std::string> run_args = {"--results", fs::absolute(a.results).string()};
  if (!a.profile.empty()) run_args.insert(run_args.end(), {"--profile", a.profile});
  if (!a.backend.empty()) run_args.insert(run_args.end(), {"--backend", a.backend});
  const auto jobs = submit_slurm(study, plan, paths, a.file, run_args, o);
  for (const auto& j : jobs) {
    std::string what = j.array_size ? fmt::format("{} array tasks", j.array_size) : "fold and report";
    std::cout << fmt::format("{:<9} {:<40} {}{}\n", j.stage, j.script, what, j.job_id.empty() ? "" : "  job " + j.job_id);
  }
  if (o.dry_run) std::cout << "dry run: nothing submitted; submit in this order, each after the previous one succeeds\n";
  else std::cout << "watch with: squeue -u $USER; the report is written by the merge job to " << paths.report << "\n";
  return 0;
}

// Loads a task and a backend by name, or explains which is missing.
struct TaskAndBackend {
  const PluginDescriptor* task = nullptr;
  const PluginDescriptor* backend = nullptr;
};
TaskAndBackend find_task_backend(const PluginRegistry& reg, const std::string& task, const std::string& backend) {
  TaskAndBackend out;
  const LoadedPlugin* t = reg.find(PluginKind::task, task);
  const LoadedPlugin* b = reg.find(PluginKind::backend, backend);
  if (!t) throw std::runtime_error("no task plugin '" + task + "' (available: " + joined(reg.names(PluginKind::task)) + ")");
  if (!b) throw std::runtime_error("no backend plugin '" + backend + "' (available: " + joined(reg.names(PluginKind::backend)) + ")");
  out.task = t->descriptor;
  out.backend = b->descriptor;
  for (const auto& cap : t->descriptor->capabilities)
    if (!has_capability(*b->descriptor, cap))
      throw std::runtime_error("backend '" + backend + "' cannot run task '" + task + "': it lacks the '" + cap + "' capability");
  return out;
}

// key=value pairs, checked against the declared parameters.
ParamMap parse_params(const std::vector<std::string>& items, const std::vector<ParamSpec>& specs, const std::string& owner) {
  ParamMap out;
  for (const auto& item : items) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw std::runtime_error("'" + item + "': expected key=value");
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    auto it = std::find_if(specs.begin(), specs.end(), [&](const ParamSpec& s) { return s.key == key; });
    if (it == specs.end()) throw std::runtime_error("'" + key + "': not a parameter of " + owner);
    std::string why;
    if (!param_text_valid(it->type, value, &why)) throw std::runtime_error("'" + key + "': " + why);
    out[key] = value;
  }
  return out;
}

struct ExpertArgs {
  std::string task, setup = "original", backend = "bullet";
  int episodes = 5, first = 0;
  uint64_t seed = 0;
  bool json = false;
  std::vector<std::string> params, backend_params;
};

int cmd_expert(const ExpertArgs& a) {
  PluginRegistry reg;
  reg.scan_default();
  TaskAndBackend tb = find_task_backend(reg, a.task, a.backend);
  auto task = tb.task->create_task();
  const ParamMap params = parse_params(a.params, tb.task->params, "task " + a.task);
  auto backend = tb.backend->create_backend(parse_params(a.backend_params, tb.backend->params, "backend " + a.backend));
  std::string why;
  auto observer = make_observer(*tb.backend, &why);
  if (!observer) throw std::runtime_error(why);
  nlohmann::json rows = nlohmann::json::array();
  double total = 0;
  for (int i = a.first; i < a.first + a.episodes; ++i) {
    const EpisodeRequest req = EpisodeRequest::evaluation(a.seed, a.task, a.setup, i, params);
    EpisodeScene scene;
    if (Status s = task->make_episode(req, &scene); !s) throw std::runtime_error(s.message);
    auto expert = task->make_expert(scene);
    EpisodeOutcome o = run_episode(*task, *backend, *observer, scene,
                                   [&](const Observation& ob, Action* act) { *act = expert->act(ob); return Status::success(); },
                                   req.seed, episode_options(*tb.backend, a.task, req));
    total += o.reward;
    nlohmann::json row = {{"episode", i}, {"reward", o.reward}, {"steps", o.steps}, {"wall_s", o.wall_s},
                          {"failure", o.failure}, {"empty_cloud_events", o.empty_cloud_events}};
    for (const auto& [k, v] : scene.info) row["scene"][k] = v;
    if (!o.final_state.joint_angles.empty()) row["joint_angles"] = o.final_state.joint_angles;
    rows.push_back(row);
    if (!a.json)
      std::cout << fmt::format("{} {} episode {:>3}: reward {:.4f}  steps {}  {:.2f} s{}\n", a.task, a.setup, i, o.reward, o.steps,
                               o.wall_s, o.failure.empty() ? "" : "  " + o.failure);
  }
  if (a.json) std::cout << rows.dump(1) << "\n";
  else std::cout << fmt::format("mean reward {:.4f} over {} episodes\n", total / std::max(1, a.episodes), a.episodes);
  return 0;
}

struct DataArgs {
  std::string task, kind = "demos", backend = "bullet", out;
  int count = 0;
  uint64_t seed = 0;
  std::string demo_length = "sketch";
  std::vector<std::string> params, backend_params;
};

int cmd_data(const DataArgs& a) {
  PluginRegistry reg;
  reg.scan_default();
  TaskAndBackend tb = find_task_backend(reg, a.task, a.backend);
  if (a.kind != "demos" && a.kind != "pretrain") throw std::runtime_error("--kind must be demos or pretrain");
  DataRequest req;
  req.task = tb.task;
  req.backend = tb.backend;
  req.kind = a.kind;
  req.count = a.count > 0 ? a.count : (a.kind == "demos" ? 50 : 200);
  if (a.demo_length != "sketch" && a.demo_length != "horizon") throw std::runtime_error("--demo-length must be sketch or horizon");
  req.demos_to_horizon = a.demo_length == "horizon";
  req.study_seed = a.seed;
  req.task_params = parse_params(a.params, tb.task->params, "task " + a.task);
  req.backend_params = parse_params(a.backend_params, tb.backend->params, "backend " + a.backend);
  req.path = a.out.empty() ? a.task + "-" + a.kind + ".h5" : a.out;
  nlohmann::json summary;
  const bool tty = isatty(STDOUT_FILENO);
  Status s = generate_dataset(req, [&](double f, const std::string& m) {
    if (tty) std::cout << fmt::format("\r{:5.1f}%  {}   ", 100 * f, m) << std::flush;
  }, &summary);
  if (tty) std::cout << "\n";
  if (!s) throw std::runtime_error(s.message);
  std::cout << fmt::format("{}: {} {} kept of {} attempts ({} discarded) in {:.1f} s\n", req.path, summary["kept"].get<int>(),
                           a.kind == "demos" ? "demonstrations" : "groups", summary["attempts"].get<int>(),
                           summary["discarded"].get<int>(), summary["wall_s"].get<double>());
  return 0;
}

struct RecordArgs {
  std::string task, backend = "remote", out;
  int episodes = 10;
  int64_t first = 0;
  uint64_t seed = 0;
  double min_reward = 0.9;
  std::vector<std::string> params, backend_params;
};

std::atomic<bool> g_record_interrupted{false};

int cmd_record(const RecordArgs& a) {
  PluginRegistry reg;
  reg.scan_default();
  TaskAndBackend tb = find_task_backend(reg, a.task, a.backend);
  RecordRequest req;
  req.task = tb.task;
  req.backend = tb.backend;
  req.episodes = a.episodes;
  req.first = a.first;
  req.min_reward = a.min_reward;
  req.study_seed = a.seed;
  req.task_params = parse_params(a.params, tb.task->params, "task " + a.task);
  req.backend_params = parse_params(a.backend_params, tb.backend->params, "backend " + a.backend);
  req.path = a.out;
  req.interrupted = &g_record_interrupted;
  // Ctrl-C ends the recording between control steps: the episode under way is dropped, the rest kept
  struct sigaction sa {};
  sa.sa_handler = [](int) { g_record_interrupted = true; };
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  nlohmann::json summary;
  Status s = record_demonstrations(req, &summary);
  if (!s) throw std::runtime_error(s.message);
  std::cout << fmt::format("{}: {} demonstrations recorded ({} not kept) in {:.1f} s; a study imports them with data.demos_files\n",
                           req.path, summary["kept"].get<int>(), summary["discarded"].get<int>(), summary["wall_s"].get<double>());
  return 0;
}

struct ActArgs {
  std::string checkpoint, cloud, eef, gripper, plugin = "equivact";
  std::vector<std::string> params;
  bool json = false;
};

std::vector<float> parse_floats(const std::string& text, const char* what) {
  std::vector<float> out;
  std::string item;
  for (char c : text + ";") {
    if (c == ',' || c == ';') {
      if (item.empty()) continue;
      char* end = nullptr;
      out.push_back(std::strtof(item.c_str(), &end));
      if (*end != '\0') throw std::runtime_error(std::string(what) + ": '" + item + "' is not a number");
      item.clear();
    } else if (c != ' ') {
      item += c;
    }
  }
  return out;
}

int cmd_act(const ActArgs& a) {
  PluginRegistry reg;
  reg.scan_default();
  const LoadedPlugin* p = reg.find(PluginKind::policy, a.plugin);
  if (!p) throw std::runtime_error("no policy plugin '" + a.plugin + "' (available: " + joined(reg.names(PluginKind::policy)) + ")");
  auto policy = p->descriptor->create_policy();
  if (Status s = policy->load(a.checkpoint, parse_params(a.params, p->descriptor->params, a.plugin), 1); !s)
    throw std::runtime_error(s.message);
  Observation obs;
  if (Status s = load_cloud(a.cloud, &obs.points); !s) throw std::runtime_error(s.message);
  obs.ee_pos = parse_floats(a.eef, "--eef");
  if (obs.ee_pos.empty() || obs.ee_pos.size() % 3 != 0) throw std::runtime_error("--eef: expected x,y,z[;x,y,z]");
  obs.gripper = a.gripper.empty() ? std::vector<float>(obs.ee_pos.size() / 3, 0.f) : parse_floats(a.gripper, "--gripper");
  if (obs.gripper.size() != obs.ee_pos.size() / 3) throw std::runtime_error("--gripper: one value per end-effector");
  policy->reset(0);
  Action act;
  if (Status s = policy->act(obs, &act); !s) throw std::runtime_error(s.message);
  nlohmann::json out = nlohmann::json::array();
  for (size_t e = 0; e < obs.gripper.size(); ++e)
    out.push_back({{"velocity", {act.values[4 * e], act.values[4 * e + 1], act.values[4 * e + 2]}},
                   {"gripper", act.values[4 * e + 3]},
                   {"closed", act.values[4 * e + 3] >= 0.5f}});
  if (a.json) {
    std::cout << out.dump(1) << "\n";
  } else {
    for (size_t e = 0; e < out.size(); ++e)
      std::cout << fmt::format("end-effector {}: velocity ({:+.4f}, {:+.4f}, {:+.4f}) m/s, gripper {:.3f} ({})\n", e,
                               act.values[4 * e], act.values[4 * e + 1], act.values[4 * e + 2], act.values[4 * e + 3],
                               act.values[4 * e + 3] >= 0.5f ? "close" : "open");
  }
  return 0;
}

struct RolloutArgs {
  ExpertArgs episode;  // task, setup, backend, seed, params; `first` is the episode index
  std::string out, plugin, checkpoint;
  std::vector<std::string> policy_params;
  bool images = true;
};

// Saves what the policy saw at every step: the cloud as PCD and the camera's labels as PNG.
class RecordingObserver final : public Observer {
 public:
  RecordingObserver(std::unique_ptr<Observer> own, fs::path dir, bool images)
      : own_(std::move(own)), dir_(std::move(dir)), images_(images) {}
  Status observe(const Backend& backend, const EpisodeScene& scene, Rng& rng, Observation* obs) override {
    Status s = own_ ? own_->observe(backend, scene, rng, obs) : camera_.observe(backend, scene, rng, obs);
    if (!s) return s;
    const std::string stem = fmt::format("step_{:03d}", step_++);
    if (Status w = save_pcd((dir_ / (stem + ".pcd")).string(), obs->points); !w) return w;
    if (!own_ && images_)
      if (Status w = write_label_png((dir_ / (stem + ".png")).string(), camera_.last_image()); !w) return w;
    return Status::success();
  }

 private:
  std::unique_ptr<Observer> own_;  // a backend's own observations; else the camera
  CameraPipeline camera_;
  fs::path dir_;
  bool images_;
  int step_ = 0;
};

int cmd_rollout(const RolloutArgs& a) {
  PluginRegistry reg;
  reg.scan_default();
  TaskAndBackend tb = find_task_backend(reg, a.episode.task, a.episode.backend);
  auto task = tb.task->create_task();
  const ParamMap params = parse_params(a.episode.params, tb.task->params, "task " + a.episode.task);
  auto backend =
      tb.backend->create_backend(parse_params(a.episode.backend_params, tb.backend->params, "backend " + a.episode.backend));
  fs::create_directories(a.out);
  std::unique_ptr<Observer> own;
  if (has_capability(*tb.backend, capability::observation)) {
    std::string why;
    own = make_observer(*tb.backend, &why);
  }
  RecordingObserver observer(std::move(own), a.out, a.images);
  const int i = a.episode.first;
  const std::string& setup = a.episode.setup;
  const EpisodeRequest req = EpisodeRequest::evaluation(a.episode.seed, a.episode.task, setup, i, params);
  EpisodeScene scene;
  if (Status s = task->make_episode(req, &scene); !s) throw std::runtime_error(s.message);
  Controller controller;
  std::unique_ptr<Expert> expert;
  std::unique_ptr<Policy> policy;
  if (a.plugin.empty()) {
    expert = task->make_expert(scene);
    controller = [&](const Observation& ob, Action* act) { *act = expert->act(ob); return Status::success(); };
  } else {
    const LoadedPlugin* p = reg.find(PluginKind::policy, a.plugin);
    if (!p) throw std::runtime_error("no policy plugin '" + a.plugin + "'");
    policy = p->descriptor->create_policy();
    if (Status s = policy->load(a.checkpoint, parse_params(a.policy_params, p->descriptor->params, a.plugin), 1); !s)
      throw std::runtime_error(s.message);
    policy->reset(stream_seed(req.seed, "policy"));
    controller = [&](const Observation& ob, Action* act) { return policy->act(ob, act); };
  }
  // one CSV row per control step: gripper positions, the executed action, joint angles, reward
  std::ofstream csv(fs::path(a.out) / "steps.csv");
  csv << "t,reward";
  for (size_t e = 0; e < scene.scene.grippers.size(); ++e) csv << fmt::format(",x{0},y{0},z{0},vx{0},vy{0},vz{0},g{0}", e);
  for (size_t h = 0; h < scene.scene.hinges.size(); ++h) csv << ",q" << h;
  csv << "\r\n";
  EpisodeOptions opt = episode_options(*tb.backend, a.episode.task, req);
  opt.on_step = [&](const Observation& ob, const Action& act, const WorldState& st) {
    csv << ob.t << "," << task->reward(scene, st);
    for (size_t e = 0; e < scene.scene.grippers.size(); ++e) {
      for (int d = 0; d < 3; ++d) csv << "," << st.gripper_positions[3 * e + d];
      for (int d = 0; d < 4; ++d) csv << "," << act.values[4 * e + d];
    }
    for (double q : st.joint_angles) csv << "," << q;
    csv << "\r\n";
  };
  EpisodeOutcome o = run_episode(*task, *backend, observer, scene, controller, req.seed, opt);
  nlohmann::json summary = {{"task", a.episode.task}, {"setup", setup}, {"episode", i}, {"reward", o.reward},
                            {"steps", o.steps}, {"failure", o.failure}, {"wall_s", o.wall_s}, {"scene", scene.info}};
  std::ofstream(fs::path(a.out) / "summary.json") << summary.dump(1) << "\n";
  std::cout << fmt::format("{} {} episode {}: reward {:.4f}, {} steps{}; clouds, pictures and steps.csv in {}\n",
                           a.episode.task, setup, i, o.reward, o.steps, o.failure.empty() ? "" : " (" + o.failure + ")", a.out);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"EquivBench: the EquivAct comparison matrix as a benchmark harness"};
  app.footer(exit_status_help());
  app.require_subcommand(1);
  std::string command_line;
  for (int i = 0; i < argc; ++i) command_line += (i ? " " : "") + std::string(argv[i]);

  bool verbose = false;
  auto* plugins = app.add_subcommand("plugins", "list every plugin on the plugin path, and the refused ones");
  plugins->add_flag("-v,--verbose", verbose, "also list recipe parameters");

  StudyArgs sa;
  auto add_study = [&sa](CLI::App* sub) {
    sub->add_option("study", sa.file, "study file (YAML)")->required()->check(CLI::ExistingFile);
    sub->add_option("--backend", sa.backend, "run on another backend plugin");
    sub->add_option("--profile", sa.profile, "smoke, quick or paper");
    sub->add_option("--results", sa.results, "results root (cache/ and one folder per study)");
  };
  auto* plan = app.add_subcommand("plan", "print the matrix: every cell, its key, stage and state");
  add_study(plan);

  RunOptions ro;
  ro.command_line = command_line;
  auto* run = app.add_subcommand("run", "run what is not done, then write the report");
  add_study(run);
  run->add_option("-j,--jobs", ro.jobs, "cells at once (default: number of cores)");
  run->add_option("--threads", ro.threads, "total thread budget split between cells (default: cores)");
  run->add_flag("--retry-failed", ro.retry_failed, "run failed cells again");
  run->add_option("--stage", ro.stage, "run only this stage's cells: data, pretrain, train or eval");
  run->add_option("--shard", ro.shard, "i/N: run only every N-th cell (of --stage), into its own store (for schedulers)");
  bool plain = false;
  run->add_flag("--plain", plain, "plain progress lines even on a terminal");

  std::string out_dir;
  auto* report = app.add_subcommand("report", "write report.md, report.html, SVG figures, results.json and results.csv");
  add_study(report);
  report->add_option("--out", out_dir, "output directory (default: <results>/<study>/report)");

  auto* merge = app.add_subcommand("merge", "fold the shard stores of a sharded run into the study's store, then report");
  add_study(merge);

  bool slurm = false;
  SlurmOptions so;
  auto* submit = app.add_subcommand("submit", "write and submit one Slurm job array per stage, then a merge job");
  add_study(submit);
  submit->add_flag("--slurm", slurm, "submit to Slurm (the supported cluster engine)");
  submit->add_option("--shards", so.shards, "array tasks per stage at most (default 4)");
  submit->add_option("--cpus-per-task", so.cpus_per_task, "cells each array task runs at once (default 2)");
  submit->add_option("--partition", so.partition, "Slurm partition");
  submit->add_option("--account", so.account, "Slurm account");
  submit->add_option("--time", so.time_limit, "Slurm time limit per array task, e.g. 04:00:00");
  submit->add_option("--mem", so.memory, "Slurm memory per array task, e.g. 8G");
  submit->add_option("--sbatch", so.extra, "another #SBATCH option, verbatim (repeatable)");
  submit->add_flag("--dry-run", so.dry_run, "write the job scripts and print them; submit nothing");

  ExpertArgs ea;
  auto* expert = app.add_subcommand("expert", "run the scripted expert of a task and print each episode's final reward");
  expert->add_option("--task", ea.task, "task plugin")->required();
  expert->add_option("--setup", ea.setup, "evaluation setup (default original)");
  expert->add_option("--episodes", ea.episodes, "episodes (default 5)");
  expert->add_option("--first", ea.first, "index of the first episode (default 0)");
  expert->add_option("--backend", ea.backend, "backend plugin (default bullet)");
  expert->add_option("--seed", ea.seed, "study seed (default 0)");
  expert->add_option("--param", ea.params, "task parameter key=value (repeatable)");
  expert->add_option("--backend-param", ea.backend_params, "backend parameter key=value (repeatable; `plugins` lists them)");
  expert->add_flag("--json", ea.json, "print JSON");

  DataArgs da;
  auto* data = app.add_subcommand("data", "write a task's demonstrations or pre-training samples to an HDF5 dataset");
  data->add_option("--task", da.task, "task plugin")->required();
  data->add_option("--kind", da.kind, "demos or pretrain (default demos)");
  data->add_option("--count", da.count, "demonstrations, or pre-training episodes (default 50 / 200)");
  data->add_option("--backend", da.backend, "backend plugin (default bullet)");
  data->add_option("--seed", da.seed, "study seed (default 0)");
  data->add_option("--param", da.params, "task parameter key=value (repeatable)");
  data->add_option("--backend-param", da.backend_params, "backend parameter key=value (repeatable; `plugins` lists them)");
  data->add_option("--out", da.out, "output file (default <task>-<kind>.h5)");
  data->add_option("--demo-length", da.demo_length, "demonstrations end with the expert's sketch (default) or go on to the horizon");

  RecordArgs rca;
  auto* record = app.add_subcommand("record", "record teleoperated demonstrations from a robot into a demonstrations file (docs/hardware.md)");
  record->add_option("--task", rca.task, "task plugin")->required();
  record->add_option("--out", rca.out, "demonstrations file to write (HDF5)")->required();
  record->add_option("--episodes", rca.episodes, "episodes to record (default 10)");
  record->add_option("--first", rca.first, "index of the first episode: its scene and seeds (default 0)");
  record->add_option("--seed", rca.seed, "study seed the scenes are drawn with (default 0)");
  record->add_option("--min-reward", rca.min_reward, "keep only episodes scoring at least this (default 0.9, as generated demos)");
  record->add_option("--backend", rca.backend, "backend plugin with the teleop capability (default remote)");
  record->add_option("--param", rca.params, "task parameter key=value (repeatable)");
  record->add_option("--backend-param", rca.backend_params, "backend parameter key=value, e.g. endpoint=tcp://robot:5555 (repeatable)");

  ActArgs aa;
  auto* actc = app.add_subcommand("act", "print the action a trained policy takes for one observation read from files");
  actc->add_option("--checkpoint", aa.checkpoint, "policy checkpoint")->required();
  actc->add_option("--cloud", aa.cloud, "segmented point cloud, .pcd or .ply, world frame")->required();
  actc->add_option("--eef", aa.eef, "end-effector positions x,y,z[;x,y,z]")->required();
  actc->add_option("--gripper", aa.gripper, "gripper states g[,g] (default open)");
  actc->add_option("--policy", aa.plugin, "policy plugin (default equivact)");
  actc->add_option("--param", aa.params, "policy parameter key=value (repeatable)");
  actc->add_flag("--json", aa.json, "print JSON");

  FitOptions fo;
  std::vector<std::string> fit_params;
  bool fit_json = false;
  auto* fit = app.add_subcommand("fit", "how well a trained policy reproduces demonstrations, open loop, by phase of the demo");
  fit->add_option("--checkpoint", fo.checkpoint, "policy checkpoint")->required();
  fit->add_option("--demos", fo.demos, "demonstrations (HDF5), e.g. a data cell's dataset.h5")->required();
  fit->add_option("--policy", fo.plugin, "policy plugin (default equivact)");
  fit->add_option("--param", fit_params, "policy parameter key=value (repeatable)");
  fit->add_option("--phases", fo.phases, "bins of normalised demonstration time (default 10)");
  fit->add_flag("--json", fit_json, "print JSON");

  RolloutArgs ra;
  auto* rollout = app.add_subcommand("rollout", "run one episode, writing its point clouds (PCD) and a picture (PNG) per step");
  rollout->add_option("--task", ra.episode.task, "task plugin")->required();
  rollout->add_option("--setup", ra.episode.setup, "evaluation setup (default original)");
  rollout->add_option("--episode", ra.episode.first, "episode index (default 0)");
  rollout->add_option("--backend", ra.episode.backend, "backend plugin (default bullet)");
  rollout->add_option("--seed", ra.episode.seed, "study seed (default 0)");
  rollout->add_option("--param", ra.episode.params, "task parameter key=value (repeatable)");
  rollout->add_option("--backend-param", ra.episode.backend_params, "backend parameter key=value (repeatable; `plugins` lists them)");
  rollout->add_option("--policy", ra.plugin, "policy plugin (default: the task's expert)");
  rollout->add_option("--checkpoint", ra.checkpoint, "the policy's checkpoint");
  rollout->add_option("--policy-param", ra.policy_params, "policy parameter key=value (repeatable)");
  rollout->add_option("--out", ra.out, "output directory")->required();
  rollout->add_flag("!--no-images", ra.images, "skip the PNG pictures");

#ifdef EQUIVBENCH_WITH_REMOTE
  RobotServerOptions rs;
  std::vector<std::string> rs_backend_params;
  auto* robot_server = app.add_subcommand("robot-server", "serve a simulated robot over the robot protocol (docs/hardware.md)");
  robot_server->add_option("--endpoint", rs.endpoint, "ZeroMQ address to bind (default tcp://127.0.0.1:5555)");
  robot_server->add_option("--backend", rs.backend, "physics backend plugin that simulates the robot's world (default bullet)");
  robot_server->add_option("--backend-param", rs_backend_params, "backend parameter key=value (repeatable)");
  robot_server->add_option("--name", rs.robot, "robot name reported to clients");
  robot_server->add_flag("--realtime", rs.realtime, "move on the wall clock, as hardware does (default: lock-step, deterministic)");
  robot_server->add_option("--watchdog-ms", rs.watchdog_ms, "stop every end effector this long after the last valid command (default 200)");
  robot_server->add_option("--max-speed", rs.max_speed, "refuse commands faster than this, m/s per component (default 1)");
  robot_server->add_flag("--score", rs.score, "score episodes on the robot side with the task's reward");
  robot_server->add_option("--teleop", rs.teleop, "who drives teleoperated episodes (`equivbench record`): expert (the task's scripted expert) or none")
      ->check(CLI::IsMember({"expert", "none"}));
  robot_server->add_flag("--like-hardware", rs.like_hardware, "cannot reset (an operator sets up) and reports no world state");
  robot_server->add_option("--curve-secret", rs.curve_secret, "the robot's CURVE key pair (NAME.key_secret from robot-keys); needed off loopback");
  robot_server->add_option("--authorized-keys", rs.authorized_keys, "directory of the clients' public keys (*.key) the robot admits");
  robot_server->add_option("--point-noise", rs.point_noise_std, "Gaussian noise per point coordinate, m (default 0)");
  robot_server->add_option("--drop-points", rs.drop_fraction, "fraction of cloud points dropped (default 0)");
  robot_server->add_option("--capture-latency-ms", rs.capture_latency_ms, "delay before each capture (default 0)");
  robot_server->add_option("--command-latency-ms", rs.command_latency_ms, "delay before each command is executed (default 0)");
  std::string keys_dir = ".", keys_name;
  auto* robot_keys = app.add_subcommand("robot-keys", "write a CURVE key pair for a robot or a client (NAME.key public, NAME.key_secret private)");
  robot_keys->add_option("--name", keys_name, "file name stem, e.g. robot or harness")->required();
  robot_keys->add_option("--dir", keys_dir, "directory to write to (default .)");
#endif

  std::string spec;
  auto* exec = app.add_subcommand("exec-cell", "run one cell (the runner's child process)");
  exec->group("");  // internal
  exec->add_option("spec", spec)->required();

  CLI11_PARSE(app, argc, argv);
  try {
    if (*plugins) return cmd_plugins(verbose);
    if (*plan) return cmd_plan(sa);
    if (*run) {
      ro.progress_tty = !plain && isatty(STDOUT_FILENO);
      return cmd_run(sa, ro);
    }
    if (*merge) return cmd_merge(sa, command_line);
    if (*submit) return cmd_submit(sa, slurm, so);
    if (*report) {
      std::vector<std::string> written;
      int rc = cmd_report(sa, out_dir, &written);
      for (const auto& w : written) std::cout << w << "\n";
      return rc;
    }
    if (*expert) return cmd_expert(ea);
    if (*actc) return cmd_act(aa);
    if (*data) return cmd_data(da);
    if (*record) return cmd_record(rca);
    if (*rollout) return cmd_rollout(ra);
    if (*fit) {
      PluginRegistry reg;
      reg.scan_default();
      const LoadedPlugin* p = reg.find(PluginKind::policy, fo.plugin);
      if (!p) throw std::runtime_error("no policy plugin '" + fo.plugin + "' (available: " + joined(reg.names(PluginKind::policy)) + ")");
      fo.params = parse_params(fit_params, p->descriptor->params, fo.plugin);
      return cmd_fit(*p->descriptor, fo, fit_json);
    }
    if (*exec) return exec_cell(spec);
#ifdef EQUIVBENCH_WITH_REMOTE
    if (*robot_keys) {
      robot::CurveKeys keys;
      if (Status s = robot::write_key_pair(keys_dir, keys_name, &keys); !s) throw std::runtime_error(s.message);
      std::cout << fmt::format("{0}/{1}.key: public key {2} (give it to the other end)\n{0}/{1}.key_secret: keep it here, mode 0600\n",
                               keys_dir, keys_name, keys.public_key);
      return 0;
    }
    if (*robot_server) {
      PluginRegistry reg;
      reg.scan_default();
      const LoadedPlugin* b = reg.find(PluginKind::backend, rs.backend);
      if (!b) throw std::runtime_error("no backend plugin '" + rs.backend + "' (available: " + joined(reg.names(PluginKind::backend)) + ")");
      rs.backend_params = parse_params(rs_backend_params, b->descriptor->params, "backend " + rs.backend);
      return serve_robot_until_signalled(rs, reg);
    }
#endif
  } catch (const StudyError& e) {
    std::cerr << "error: " << e.what() << "\nnothing was run.\n";
    return kExitInvalidStudy;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitError;
  }
  return 0;
}
