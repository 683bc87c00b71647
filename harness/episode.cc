#include "episode.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "camera.h"

namespace equivbench {
namespace {

class BackendObserver final : public Observer {
 public:
  Status observe(const Backend& backend, const EpisodeScene&, Rng&, Observation* obs) override {
    return const_cast<Backend&>(backend).observe(obs);
  }
};

// The shared camera pipeline over the backend's labelled triangles.
class CameraObserver final : public Observer {
 public:
  Status observe(const Backend& backend, const EpisodeScene& scene, Rng& rng, Observation* obs) override {
    return pipeline_.observe(backend, scene, rng, obs);
  }
  const DepthImage* last_image() const override { return &pipeline_.last_image(); }

 private:
  CameraPipeline pipeline_;
};

}  // namespace

std::unique_ptr<Observer> make_observer(const PluginDescriptor& backend, std::string* why) {
  if (has_capability(backend, capability::observation)) return std::make_unique<BackendObserver>();
  (void)why;
  return std::make_unique<CameraObserver>();
}

EpisodeOptions episode_options(const PluginDescriptor& backend, std::string_view task, const EpisodeRequest& request) {
  EpisodeOptions o;
  o.start.task = std::string(task);
  o.start.setup = request.setup;
  o.start.kind = episode_kind_name(request.kind);
  o.start.index = request.index;
  o.start.seed = request.seed;
  o.backend_grips = has_capability(backend, capability::grips);
  return o;
}

Status apply_grasp(Backend& backend, const WorldState& state, const std::vector<bool>& closed) {
  if (state.cloth_nodes.empty()) return Status::success();  // no cloth: contact pushing only
  const auto& nodes = state.cloth_nodes[0];
  const size_t n = nodes.size() / 3;
  for (size_t g = 0; g < closed.size(); ++g) {
    const int held = g < state.held_node.size() ? state.held_node[g] : -1;
    if (!closed[g]) {
      if (held >= 0)
        if (Status s = backend.release(static_cast<int>(g)); !s) return s;
      continue;
    }
    if (held >= 0) continue;
    const double* p = &state.gripper_positions[3 * g];
    double best = kGraspRadius;
    int best_node = -1;
    for (size_t k = 0; k < n; ++k) {
      bool taken = false;
      for (size_t o = 0; o < state.held_node.size(); ++o) taken |= o != g && state.held_node[o] == static_cast<int>(k);
      if (taken) continue;
      double dx = nodes[3 * k] - p[0], dy = nodes[3 * k + 1] - p[1], dz = nodes[3 * k + 2] - p[2];
      double d = std::sqrt(dx * dx + dy * dy + dz * dz);
      if (d < best || (d == best && best_node < 0)) {  // strict: ties go to the lowest index
        best = d;
        best_node = static_cast<int>(k);
      }
    }
    if (best_node >= 0)
      if (Status s = backend.attach(static_cast<int>(g), 0, best_node); !s) return s;
  }
  return Status::success();
}

int drop_nonfinite_points(std::vector<float>* points) {
  std::vector<float>& p = *points;
  size_t kept = 0;
  for (size_t i = 0; i + 2 < p.size(); i += 3) {
    if (!std::isfinite(p[i]) || !std::isfinite(p[i + 1]) || !std::isfinite(p[i + 2])) continue;
    for (int d = 0; d < 3; ++d) p[kept + d] = p[i + d];
    kept += 3;
  }
  const int dropped = static_cast<int>((p.size() - kept) / 3);
  p.resize(kept);
  return dropped;
}

bool repair_cloud(std::vector<float>* points, const std::vector<float>& previous, int* dropped) {
  *dropped += drop_nonfinite_points(points);
  if (static_cast<int>(points->size() / 3) >= kMinCloudPoints) return false;
  if (!previous.empty()) *points = previous;
  return true;
}

// A robot reports only what it measures; the task's reward needs the whole world state.
bool state_is_complete(const SceneDesc& scene, const WorldState& state) {
  return state.box_poses.size() == scene.boxes.size() && state.cloth_nodes.size() == scene.cloths.size() &&
         state.joint_angles.size() == scene.hinges.size();
}

EpisodeOutcome run_episode(const Task& task, Backend& backend, Observer& observer, const EpisodeScene& scene,
                           const Controller& controller, uint64_t episode_seed, const EpisodeOptions& options) {
  EpisodeOutcome out;
  const auto start = std::chrono::steady_clock::now();
  EpisodeEnd end;
  bool started = false;
  // every exit after a successful start ends the episode, so a robot stops and goes inactive
  auto finish = [&](EpisodeOutcome& o) -> EpisodeOutcome& {
    if (started) {
      started = false;
      if (Status s = backend.end_episode(&end); !s && o.failure.empty()) o.failure = "robot_error: " + s.message;
    }
    o.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return o;
  };
  if (Status s = backend.begin_episode(scene, options.start); !s) {
    out.failure = "build_error: " + s.message;
    return finish(out);
  }
  started = true;
  Rng points_rng(episode_seed, "points");
  Rng noise_rng(episode_seed, "noise");
  if (options.execution_noise > 0) out.noise_u = noise_rng.uniform();
  const int E = static_cast<int>(scene.scene.grippers.size());
  const int substeps = std::max(1, static_cast<int>(std::lround(scene.control_dt / scene.scene.dt)));
  std::vector<float> gripper_state(E, 0.f);
  Observation obs, previous;
  WorldState state;
  DemoRecord& rec = out.record;
  rec.effectors = E;

  for (int t = 0; t < scene.horizon; ++t) {
    if (options.done && options.done()) break;
    // observe
    obs = Observation();
    if (Status s = observer.observe(backend, scene, points_rng, &obs); !s) {
      out.failure = "observation_error: " + s.message;
      return finish(out);
    }
    obs.t = t;
    if (repair_cloud(&obs.points, previous.points, &out.dropped_points)) ++out.empty_cloud_events;
    backend.read_state(&state);
    if (obs.ee_pos.empty()) obs.ee_pos.assign(state.gripper_positions.begin(), state.gripper_positions.end());
    obs.gripper = gripper_state;
    previous = obs;

    // act, sanitise, clip
    Action action;
    if (Status s = controller(obs, &action); !s) {
      out.failure = "policy_error: " + s.message;
      return finish(out);
    }
    action.values.resize(static_cast<size_t>(4) * E, 0.f);
    std::vector<std::array<double, 3>> velocity(E);
    std::vector<bool> closed(E);
    for (int e = 0; e < E; ++e) {
      for (int d = 0; d < 3; ++d) {
        float& v = action.values[4 * e + d];
        if (!std::isfinite(v)) {
          v = 0.f;
          ++out.nonfinite_actions;
        }
        v = std::clamp(v, -kVelocityClip, kVelocityClip);
        velocity[e][d] = v;
      }
      float& g = action.values[4 * e + 3];
      if (!std::isfinite(g)) {
        g = 0.f;
        ++out.nonfinite_actions;
      }
      closed[e] = g >= 0.5f;
    }

    // grasp rules (or the robot's own grippers), then execution noise (the saved action stays clean)
    if (options.backend_grips) {
      if (Status s = backend.grip(closed); !s) {
        out.failure = "robot_error: " + s.message;
        return finish(out);
      }
    } else if (Status s = apply_grasp(backend, state, closed); !s) {
      out.failure = "physics_failure: " + s.message;
      return finish(out);
    }
    if (options.execution_noise > 0)
      for (auto& v : velocity)
        for (double& c : v) c += noise_rng.normal(0.0, options.execution_noise * out.noise_u);

    if (options.record) {
      rec.obs_points.insert(rec.obs_points.end(), obs.points.begin(), obs.points.end());
      rec.points = obs.num_points();
      rec.obs_ee_pos.insert(rec.obs_ee_pos.end(), obs.ee_pos.begin(), obs.ee_pos.end());
      rec.obs_gripper.insert(rec.obs_gripper.end(), obs.gripper.begin(), obs.gripper.end());
      for (int e = 0; e < E; ++e)
        rec.obs_attached.push_back(e < static_cast<int>(state.held_node.size()) && state.held_node[e] >= 0);
      rec.actions.insert(rec.actions.end(), action.values.begin(), action.values.end());
    }

    // step
    Status stepped = backend.advance(velocity, substeps);
    for (int e = 0; e < E; ++e) gripper_state[e] = closed[e] ? 1.f : 0.f;
    out.steps = t + 1;
    backend.read_state(&state);
    if (!stepped || state.failed) {
      out.failure = "physics_failure: " + (stepped ? state.failure : stepped.message);
      out.reward = 0.0;
      out.final_state = state;
      return finish(out);
    }
    if (options.record || options.reward_every_step)  // NaN: unknown, the robot measures no world state
      rec.rewards.push_back(state_is_complete(scene.scene, state) ? static_cast<float>(task.reward(scene, state))
                                                                  : std::numeric_limits<float>::quiet_NaN());
    if (options.on_step) options.on_step(obs, action, state);
  }
  rec.steps = out.steps;
  out.final_state = state;
  if (state_is_complete(scene.scene, state)) out.metrics = task.metrics(scene, state);
  finish(out);  // ends the episode: a robot or its operator may score it
  if (end.scored && out.failure.empty()) {
    out.reward = end.score;
    out.scored_by = end.scored_by;
    if (!rec.rewards.empty()) rec.rewards.back() = static_cast<float>(end.score);
  } else if (state_is_complete(scene.scene, state)) {
    out.reward = task.reward(scene, state);
  } else if (out.failure.empty()) {
    out.failure = "robot_error: the robot reports no world state and nobody scored the episode";
  }
  return out;
}

}  // namespace equivbench
