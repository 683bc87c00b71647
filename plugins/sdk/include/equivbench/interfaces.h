// The three plugin interfaces (Policy, Backend, Task) and the plain types they exchange.
//
// Conventions (docs/design/tasks.md section 1): metres, seconds, radians; world frame z up; column vectors.
// Flat float/double vectors are row-major: points [N*3], ee_pos [E*3], actions [E*4].
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "equivbench/plugin.h"
#include "equivbench/random.h"

namespace equivbench {

// ---------------------------------------------------------------------------------------------
// observations and actions (what crosses between the harness and a policy)

struct Observation {
  std::vector<float> points;   // segmented partial cloud in W, N*3
  std::vector<float> ee_pos;   // gripper centres in W, E*3
  std::vector<float> gripper;  // 1 closed / 0 open, E
  int t = 0;                   // control step index
  int num_points() const { return static_cast<int>(points.size() / 3); }
  int num_effectors() const { return static_cast<int>(gripper.size()); }
};

// Per end-effector e: values[4e .. 4e+2] world velocity (m/s), values[4e+3] gripper command
// (closed when >= 0.5).
struct Action {
  std::vector<float> values;
};

// ---------------------------------------------------------------------------------------------
// backend-neutral scene description (immutable once built)

struct Pose {
  std::array<double, 3> position{0, 0, 0};
  std::array<double, 4> rotation{1, 0, 0, 0};  // unit quaternion (w, x, y, z)
};

// Segmentation labels carried by every rendered triangle. 0 is background.
enum SegmentLabel : int32_t {
  kLabelNone = 0,
  kLabelCloth = 1,
  kLabelBox = 2,  // a rigid task object (covered box, box parts)
  kLabelFlap = 3,
  kLabelContents = 4,
  kLabelGripper = 5,
  kLabelTarget = 6,  // fixture and custom tasks
};

struct BoxBody {
  std::string name;
  int32_t label = kLabelBox;
  std::array<double, 3> half_extents{0.05, 0.05, 0.05};
  Pose pose;                               // for a hinged body: its pose at joint angle 0
  double mass = 0.0;                       // 0 = static
  std::array<double, 3> inertia{0, 0, 0};  // principal moments about the centre; 0 = uniform box
  double friction = 0.5;
  double restitution = 0.0;
  std::vector<int> no_collision_with;  // indices of other boxes this one never collides with
};

// A revolute joint. Angle q is the right-hand rotation of `body` about `axis` through `pivot`
// (world frame), measured from the pose given in BoxBody::pose; limited to [lower, upper].
struct Hinge {
  int body = -1;
  int parent = -1;  // index of another box, or -1 for the world
  std::array<double, 3> pivot{0, 0, 0};
  std::array<double, 3> axis{0, 0, 1};
  double lower = 0.0;
  double upper = 3.141592653589793;
  double initial_angle = 0.0;
};

// A rectangular cloth patch as a grid of nodes: node (i, j) has index nx*j + i.
struct ClothPatch {
  int32_t nx = 21, ny = 21;
  std::vector<double> rest_positions;  // nx*ny*3, world frame
  std::vector<int32_t> triangles;      // 3 per face, indices into the nodes
  double mass = 0.5;                   // total
  int32_t label = kLabelCloth;
  ParamMap material;  // engine settings (docs/design/physics.md), interpreted by each backend
};

struct GripperBody {
  std::array<double, 3> position{0, 0, 0};
  double radius = 0.02;
  double min_height = 0.01;  // centre height clamp
  bool pushes_rigid = true;  // collides with dynamic rigid bodies (never with cloth)
};

struct SceneDesc {
  bool floor = true;  // static floor, top face at z = 0, never rendered
  std::array<double, 3> gravity{0, 0, -9.8};
  double dt = 1.0 / 240.0;  // physics step h
  std::vector<BoxBody> boxes;
  std::vector<Hinge> hinges;
  std::vector<ClothPatch> cloths;
  std::vector<GripperBody> grippers;
};

// Mutable state read back from a world.
struct WorldState {
  std::vector<std::vector<double>> cloth_nodes;  // per cloth, n*3
  std::vector<Pose> box_poses;                   // per box
  std::vector<double> joint_angles;              // per hinge, in the Hinge convention
  std::vector<double> gripper_positions;         // per gripper, 3 each
  std::vector<int32_t> held_node;                // per gripper: node index held (cloth 0), or -1
  bool failed = false;                           // blown up or non-finite: never step again
  std::string failure;                           // why
};

// Triangles for the shared rasteriser: 9 floats (three world vertices) and one label per triangle.
struct TriangleSoup {
  std::vector<float> vertices;
  std::vector<int32_t> labels;
  void clear() {
    vertices.clear();
    labels.clear();
  }
};

struct Camera {
  std::array<double, 3> eye{0, -1, 1};
  std::array<double, 3> target{0, 0, 0};
  std::array<double, 3> up{0, 0, 1};
  double fov_deg = 30.0;
  int32_t width = 256, height = 256;
};

// One episode's sampled scene: immutable once made.
struct EpisodeScene {
  SceneDesc scene;
  Camera camera;
  std::vector<int32_t> segments;  // labels kept in the observation cloud
  int32_t n_points = 1024;        // points per observation (obs.n_points)
  std::string sampler = "fps";    // "fps" (farthest point) or "random" (uniform without replacement)
  bool voxel = true;              // voxel pre-filter, leaf 0.004 x camera distance
  int32_t horizon = 50;           // control steps T
  double control_dt = 0.2;        // seconds per control step
  std::array<double, 3> pivot{0, 0, 0};
  ParamMap info;  // sampled values for the record: psi, dx, dy, scales, ...
};

// What a backend is told when an episode starts (Backend::begin_episode).
struct EpisodeStart {
  std::string task;
  std::string setup = "original";
  std::string kind = "eval";  // episode_kind_name(): eval, demo, pretrain
  int64_t index = 0;
  uint64_t seed = 0;         // the episode seed (random.h); a simulated robot draws its cloud points from it
  std::string instructions;  // for an operator who sets the scene up by hand (hardware)
  bool teleop = false;       // an operator drives the episode (Backend::teleop), recorded as a demonstration
};

// How an episode ended, as the backend saw it (Backend::end_episode).
struct EpisodeEnd {
  bool scored = false;    // true: `score` replaces Task::reward of the final state
  double score = 0.0;     // in [0, 1]
  std::string scored_by;  // "robot", "operator:<name>"
};

// A backend error that starts with this prefix means the backend cannot go on (a lost robot link, a
// latched emergency stop), not that the episode failed: the harness fails the whole cell, so that a
// rerun repeats it, instead of scoring the episode 0.
inline constexpr std::string_view kBackendUnavailable = "backend unavailable: ";

// ---------------------------------------------------------------------------------------------
// Backend: a physics engine or a real robot.

class Backend {
 public:
  virtual ~Backend() = default;
  // Builds a world; a hardware backend that cannot reset to a sampled state refuses with a reason.
  virtual Status build(const SceneDesc& scene) = 0;
  // Moves every gripper at constant velocity for `substeps` physics steps of scene.dt, stepping the
  // world after each; stops at the first blow-up and returns it as an error (the world is then dead).
  virtual Status advance(const std::vector<std::array<double, 3>>& gripper_velocity, int substeps) = 0;
  // Pins cloth node `node` of cloth `cloth` to gripper `gripper` at its current offset; the held node is
  // never taken below where the floor holds a free node (docs/design/physics.md 4).
  virtual Status attach(int gripper, int cloth, int node) = 0;
  // Releases whatever `gripper` holds and zeroes the node's velocity.
  virtual Status release(int gripper) = 0;
  virtual void read_state(WorldState* state) const = 0;
  // Sets hinge angles kinematically (pre-training snapshots); bodies at rest afterwards.
  virtual Status set_joint_angles(const std::vector<double>& angles) = 0;
  // The scene's renderable triangles with labels (simulation backends).
  virtual void triangles(TriangleSoup* soup) const = 0;
  // Backends with the "observation" capability deliver their own segmented cloud and poses.
  virtual Status observe(Observation* obs) {
    (void)obs;
    return Status::error("this backend does not deliver observations; use the camera");
  }
  // Starts an episode. The harness calls this, never build() directly: a simulator builds the
  // scene; a robot is told the task, setup and camera (and, if it can reset, the sampled scene).
  virtual Status begin_episode(const EpisodeScene& episode, const EpisodeStart& start) {
    (void)start;
    return build(episode.scene);
  }
  // Backends with the "grips" capability close their own grippers: the harness sends the commanded
  // gripper states here before each advance() instead of applying its nearest-node grasp rule.
  virtual Status grip(const std::vector<bool>& closed) {
    (void)closed;
    return Status::error("this backend does not close its own grippers");
  }
  // Ends the episode after its last control step. A robot may score it (end->scored); otherwise
  // the harness scores the final state with Task::reward.
  virtual Status end_episode(EpisodeEnd* end) {
    (void)end;
    return Status::success();
  }
  // Backends with the "teleop" capability, in an episode started with EpisodeStart::teleop: the
  // operator's command for the control step about to run (per end effector vx, vy, vz, gripper, as a
  // policy's Action). The harness executes it like a policy's action and records it. `done` becomes
  // true once the operator has ended the demonstration (checked before the next step).
  virtual Status teleop(Action* command, bool* done) {
    (void)command;
    (void)done;
    return Status::error("this backend has no operator to teleoperate it");
  }
};

// ---------------------------------------------------------------------------------------------
// Task: scene, expert and reward, written once against the Backend interface.

enum class EpisodeKind : uint32_t { eval = 1, demo = 2, pretrain = 3 };
inline const char* episode_kind_name(EpisodeKind k) {
  switch (k) {
    case EpisodeKind::eval:
      return "eval";
    case EpisodeKind::demo:
      return "demo";
    case EpisodeKind::pretrain:
      return "pretrain";
  }
  return "?";
}

// What a task is asked to sample. Build one with the three constructors below: they hold the seeding
// rule (random.h: "<study seed>/<task>/<kind>/<a>/<b>"), so every caller draws the same scene.
struct EpisodeRequest {
  EpisodeKind kind = EpisodeKind::eval;
  std::string setup = "original";  // evaluation setup name ("original" for demos and pre-training)
  int64_t index = 0;               // episode (or attempt, or pre-training group) index
  int32_t member = -1;             // pre-training: member of the group
  uint64_t seed = 0;               // episode seed (random.h)
  uint64_t group_seed = 0;         // pre-training: seed of the draws the group's members share
  ParamMap params;                 // task configuration (validated against the task's ParamSpecs)

  // Evaluation episode `index` of `setup`: the same scene for every method and training seed.
  static EpisodeRequest evaluation(uint64_t study_seed, std::string_view task, const std::string& setup, int64_t index,
                                   ParamMap params = {}) {
    EpisodeRequest r;
    r.kind = EpisodeKind::eval;
    r.setup = setup;
    r.index = index;
    r.seed = episode_seed(study_seed, task, "eval", setup, std::to_string(index));
    r.params = std::move(params);
    return r;
  }
  // Demonstration attempt `attempt` of the canonical scene.
  static EpisodeRequest demonstration(uint64_t study_seed, std::string_view task, int64_t attempt,
                                      ParamMap params = {}) {
    EpisodeRequest r;
    r.kind = EpisodeKind::demo;
    r.index = attempt;
    r.seed = episode_seed(study_seed, task, "demo", "original", std::to_string(attempt));
    r.params = std::move(params);
    return r;
  }
  // Member `member` of pre-training group `group`: own scale and camera, shared script or state.
  static EpisodeRequest pretraining(uint64_t study_seed, std::string_view task, int64_t group, int32_t member,
                                    ParamMap params = {}) {
    EpisodeRequest r;
    r.kind = EpisodeKind::pretrain;
    r.index = group;
    r.member = member;
    r.seed = episode_seed(study_seed, task, "pretrain", std::to_string(group), std::to_string(member));
    r.group_seed = episode_seed(study_seed, task, "pretrain", std::to_string(group), "group");
    r.params = std::move(params);
    return r;
  }
};

// A measure of a final state other than the reward (Task::metrics).
struct TaskMetric {
  std::string name;  // a stable identifier: the column and key it is stored under, e.g. "flaps_closed"
  double value = 0;
};

// A scripted expert for one episode: also evaluated as the oracle row.
class Expert {
 public:
  virtual ~Expert() = default;
  virtual Action act(const Observation& obs) = 0;
  virtual bool finished() const = 0;  // past the sketch's last segment
};

class Task {
 public:
  virtual ~Task() = default;
  virtual Status make_episode(const EpisodeRequest& request, EpisodeScene* out) const = 0;
  virtual std::unique_ptr<Expert> make_expert(const EpisodeScene& scene) const = 0;
  // Reward in [0, 1] of a state (the metric uses the state after the last control step).
  virtual double reward(const EpisodeScene& scene, const WorldState& state) const = 0;
  // Complete ground-truth vertices M (info().mesh_vertices of them, fixed order) of a state, for
  // pre-training samples; and the triangles over them (stored once per dataset).
  virtual void mesh_vertices(const EpisodeScene& scene, const WorldState& state, std::vector<float>* xyz) const {
    (void)scene;
    (void)state;
    xyz->clear();
  }
  virtual std::vector<int32_t> mesh_triangles() const { return {}; }
  // Further measures of a final state beside the reward, each in [0, 1] under a name of its own, e.g. the
  // paper's real-robot metrics of Table I (the fraction of flaps fully closed; the fraction of the box's
  // top covered as seen from above). Recorded with every evaluation episode and reported beside the
  // reward. Default: none.
  virtual std::vector<TaskMetric> metrics(const EpisodeScene& scene, const WorldState& state) const {
    (void)scene;
    (void)state;
    return {};
  }
};

// ---------------------------------------------------------------------------------------------
// Policy: trains from datasets, then acts.

struct Progress {
  double fraction = 0.0;  // of this cell
  double loss = -1.0;     // current training loss, < 0 when none
  std::string message;
};

// Metrics beyond the loss: a training plugin may append lines to out_dir/kMetricsFile, one JSON object
// each, e.g. {"name": "held_out_accuracy", "fraction": 0.5, "value": 0.21} (fraction: of the cell's
// work, as in Progress). The harness stores them beside the loss curve it records from Progress and
// plots both in the report; a line it cannot read is skipped.
inline constexpr const char* kMetricsFile = "metrics.jsonl";

struct TrainContext {
  std::string task;
  std::string method;
  std::vector<std::string> demo_datasets;      // HDF5, docs/design/tasks.md section 9
  std::vector<std::string> pretrain_datasets;  // HDF5 pre-training samples
  std::string pretrained;                      // encoder checkpoint from the recipe's cell, if any
  std::string recipe;                          // pretraining: which recipe to run
  std::string out_dir;                         // write the checkpoint here
  ParamMap params;                             // the method's (or recipe's) resolved parameters
  uint64_t seed = 0;
  int threads = 1;  // thread budget of this cell
  std::function<void(const Progress&)> progress;
  std::function<void(const std::string&)> log;
};

class Policy {
 public:
  virtual ~Policy() = default;
  // Runs pre-training recipe ctx.recipe; writes ctx.out_dir/checkpoint. Returns the checkpoint path.
  virtual Status pretrain(const TrainContext& ctx, std::string* checkpoint) {
    (void)ctx;
    (void)checkpoint;
    return Status::error("this policy has no pre-training recipe");
  }
  // Trains the policy; writes its checkpoint below ctx.out_dir and returns its path.
  virtual Status train(const TrainContext& ctx, std::string* checkpoint) = 0;
  // Loads a checkpoint written by train(); refuses truncated or foreign files with a message.
  virtual Status load(const std::string& checkpoint, const ParamMap& params, int threads) = 0;
  // Starts an episode; `seed` is the episode's `policy` stream (random.h).
  virtual void reset(uint64_t seed) = 0;
  virtual Status act(const Observation& obs, Action* action) = 0;
};

}  // namespace equivbench
