// expert, views and rollout: episodes of one task, run by the scripted expert or a policy checkpoint.
#include <signal.h>
#include <unistd.h>

#include <fmt/format.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "camera.h"
#include "cli.h"
#include "cli_episode_tools.h"
#include "datagen.h"
#include "episode.h"
#include "equivbench/params.h"
#include "equivbench/random.h"
#include "fit.h"
#include "picture.h"
#ifdef EQUIVBENCH_WITH_VIDEO
#include "video.h"
#endif

namespace fs = std::filesystem;

namespace equivbench {
namespace {

// What `expert` and `views` run episodes with: the task (its setup and parameters checked as a study
// checks them), a backend and the camera. The registry stays with them: it holds the loaded plugins.
struct EpisodeKit {
  PluginRegistry reg;
  const PluginDescriptor* backend_plugin = nullptr;
  std::unique_ptr<Task> task;
  ParamMap params;
  std::unique_ptr<Backend> backend;
  std::unique_ptr<Observer> observer;
};

std::unique_ptr<EpisodeKit> episode_kit(const ExpertArgs& a, const std::string& setup) {
  auto k = std::make_unique<EpisodeKit>();
  k->reg.scan_default();
  TaskAndBackend tb = find_task_backend(k->reg, a.task, a.backend);
  check_setup(*tb.task, setup);
  k->backend_plugin = tb.backend;
  k->task = tb.task->create_task();
  k->params = parse_params(a.params, tb.task->params, "task " + a.task);
  k->backend = tb.backend->create_backend(parse_params(a.backend_params, tb.backend->params, "backend " + a.backend));
  std::string why;
  k->observer = make_observer(*tb.backend, &why);
  if (!k->observer) throw std::runtime_error(why);
  return k;
}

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
  const DepthImage* last_image() const override { return own_ ? own_->last_image() : &camera_.last_image(); }

 private:
  std::unique_ptr<Observer> own_;  // a backend's own observations; else the camera
  CameraPipeline camera_;
  fs::path dir_;
  bool images_;
  int step_ = 0;
};

}  // namespace

int cmd_rollout(const RolloutArgs& a) {
  PluginRegistry reg;
  reg.scan_default();
  TaskAndBackend tb = find_task_backend(reg, a.episode.task, a.episode.backend);
  check_setup(*tb.task, a.episode.setup);
  auto task = tb.task->create_task();
  const ParamMap params = parse_params(a.episode.params, tb.task->params, "task " + a.episode.task);
  auto backend = tb.backend->create_backend(
      parse_params(a.episode.backend_params, tb.backend->params, "backend " + a.episode.backend));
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
    controller = [&](const Observation& ob, Action* act) {
      *act = expert->act(ob);
      return Status::success();
    };
  } else {
    const PluginDescriptor& p = find_plugin(reg, PluginKind::policy, a.plugin);
    policy = p.create_policy();
    if (Status s = policy->load(a.checkpoint, parse_params(a.policy_params, p.params, a.plugin), 1); !s)
      throw std::runtime_error(s.message);
    policy->reset(stream_seed(req.seed, "policy"));
    controller = [&](const Observation& ob, Action* act) { return policy->act(ob, act); };
  }
  // one CSV row per control step: gripper positions, the executed action, joint angles, reward
  std::ofstream csv(fs::path(a.out) / "steps.csv");
  csv << "t,reward";
  for (size_t e = 0; e < scene.scene.grippers.size(); ++e)
    csv << fmt::format(",x{0},y{0},z{0},vx{0},vy{0},vz{0},g{0}", e);
  for (size_t h = 0; h < scene.scene.hinges.size(); ++h) csv << ",q" << h;
  csv << "\r\n";
  EpisodeOptions opt = episode_options(*tb.backend, a.episode.task, req);
  std::vector<RgbImage> frames;
  opt.on_step = [&](const Observation& ob, const Action& act, const WorldState& st) {
    const double reward = state_is_complete(scene.scene, st) ? task->reward(scene, st) : std::nan("");
    if (!a.video.empty())
      frames.push_back(rollout_frame(scene.camera, observer.last_image(), ob, static_cast<int>(frames.size()) + 1,
                                     scene.horizon, reward));
    csv << ob.t << "," << reward;
    for (size_t e = 0; e < scene.scene.grippers.size(); ++e) {
      for (int d = 0; d < 3; ++d) csv << "," << st.gripper_positions[3 * e + d];
      for (int d = 0; d < 4; ++d) csv << "," << act.values[4 * e + d];
    }
    for (double q : st.joint_angles) csv << "," << q;
    csv << "\r\n";
  };
  EpisodeOutcome o = run_episode(*task, *backend, observer, scene, controller, req.seed, opt);
  nlohmann::json summary = {{"task", a.episode.task}, {"setup", setup},     {"episode", i},
                            {"reward", o.reward},     {"steps", o.steps},   {"failure", o.failure},
                            {"wall_s", o.wall_s},     {"scene", scene.info}};
  std::ofstream(fs::path(a.out) / "summary.json") << summary.dump(1) << "\n";
  if (!a.video.empty()) {
#ifdef EQUIVBENCH_WITH_VIDEO
    if (Status s = write_webm(a.video, frames, 5); !s) throw std::runtime_error(s.message);
    std::cout << "video: " << a.video << "\n";
#else
    throw std::runtime_error("--video: this build has no video support (EQUIVBENCH_WITH_VIDEO=OFF)");
#endif
  }
  std::cout << fmt::format("{} {} episode {}: reward {:.4f}, {} steps{}; clouds, pictures and steps.csv in {}\n",
                           a.episode.task, setup, i, o.reward, o.steps, o.failure.empty() ? "" : " (" + o.failure + ")",
                           a.out);
  return 0;
}

namespace {

// Centroid and mean radius of a cloud [x y z ...]: the frame the encoder normalises by.
struct CloudFrame {
  double c[3] = {0, 0, 0}, radius = 0;
};
CloudFrame cloud_frame(const std::vector<float>& p) {
  CloudFrame f;
  const size_t n = p.size() / 3;
  for (size_t i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) f.c[d] += p[3 * i + d] / static_cast<double>(n);
  for (size_t i = 0; i < n; ++i)
    f.radius += std::hypot(p[3 * i] - f.c[0], p[3 * i + 1] - f.c[1], p[3 * i + 2] - f.c[2]) / static_cast<double>(n);
  return f;
}
}  // namespace

// Evaluation episode i of `rot` (or `rot_scale`), and the same scene (that setup's episode seed, so the same
// yaw and scales) with the camera turned with it as `rot_view` (`rot_scale_view`) does: their first clouds
// are one state seen from two sides. How far apart they are, in the turned cloud's mean radius, is the
// change of view a policy meets under that setup (H18, H30).
int cmd_views(const ExpertArgs& a) {
  const std::string fixed_setup = a.setup, turned_setup = a.setup + "_view";
  const auto kit = episode_kit(a, turned_setup);
  auto& task = kit->task;
  const ParamMap& params = kit->params;
  auto& backend = kit->backend;
  auto& observer = kit->observer;
  // builds the scene of episode i in `setup` (with the fixed-camera setup's yaw and scales) and observes it
  // once per point-draw seed
  auto first_clouds = [&](const std::string& setup, int i, std::initializer_list<uint64_t> points_seeds) {
    EpisodeRequest req = EpisodeRequest::evaluation(a.seed, a.task, setup, i, params);
    req.seed = EpisodeRequest::evaluation(a.seed, a.task, fixed_setup, i, params).seed;  // one scene in both
    EpisodeScene scene;
    if (Status s = task->make_episode(req, &scene); !s) throw std::runtime_error(s.message);
    if (Status s = backend->build(scene.scene); !s) throw std::runtime_error(s.message);
    std::vector<std::vector<float>> clouds;
    for (uint64_t seed : points_seeds) {
      Rng points(seed, "points");
      Observation obs;
      if (Status s = observer->observe(*backend, scene, points, &obs); !s) throw std::runtime_error(s.message);
      clouds.push_back(std::move(obs.points));
    }
    return std::make_pair(clouds, std::stod(scene.info.at("psi")));
  };
  nlohmann::json rows = nlohmann::json::array();
  double sums[4] = {0, 0, 0, 0};
  if (!a.json)
    std::cout
        << "episode  yaw (deg)  centroid shift  radius ratio  chamfer  chamfer of two draws (all in mean radii)\n";
  for (int i = a.first; i < a.first + a.episodes; ++i) {
    const auto [fixed_clouds, psi] = first_clouds(fixed_setup, i, {11});
    const auto turned_clouds = first_clouds(turned_setup, i, {11, 12}).first;
    const std::vector<float>&fixed = fixed_clouds[0], &turned = turned_clouds[0], &redrawn = turned_clouds[1];
    const CloudFrame f = cloud_frame(fixed), t = cloud_frame(turned);
    const double r = t.radius;
    const double v[4] = {std::hypot(f.c[0] - t.c[0], f.c[1] - t.c[1], f.c[2] - t.c[2]) / r, f.radius / r,
                         chamfer_distance(fixed, turned) / r, chamfer_distance(turned, redrawn) / r};
    for (int k = 0; k < 4; ++k) sums[k] += v[k] / a.episodes;
    rows.push_back({{"episode", i},
                    {"yaw_deg", psi * 180 / M_PI},
                    {"centroid_shift", v[0]},
                    {"radius_ratio", v[1]},
                    {"chamfer", v[2]},
                    {"chamfer_two_draws", v[3]}});
    if (!a.json)
      std::cout << fmt::format("{:>7}  {:>9.1f}  {:>14.3f}  {:>12.3f}  {:>7.3f}  {:>7.3f}\n", i, psi * 180 / M_PI, v[0],
                               v[1], v[2], v[3]);
  }
  if (a.json)
    std::cout << rows.dump(1) << "\n";
  else
    std::cout << fmt::format("   mean             {:>14.3f}  {:>12.3f}  {:>7.3f}  {:>7.3f}\n", sums[0], sums[1],
                             sums[2], sums[3]);
  return 0;
}

int cmd_expert(const ExpertArgs& a) {
  const auto kit = episode_kit(a, a.setup);
  auto& task = kit->task;
  const ParamMap& params = kit->params;
  auto& backend = kit->backend;
  auto& observer = kit->observer;
  nlohmann::json rows = nlohmann::json::array();
  double total = 0;
  for (int i = a.first; i < a.first + a.episodes; ++i) {
    const EpisodeRequest req = EpisodeRequest::evaluation(a.seed, a.task, a.setup, i, params);
    EpisodeScene scene;
    if (Status s = task->make_episode(req, &scene); !s) throw std::runtime_error(s.message);
    auto expert = task->make_expert(scene);
    EpisodeOutcome o = run_episode(
        *task, *backend, *observer, scene,
        [&](const Observation& ob, Action* act) {
          *act = expert->act(ob);
          return Status::success();
        },
        req.seed, episode_options(*kit->backend_plugin, a.task, req));
    total += o.reward;
    nlohmann::json row = {{"episode", i},       {"reward", o.reward},   {"steps", o.steps},
                          {"wall_s", o.wall_s}, {"failure", o.failure}, {"empty_cloud_events", o.empty_cloud_events}};
    for (const auto& [k, v] : scene.info) row["scene"][k] = v;
    if (!o.final_state.joint_angles.empty()) row["joint_angles"] = o.final_state.joint_angles;
    rows.push_back(row);
    if (!a.json)
      std::cout << fmt::format("{} {} episode {:>3}: reward {:.4f}  steps {}  {:.2f} s{}\n", a.task, a.setup, i,
                               o.reward, o.steps, o.wall_s, o.failure.empty() ? "" : "  " + o.failure);
  }
  if (a.json)
    std::cout << rows.dump(1) << "\n";
  else
    std::cout << fmt::format("mean reward {:.4f} over {} episodes\n", total / std::max(1, a.episodes), a.episodes);
  return 0;
}

}  // namespace equivbench
