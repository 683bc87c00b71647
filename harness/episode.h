// The episode loop shared by every task and backend (docs/design/tasks.md sections 2.2-2.7): observe, act,
// sanitise and clip, apply the grasp rules, add execution noise, step, detect blow-ups, score.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "equivbench/dataset.h"
#include "equivbench/interfaces.h"
#include "equivbench/random.h"

namespace equivbench {

struct DepthImage;  // tasks/common/camera.h

// Where observations come from: the backend itself (hardware, or a backend with the "observation"
// capability) or the shared camera pipeline over the backend's triangles (tasks/common).
class Observer {
 public:
  virtual ~Observer() = default;
  virtual Status observe(const Backend& backend, const EpisodeScene& scene, Rng& points_rng, Observation* obs) = 0;
  // The camera picture of the last observation (rollout videos); nullptr for a backend's own observations.
  virtual const DepthImage* last_image() const { return nullptr; }
};

// Builds the observer a backend needs: its own ("observation" capability) or the shared camera.
std::unique_ptr<Observer> make_observer(const PluginDescriptor& backend, std::string* why);

// The backend reported everything the task's reward reads (a robot may measure no world state).
bool state_is_complete(const SceneDesc& scene, const WorldState& state);

using Controller = std::function<Status(const Observation& obs, Action* action)>;

struct EpisodeOptions {
  EpisodeStart start;          // what the backend is told (task, setup, index, seed)
  bool backend_grips = false;  // the backend has the "grips" capability: no harness grasp rule
  // demonstrations only: each episode draws u ~ U[0, 1) and adds N(0, (execution_noise * u)^2) m/s to
  // every velocity component it executes (0 = none)
  double execution_noise = 0.0;
  bool record = false;  // keep every frame (datasets, rollouts)
  bool reward_every_step = false;
  std::function<bool()> done;  // checked before each control step (demos stop at the sketch's end)
  std::function<void(const Observation&, const Action&, const WorldState&)> on_step;  // rollouts
};

struct EpisodeOutcome {
  double reward = 0.0;
  int steps = 0;
  double wall_s = 0.0;
  // "" or "build_error: ...", "physics_failure: ...", "policy_error: ...", "observation_error: ...",
  // "robot_error: ..." (a backend's begin/grip/end refused)
  std::string failure;
  std::string scored_by;  // "" (Task::reward of the final state) or who scored it (EpisodeEnd)
  int empty_cloud_events = 0;
  int nonfinite_actions = 0;
  int dropped_points = 0;  // observed points with a non-finite coordinate, over the episode
  double noise_u = 0.0;
  std::vector<TaskMetric> metrics;  // Task::metrics of the final state; none for a failed episode
  DemoRecord record;
  WorldState final_state;
};

// a demonstration is kept when it scores at least this (docs/design/tasks.md 6.2)
constexpr double kDemoMinReward = 0.9;
constexpr double kDemoExecutionNoise = 0.02;  // m/s: the default scale of execution_noise (docs/design/tasks.md 2.7)
constexpr int kMaxDemoViews = 12;             // cameras that may record a demonstration (data.demo_views)
constexpr double kGraspRadius = 0.15;         // metres, fixed (docs/design/tasks.md 2.2)
constexpr float kVelocityClip = 1.0f;         // m/s per component
constexpr int kMinCloudPoints = 16;

// Options for an episode of `request` on `backend`: what the backend is told, and whether it grips itself.
EpisodeOptions episode_options(const PluginDescriptor& backend, std::string_view task, const EpisodeRequest& request);

// Runs one episode of `scene` on a freshly built world. `episode_seed` feeds the noise and points
// streams. Expected outcomes (a blow-up, a policy error) are values in the outcome, not exceptions.
EpisodeOutcome run_episode(const Task& task, Backend& backend, Observer& observer, const EpisodeScene& scene,
                           const Controller& controller, uint64_t episode_seed, const EpisodeOptions& options);

// Clouds at the policy boundary: a depth camera reports pixels without depth as NaN, and no policy
// should see them. Removes every point of `points` (N*3) with a non-finite coordinate; returns how many.
int drop_nonfinite_points(std::vector<float>* points);

// The rule every recorded cloud follows: its non-finite points dropped (their count added to *dropped),
// and a cloud left with fewer than kMinCloudPoints replaced by `previous` when there is one. Returns
// whether it was that short (an empty-cloud event).
bool repair_cloud(std::vector<float>* points, const std::vector<float>& previous, int* dropped);

// The grasp rule at the start of a control step: release when open, else attach the nearest free
// node within kGraspRadius. Exposed for tests.
Status apply_grasp(Backend& backend, const WorldState& state, const std::vector<bool>& closed);

}  // namespace equivbench
