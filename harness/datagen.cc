#include "datagen.h"

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <iostream>

#include "episode.h"
#include "equivbench/dataset.h"
#include "equivbench/geometry.h"
#include "equivbench/random.h"
#include "scene_kit.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace equivbench {
namespace {

struct DataFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

void check(const Status& s) {
  if (!s) throw DataFailure(s.message);
}

Attributes scene_attributes(const EpisodeRequest& req, const EpisodeScene& scene, const EpisodeOutcome& o) {
  Attributes a;
  for (const auto& [k, v] : scene.info) {
    char* end = nullptr;
    double d = std::strtod(v.c_str(), &end);
    if (!v.empty() && *end == '\0')
      a.numbers[k] = d;
    else
      a.texts[k] = v;
  }
  a.texts["kind"] = episode_kind_name(req.kind);
  a.texts["setup"] = req.setup;
  a.numbers["index"] = static_cast<double>(req.index);
  a.texts["episode_seed"] = std::to_string(req.seed);
  a.numbers["final_reward"] = o.reward;
  a.numbers["noise_u"] = o.noise_u;
  a.numbers["h"] = scene.scene.dt;
  for (int i = 0; i < 3; ++i) {
    a.numbers["camera_eye_" + std::to_string(i)] = scene.camera.eye[i];
    a.numbers["camera_target_" + std::to_string(i)] = scene.camera.target[i];
  }
  a.numbers["camera_fov_deg"] = scene.camera.fov_deg;
  return a;
}

// What every dataset file says about where it came from (docs/datasets.md).
Attributes file_attributes(const PluginDescriptor& task, const PluginDescriptor& backend, const std::string& kind,
                           const ParamMap& task_params, uint64_t study_seed) {
  Attributes a;
  a.texts["task"] = task.name;
  a.texts["kind"] = kind;
  a.texts["backend"] = backend.name + " " + backend.version;
  a.texts["env_args"] = json{{"task", task.name}, {"backend", backend.name}, {"params", task_params}}.dump();
  a.numbers["study_seed"] = static_cast<double>(study_seed);
  return a;
}

// A further camera recording a demonstration: the scene's camera turned about the vertical through its
// target. Its clouds are taken at the states the scene's camera sees, one per step, with their own draw.
// A too-short cloud counts as an empty-cloud event, which discards the attempt as the scene camera's does.
struct ExtraView {
  EpisodeScene scene;
  Rng rng;
  std::vector<float> points, previous;
  int empty_cloud_events = 0;

  Status record(const Backend& backend, Observer& observer) {
    Observation ob;
    if (Status s = observer.observe(backend, scene, rng, &ob); !s) return s;
    int dropped = 0;
    if (repair_cloud(&ob.points, previous, &dropped)) ++empty_cloud_events;  // as run_episode's rule
    previous = ob.points;
    points.insert(points.end(), ob.points.begin(), ob.points.end());
    return Status::success();
  }
};

std::vector<ExtraView> extra_views(const EpisodeScene& scene, int views, uint64_t episode_seed) {
  std::vector<ExtraView> out;
  for (int j = 1; j < views; ++j) {
    ExtraView v{scene, Rng(episode_seed, "points_view_" + std::to_string(j)), {}, {}, 0};
    const auto& eye = scene.camera.eye;
    const auto& q = scene.camera.target;
    // the eye's offset from the target turned about the vertical through it, at the same height
    const Placement turn{2.0 * geo::kPi * j / views, q[0], q[1]};
    v.scene.camera.eye = turn.to_world({eye[0] - q[0], eye[1] - q[1], eye[2]});
    out.push_back(std::move(v));
  }
  return out;
}

std::string fmt_episode(int64_t index, const EpisodeOutcome& o) {
  return "episode " + std::to_string(index) + ": reward " + std::to_string(o.reward) + ", " + std::to_string(o.steps) +
         " steps" + (o.failure.empty() ? "" : ", " + o.failure);
}

}  // namespace

Status generate_dataset(const DataRequest& r, const std::function<void(double, const std::string&)>& progress_fn,
                        nlohmann::json* summary) try {
  const auto start = std::chrono::steady_clock::now();
  const PluginDescriptor& task_d = *r.task;
  const PluginDescriptor& backend_d = *r.backend;
  auto task = task_d.create_task();
  const ParamMap& task_params = r.task_params;
  auto backend = backend_d.create_backend(r.backend_params);
  std::string why;
  auto observer = make_observer(backend_d, &why);
  if (!observer) throw DataFailure(why);
  const std::string kind = r.kind;
  const int count = r.count;
  const uint64_t study_seed = r.study_seed;
  const std::string task_name = task_d.name;
  struct {
    const std::function<void(double, const std::string&)>& fn;
    void send(const Progress& p) {
      if (fn) fn(p.fraction, p.message);
    }
  } progress{progress_fn};

  if (kind == "demos" && (r.demo_views < 1 || r.demo_views > kMaxDemoViews))
    throw DataFailure("data.demo_views " + std::to_string(r.demo_views) + ": expected 1 to " +
                      std::to_string(kMaxDemoViews) + " cameras");
  if (kind == "demos" && r.demo_views > 1 && has_capability(backend_d, capability::observation))
    throw DataFailure("data.demo_views " + std::to_string(r.demo_views) + ": backend " + backend_d.name +
                      " observes with its own camera, which the harness cannot turn");

  Attributes file_attrs = file_attributes(task_d, backend_d, kind, task_params, study_seed);
  if (kind == "demos") file_attrs.texts["demo_length"] = r.demos_to_horizon ? "horizon" : "sketch";
  if (r.setup != "original") file_attrs.texts["setup"] = r.setup;  // the canonical sets keep their bytes
  if (kind == "demos") file_attrs.texts["demo_noise"] = std::to_string(r.demo_noise);
  if (kind == "demos" && r.demo_views > 1) file_attrs.numbers["demo_views"] = r.demo_views;
  const std::string tmp = r.path + ".partial";
  DatasetWriter writer;
  check(writer.open(tmp, file_attrs));
  const TaskInfo& info = task_d.task;
  int kept = 0, attempts = 0, discarded = 0;

  if (kind == "demos") {
    const int max_attempts = std::max(200, 4 * count);
    for (int k = 0; kept < count; ++k) {
      if (k >= max_attempts)
        throw DataFailure("only " + std::to_string(kept) + " of " + std::to_string(count) +
                          " demonstrations reached reward " + fmt::format("{}", kDemoMinReward) + " in " +
                          std::to_string(max_attempts) + " attempts");
      const EpisodeRequest req = r.setup == "original"
                                     ? EpisodeRequest::demonstration(study_seed, task_name, k, task_params)
                                     : EpisodeRequest::evaluation(study_seed, task_name, r.setup, k, task_params);
      EpisodeScene scene;
      check(task->make_episode(req, &scene));
      auto expert = task->make_expert(scene);
      EpisodeOptions opt = episode_options(backend_d, task_name, req);
      opt.execution_noise = r.demo_noise;
      opt.record = true;
      if (!r.demos_to_horizon) opt.done = [&] { return expert->finished(); };
      std::vector<ExtraView> views = extra_views(scene, r.demo_views, req.seed);
      EpisodeOutcome o = run_episode(
          *task, *backend, *observer, scene,
          [&](const Observation& ob, Action* a) {
            for (ExtraView& v : views) check(v.record(*backend, *observer));  // the state the expert acts on
            *a = expert->act(ob);
            return Status::success();
          },
          req.seed, opt);
      ++attempts;
      if (o.failure.find(kBackendUnavailable) != std::string::npos)
        throw DataFailure("demonstration attempt " + std::to_string(k) + ": " + o.failure);
      int view_empty_clouds = 0;
      for (const ExtraView& v : views) view_empty_clouds += v.empty_cloud_events;
      if (!o.failure.empty() || o.empty_cloud_events + view_empty_clouds > 0 || o.reward < kDemoMinReward) {
        ++discarded;
        std::cout << "demo attempt " << k << " discarded: reward " << o.reward << " " << o.failure
                  << (view_empty_clouds > 0
                          ? " (" + std::to_string(view_empty_clouds) + " empty clouds in the further views)"
                          : "")
                  << std::endl;
        continue;
      }
      o.record.attrs = scene_attributes(req, scene, o);
      check(writer.write_demo(o.record));
      for (size_t j = 0; j < views.size(); ++j) {  // the same record written again with each view's clouds
        o.record.obs_points = std::move(views[j].points);
        o.record.attrs = scene_attributes(req, views[j].scene, o);
        o.record.attrs.numbers["view"] = static_cast<double>(j + 1);
        check(writer.write_demo(o.record));
      }
      ++kept;
      progress.send(
          {static_cast<double>(kept) / count, -1, "demo " + std::to_string(kept) + "/" + std::to_string(count)});
    }
  } else if (kind == "pretrain") {
    const int G = std::max(1, info.pretrain_group_size);
    const int groups = std::max(1, count / G);
    for (int g = 0; g < groups; ++g) {
      for (int m = 0; m < G; ++m) {
        const EpisodeRequest req = EpisodeRequest::pretraining(study_seed, task_name, g, m, task_params);
        EpisodeScene scene;
        check(task->make_episode(req, &scene));
        PretrainMember member;
        std::vector<float> mesh;
        if (info.pretrain_snapshots) {
          check(backend->begin_episode(scene, episode_options(backend_d, task_name, req).start));
          Observation ob;
          Rng rng(req.seed, "points");
          check(observer->observe(*backend, scene, rng, &ob));
          WorldState st;
          backend->read_state(&st);
          task->mesh_vertices(scene, st, &mesh);
          member.points_xyz = ob.points;
          member.mesh_xyz = mesh;
          member.frames = 1;
          member.points = ob.num_points();
        } else {
          auto expert = task->make_expert(scene);
          EpisodeOptions opt = episode_options(backend_d, task_name, req);
          opt.done = [&] { return expert->finished(); };
          opt.on_step = [&](const Observation& ob, const Action&, const WorldState&) {
            member.points_xyz.insert(member.points_xyz.end(), ob.points.begin(), ob.points.end());
            member.points = ob.num_points();
          };
          // the mesh of the state each observation saw: record before stepping, via a wrapper
          std::vector<float> frame_mesh;
          EpisodeOutcome o = run_episode(
              *task, *backend, *observer, scene,
              [&](const Observation& ob, Action* a) {
                WorldState st;
                backend->read_state(&st);
                task->mesh_vertices(scene, st, &frame_mesh);
                member.mesh_xyz.insert(member.mesh_xyz.end(), frame_mesh.begin(), frame_mesh.end());
                *a = expert->act(ob);
                return Status::success();
              },
              req.seed, opt);
          if (o.failure.find(kBackendUnavailable) != std::string::npos)
            throw DataFailure("pre-training group " + std::to_string(g) + ": " + o.failure);
          if (!o.failure.empty()) {
            ++discarded;
            std::cout << "pretrain group " << g << " member " << m << " discarded: " << o.failure << std::endl;
            continue;
          }
          member.frames = o.steps;
          mesh = frame_mesh;
        }
        member.vertices = static_cast<int>(mesh.size() / 3);
        member.attrs = scene_attributes(req, scene, EpisodeOutcome{});
        check(writer.write_member(g, m, member));
        ++attempts;
      }
      ++kept;
      progress.send(
          {static_cast<double>(g + 1) / groups, -1, "group " + std::to_string(g + 1) + "/" + std::to_string(groups)});
    }
    if (auto tris = task->mesh_triangles(); !tris.empty()) check(writer.write_mesh_triangles(tris));
  } else {
    throw DataFailure("unknown data kind '" + kind + "'");
  }
  check(writer.close());
  std::error_code ec;
  fs::rename(tmp, r.path, ec);
  if (ec) throw DataFailure(r.path + ": cannot rename into place: " + ec.message());
  *summary = {{"kept", kept},
              {"attempts", attempts},
              {"discarded", discarded},
              {"wall_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()}};
  return Status::success();
} catch (const DataFailure& e) {
  return Status::error(e.what());
}

Status record_demonstrations(const RecordRequest& r, nlohmann::json* summary) {
  const auto start = std::chrono::steady_clock::now();
  const PluginDescriptor& task_d = *r.task;
  const PluginDescriptor& backend_d = *r.backend;
  if (!has_capability(backend_d, capability::teleop))
    return Status::error("backend '" + backend_d.name +
                         "' has no teleoperation (capability teleop); record runs on a robot, e.g. --backend remote");
  std::unique_ptr<Task> task;
  std::unique_ptr<Backend> backend;
  std::unique_ptr<Observer> observer;
  std::string why;
  try {
    task = task_d.create_task();
    backend = backend_d.create_backend(r.backend_params);
    observer = make_observer(backend_d, &why);
  } catch (const std::exception& e) {
    return Status::error(e.what());
  }
  if (!observer) return Status::error(why);

  Attributes file_attrs = file_attributes(task_d, backend_d, "demos", r.task_params, r.study_seed);
  file_attrs.texts["source"] = "teleop";
  file_attrs.texts["demo_length"] = "operator";
  const std::string tmp = r.path + ".partial";
  DatasetWriter writer;
  if (Status s = writer.open(tmp, file_attrs); !s) return s;

  int kept = 0, discarded = 0;
  Status completed = Status::success();  // else why the recording stopped early
  for (int64_t i = r.first; i < r.first + r.episodes; ++i) {
    if (r.interrupted && *r.interrupted) {
      completed = Status::error("interrupted");
      break;
    }
    const EpisodeRequest req = EpisodeRequest::demonstration(r.study_seed, task_d.name, i, r.task_params);
    EpisodeScene scene;
    if (Status s = task->make_episode(req, &scene); !s) {
      completed = s;
      break;
    }
    EpisodeOptions opt = episode_options(backend_d, task_d.name, req);
    opt.start.teleop = true;
    opt.record = true;
    bool operator_done = false;
    opt.done = [&] { return operator_done || (r.interrupted && *r.interrupted); };
    EpisodeOutcome o = run_episode(
        *task, *backend, *observer, scene,
        [&](const Observation&, Action* a) { return backend->teleop(a, &operator_done); }, req.seed, opt);
    if (r.interrupted && *r.interrupted) {
      completed = Status::error("interrupted during episode " + std::to_string(i) + ", which is not kept");
      break;
    }
    if (o.failure.find(kBackendUnavailable) != std::string::npos) {
      completed = Status::error("episode " + std::to_string(i) + ": " + o.failure);
      break;
    }
    if (!o.failure.empty() || !(o.reward >= r.min_reward)) {
      ++discarded;
      std::cout << fmt_episode(i, o) << "  not kept" << (o.failure.empty() ? " (below --min-reward)" : "") << std::endl;
      continue;
    }
    o.record.attrs = scene_attributes(req, scene, o);
    if (!o.scored_by.empty()) o.record.attrs.texts["scored_by"] = o.scored_by;
    if (Status s = writer.write_demo(o.record); !s) {
      completed = s;
      break;
    }
    ++kept;
    std::cout << fmt_episode(i, o) << "  kept (" << kept << "/" << r.episodes << ")" << std::endl;
  }
  backend.reset();  // stops a served robot before the file is renamed into place
  if (Status s = writer.close(); !s) return s;
  std::error_code ec;
  if (kept > 0)
    fs::rename(tmp, r.path, ec);
  else
    fs::remove(tmp, ec);
  if (ec) return Status::error(r.path + ": cannot rename into place: " + ec.message());
  *summary = {{"kept", kept},
              {"discarded", discarded},
              {"wall_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()}};
  if (completed && kept == 0)
    completed =
        Status::error("no episode was kept (" + std::to_string(discarded) + " failed or scored below --min-reward)");
  if (!completed)
    return Status::error(completed.message + "; " + std::to_string(kept) + " demonstrations recorded before it are " +
                         (kept > 0 ? "in " + r.path : "none, so no file was written"));
  return Status::success();
}

}  // namespace equivbench
