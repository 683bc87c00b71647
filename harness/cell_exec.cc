#include "cell_exec.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <new>
#include <optional>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "atomic_file.h"
#include "cache_entry.h"
#include "cell_spec.h"
#include "datagen.h"
#include "episode.h"
#include "equivbench/dataset.h"
#include "equivbench/interfaces.h"
#include "equivbench/random.h"
#include "picture.h"
#include "plugin_loader.h"
#ifdef EQUIVBENCH_WITH_VIDEO
#include "video.h"
#endif

namespace fs = std::filesystem;
using nlohmann::json;

namespace equivbench {
namespace {

// Progress lines to the parent: "progress <fraction> <loss> <message>". It also keeps when the first and
// the last report came: the span between them is the cell's loop without its set-up, which
// `plan --estimate` prices per step or episode (done.json "progress_span").
class ProgressPipe {
 public:
  explicit ProgressPipe(std::chrono::steady_clock::time_point started) : started_(started) {
    if (const char* fd = std::getenv("EQUIVBENCH_PROGRESS_FD")) out_ = fdopen(std::atoi(fd), "w");
  }
  ~ProgressPipe() {
    if (out_) std::fclose(out_);
  }
  json span() const {
    if (reports_ < 2) return nullptr;
    return {{"first_fraction", first_.first},
            {"first_s", first_.second},
            {"last_fraction", last_.first},
            {"last_s", last_.second}};
  }
  void send(const Progress& p) {
    last_ = {p.fraction, std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count()};
    if (reports_++ == 0) first_ = last_;
    if (!out_) return;
    std::string msg = p.message;
    for (char& c : msg)
      if (c == '\n') c = ' ';
    std::fprintf(out_, "progress %.6f %.6g %s\n", p.fraction, p.loss, msg.c_str());
    std::fflush(out_);
  }

 private:
  FILE* out_ = nullptr;
  std::chrono::steady_clock::time_point started_;
  std::pair<double, double> first_, last_;  // fraction, seconds since the cell started
  int reports_ = 0;
};

struct CellFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

const PluginDescriptor& load_one(const CellRun& run, const char* role, PluginKind kind) {
  const auto it = run.plugin_files.find(role);
  const std::string path = it == run.plugin_files.end() ? "" : it->second;
  LoadedPlugin plugin;
  std::string why;
  if (path.empty()) throw CellFailure(std::string("no ") + role + " plugin given to this cell");
  if (!load_plugin_file(path, &plugin, &why)) throw CellFailure(why);
  if (plugin.descriptor->kind != kind) throw CellFailure(path + ": not a " + kind_name(kind) + " plugin");
  return *plugin.descriptor;
}

void check(const Status& s) {
  if (!s) throw CellFailure(s.message);
}

// Imported demonstrations (data.demos_files): checked demo by demo, then copied in as the cell's dataset.
json import_demos(const std::string& file, const PluginDescriptor& task, const fs::path& work) {
  DatasetReader reader;
  check(reader.open(file));
  const auto& texts = reader.file_attributes().texts;
  if (auto t = texts.find("task"); t != texts.end() && t->second != task.name)
    throw CellFailure(file + ": holds demonstrations of task '" + t->second + "', not '" + task.name + "'");
  if (reader.num_demos() == 0) throw CellFailure(file + ": holds no demonstrations");
  auto finite = [](const std::vector<float>& v) {
    return std::all_of(v.begin(), v.end(), [](float x) { return std::isfinite(x); });
  };
  for (int i = 0; i < reader.num_demos(); ++i) {
    DemoRecord d;
    check(reader.read_demo(i, &d));
    const std::string where = file + ": demo_" + std::to_string(i) + ": ";
    if (d.effectors != task.task.effectors)
      throw CellFailure(where + std::to_string(d.effectors) + " end effectors; task '" + task.name + "' has " +
                        std::to_string(task.task.effectors));
    const size_t T = d.steps, N = d.points, E = d.effectors;
    if (T == 0 || d.obs_points.size() != T * N * 3 || d.obs_ee_pos.size() != T * E * 3 || d.actions.size() != T * 4 * E)
      throw CellFailure(where + "array shapes do not match its " + std::to_string(T) + " steps, " + std::to_string(N) +
                        " points");
    if (!finite(d.obs_points) || !finite(d.obs_ee_pos) || !finite(d.actions))
      throw CellFailure(where + "a point, end-effector position or action is not finite");
  }
  fs::copy_file(file, work / "dataset.h5", fs::copy_options::overwrite_existing);
  std::cout << "imported " << reader.num_demos() << " demonstrations from " << file << std::endl;
  return {{"dataset", "dataset.h5"}, {"imported_from", file}, {"demos", reader.num_demos()}};
}

json run_data(const CellRun& run, const fs::path& work, ProgressPipe& progress) {
  const CellSpec& spec = run.spec;
  if (!spec.demos_file.empty()) return import_demos(spec.demos_file, load_one(run, "task", PluginKind::task), work);
  DataRequest req;
  req.task = &load_one(run, "task", PluginKind::task);
  req.backend = &load_one(run, "backend", PluginKind::backend);
  req.kind = spec.kind;
  req.count = spec.count;
  req.demos_to_horizon = spec.demos_to_horizon;
  req.demo_noise = spec.demo_noise;
  req.demo_views = spec.demo_views;
  req.study_seed = spec.study_seed;
  req.task_params = spec.task_params;
  req.backend_params = spec.backend_params;
  req.path = (work / "dataset.h5").string();
  json summary;
  check(generate_dataset(
      req,
      [&](double f, const std::string& m) {
        progress.send({f, -1, m});
      },
      &summary));
  summary["dataset"] = "dataset.h5";
  return summary;
}

// The learning curve of a training cell: every loss its Progress reports, and the metrics the plugin
// wrote to kMetricsFile; stored with the cell's outputs ({"loss": [[fraction, value], ...], ...}).
struct Curve {
  json points = json::object();
  void add(const std::string& name, double fraction, double value) {
    if (std::isfinite(fraction) && std::isfinite(value)) points[name].push_back({fraction, value});
  }
  json finish(const fs::path& work) {
    if (std::ifstream in(work / kMetricsFile); in)
      for (std::string line; std::getline(in, line);) {
        const json m = json::parse(line, nullptr, false);
        if (m.is_object() && m.value("name", json()).is_string() && m.value("fraction", json()).is_number() &&
            m.value("value", json()).is_number())
          add(m["name"], m["fraction"], m["value"]);
      }
    return points;
  }
};

TrainContext train_context(const CellRun& run, const fs::path& work, ProgressPipe& progress, Curve& curve) {
  TrainContext ctx;
  ctx.task = run.spec.task.name;
  ctx.method = run.spec.method;
  ctx.out_dir = work.string();
  ctx.params = run.spec.params;
  ctx.seed = run.spec.seed;
  ctx.threads = run.threads;
  ctx.recipe = run.spec.recipe;
  if (auto d = run.input_output(Stage::data, "demos", "dataset"); !d.empty()) ctx.demo_datasets = {d};
  if (auto d = run.input_output(Stage::data, "pretrain", "dataset"); !d.empty()) ctx.pretrain_datasets = {d};
  ctx.pretrained = run.input_output(Stage::pretrain, "", "checkpoint");
  ctx.progress = [&progress, &curve](const Progress& p) {
    progress.send(p);
    if (p.loss >= 0) curve.add("loss", p.fraction, p.loss);
  };
  ctx.log = [](const std::string& line) { std::cout << line << std::endl; };
  return ctx;
}

// A pretrain or train cell: the policy plugin learns from the input datasets (and the pre-trained
// checkpoint) and names the checkpoint it wrote.
json run_learning(const CellRun& run, const fs::path& work, ProgressPipe& progress) {
  const PluginDescriptor& d = load_one(run, "policy", PluginKind::policy);
  auto policy = d.create_policy();
  std::string ckpt;
  Curve curve;
  const TrainContext ctx = train_context(run, work, progress, curve);
  check(run.spec.stage == Stage::pretrain ? policy->pretrain(ctx, &ckpt) : policy->train(ctx, &ckpt));
  if (!fs::exists(ckpt)) throw CellFailure("the policy reported checkpoint " + ckpt + " but did not write it");
  return {{"checkpoint", fs::relative(ckpt, work).string()}, {"curve", curve.finish(work)}};
}

// The first and the worst episode of an evaluation cell, filmed (docs/results.md, "Rollout videos"): the
// frames of the running episode are kept until it ends; the first is kept, and the worst so far.
class Films {
 public:
  Films(bool wanted, fs::path work) : work_(std::move(work)) {
#ifdef EQUIVBENCH_WITH_VIDEO
    on_ = wanted;
#else
    if (wanted)
      std::cout << "this build has no video support (EQUIVBENCH_WITH_VIDEO=OFF): no rollout videos" << std::endl;
#endif
  }
  bool on() const { return on_; }
  void start(int) { current_.clear(); }
  void frame(const EpisodeScene& scene, const DepthImage* picture, const Observation& obs, double reward) {
    current_.push_back(
        rollout_frame(scene.camera, picture, obs, static_cast<int>(current_.size()) + 1, scene.horizon, reward));
  }
  void finish(int episode, double reward) {
    if (!on_ || current_.empty()) return;
    if (!first_) {
      first_ = Film{episode, reward, std::move(current_)};
    } else if (!worst_ ? reward < first_->reward : reward < worst_->reward) {
      worst_ = Film{episode, reward, std::move(current_)};
    }
    current_.clear();
  }
  // Encodes the films; a video that cannot be written is reported in the log, never fails the cell.
  json write() {
    json out = json::array();
#ifdef EQUIVBENCH_WITH_VIDEO
    for (auto [film, role] : {std::pair{&first_, "first"}, std::pair{&worst_, "worst"}}) {
      if (!*film) continue;
      const std::string name = fmt::format("episode-{}.webm", (*film)->episode);
      if (Status s = write_webm((work_ / name).string(), (*film)->frames, kFramesPerSecond); !s) {
        std::cout << "warning: no video of episode " << (*film)->episode << ": " << s.message << std::endl;
        continue;
      }
      out.push_back({{"episode", (*film)->episode}, {"reward", (*film)->reward}, {"role", role}, {"file", name}});
    }
#endif
    return out;
  }

 private:
  static constexpr int kFramesPerSecond = 5;  // the control rate of the tasks (0.2 s a step): real time
  struct Film {
    int episode;
    double reward;
    std::vector<RgbImage> frames;
  };
  fs::path work_;
  bool on_ = false;
  std::vector<RgbImage> current_;
  std::optional<Film> first_, worst_;
};

json run_eval(const CellRun& run, const fs::path& work, ProgressPipe& progress) {
  const CellSpec& spec = run.spec;
  const PluginDescriptor& task_d = load_one(run, "task", PluginKind::task);
  const PluginDescriptor& backend_d = load_one(run, "backend", PluginKind::backend);
  auto task = task_d.create_task();
  const ParamMap& task_params = spec.task_params;
  auto backend = backend_d.create_backend(spec.backend_params);
  std::string why;
  auto observer = make_observer(backend_d, &why);
  if (!observer) throw CellFailure(why);
  const bool oracle = spec.oracle;
  std::unique_ptr<Policy> policy;
  if (!oracle) {
    const PluginDescriptor& d = load_one(run, "policy", PluginKind::policy);
    policy = d.create_policy();
    check(policy->load(run.input_output(Stage::train, "", "checkpoint"), spec.params, run.threads));
  }
  const std::string& setup = spec.setup;
  const int episodes = spec.episodes;
  const uint64_t study_seed = spec.study_seed;
  // Finished episodes survive a failed or interrupted cell (a lost robot, an aborted episode, Ctrl-C):
  // the rerun starts at the next unfinished episode, never in the middle of one. Episodes are
  // independent (each has its own seed and a freshly built world), so the result is the same.
  const fs::path kept_file = run.final_dir + ".episodes.jsonl";
  std::map<int, json> kept;
  if (std::ifstream in(kept_file); in)
    for (std::string line; std::getline(in, line);) {
      const json row = json::parse(line, nullptr, false);
      if (!row.is_discarded() && row.contains("episode"))
        kept[row["episode"].get<int>()] = row;  // a torn last line is dropped
    }
  if (!kept.empty())
    std::cout << kept.size() << " finished episodes kept from an earlier run (" << kept_file.string() << ")"
              << std::endl;
  std::FILE* keep = std::fopen(kept_file.c_str(), "a");
  if (!keep) throw CellFailure("cannot append to " + kept_file.string());
  json rows = json::array();
  Films films(run.videos, work);
  for (int i = 0; i < episodes; ++i) {
    if (kept.count(i)) {
      rows.push_back(kept[i]);
      continue;
    }
    const EpisodeRequest req = EpisodeRequest::evaluation(study_seed, task_d.name, setup, i, task_params);
    EpisodeScene scene;
    check(task->make_episode(req, &scene));
    std::unique_ptr<Expert> expert;
    Controller controller;
    if (oracle) {
      expert = task->make_expert(scene);
      controller = [&](const Observation& ob, Action* a) {
        *a = expert->act(ob);
        return Status::success();
      };
    } else {
      policy->reset(stream_seed(req.seed, "policy"));
      controller = [&](const Observation& ob, Action* a) { return policy->act(ob, a); };
    }
    EpisodeOptions options = episode_options(backend_d, task_d.name, req);
    films.start(i);
    if (films.on())
      options.on_step = [&](const Observation& ob, const Action&, const WorldState& st) {
        films.frame(scene, observer->last_image(), ob,
                    state_is_complete(scene.scene, st) ? task->reward(scene, st) : std::nan(""));
      };
    EpisodeOutcome o = run_episode(*task, *backend, *observer, scene, controller, req.seed, options);
    films.finish(i, o.reward);
    if (o.failure.find(kBackendUnavailable) != std::string::npos)
      throw CellFailure("episode " + std::to_string(i) + " aborted: " + o.failure + " (" + std::to_string(rows.size()) +
                        " finished episodes are kept; --retry-failed resumes at this one)");
    json row = {{"episode", i},
                {"reward", o.reward},
                {"steps", o.steps},
                {"wall_s", o.wall_s},
                {"failure", o.failure},
                {"info", {{"empty_cloud_events", o.empty_cloud_events}, {"nonfinite_actions", o.nonfinite_actions}}}};
    row["info"]["episode_seed"] = req.seed;
    row["info"]["scene"] = scene.info;  // the sampled pose, scales and offsets, for the per-episode export
    if (!o.scored_by.empty()) row["info"]["scored_by"] = o.scored_by;  // a robot or an operator scored it
    if (o.dropped_points > 0) row["info"]["dropped_points"] = o.dropped_points;
    for (const TaskMetric& m : o.metrics) row["info"]["metrics"][m.name] = m.value;
    for (size_t j = 0; j < o.final_state.joint_angles.size(); ++j)
      row["info"]["joint_" + std::to_string(j)] = o.final_state.joint_angles[j];
    rows.push_back(row);
    const std::string line = row.dump() + "\n";
    std::fwrite(line.data(), 1, line.size(), keep);
    std::fflush(keep);
    ::fsync(fileno(keep));
    std::cout << "episode " << i << ": reward " << o.reward << " steps " << o.steps << " " << o.failure << std::endl;
    progress.send({static_cast<double>(i + 1) / episodes, -1,
                   "episode " + std::to_string(i + 1) + "/" + std::to_string(episodes)});
  }
  std::fclose(keep);
  write_file_atomic((work / "episodes.json").string(), rows.dump(1));
  json outputs = {{"episodes", "episodes.json"}};
  if (films.on()) outputs["videos"] = films.write();
  return outputs;
}

}  // namespace

int exec_cell(const std::string& spec_path) {
  const auto started = std::chrono::steady_clock::now();
  ProgressPipe progress(started);
  try {
    std::ifstream in(spec_path);
    if (!in) throw CellFailure(spec_path + ": cannot read cell spec");
    const CellRun run = run_from_document(json::parse(in));
    const fs::path work = run.work_dir;
    fs::create_directories(work);
    const Stage stage = run.spec.stage;
    // testing aid: slow every cell down so that interruption tests can stop a run mid-matrix
    if (const char* delay = std::getenv("EQUIVBENCH_TEST_CELL_DELAY_MS")) ::usleep(1000 * std::atoi(delay));
    std::cout << "cell " << run.spec.key << " (" << stage_name(stage) << ")" << std::endl;
    if (const char* t = std::getenv("GLIBC_TUNABLES")) std::cout << "GLIBC_TUNABLES=" << t << std::endl;
    json outputs;
    switch (stage) {
      case Stage::data:
        outputs = run_data(run, work, progress);
        break;
      case Stage::pretrain:
      case Stage::train:
        outputs = run_learning(run, work, progress);
        break;
      case Stage::eval:
        outputs = run_eval(run, work, progress);
        break;
    }
    // done.json last: its presence is what marks the outputs complete
    // compute_s: what the cell took, so that a later run's ETA knows the stage's cost before it runs one
    write_file_atomic(
        (work / "done.json").string(),
        json{{"key", run.spec.key},
             {"outputs", outputs},
             {"files", file_manifest(work)},
             {"compute_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count()},
             {"progress_span", progress.span()}}
            .dump(1));
    // move the finished outputs into place; from here on the cell exists even if the parent dies
    const fs::path final_dir = run.final_dir;
    fs::remove_all(final_dir);
    fs::rename(work, final_dir);
    fs::remove(final_dir.string() + ".episodes.jsonl");  // folded into episodes.json
    return kCellOk;
  } catch (const std::bad_alloc&) {
    std::cerr << "error: out of memory" << std::endl;
    return kCellOutOfMemory;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << std::endl;
    return kCellError;
  }
}

}  // namespace equivbench
