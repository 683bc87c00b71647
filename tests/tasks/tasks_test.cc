// The three tasks on Bullet: experts reach their rewards in every setup, rewards match hand-computed
// states, episodes are deterministic per seed, datasets have the documented shapes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "camera.h"
#include "datagen.h"
#include "episode.h"
#include "equivbench/dataset.h"
#include "equivbench/geometry.h"
#include "main_registry.h"
#include "plugin_loader.h"
#include "scene_kit.h"

namespace fs = std::filesystem;
using namespace equivbench;

namespace {

const PluginRegistry& registry() { return equivbench::testing::main_registry(); }
const PluginDescriptor& plugin(PluginKind kind, const std::string& name) {
  const LoadedPlugin* p = registry().find(kind, name);
  if (!p) throw std::runtime_error("plugin " + name + " not built");
  return *p->descriptor;
}

EpisodeScene episode(const Task& task, const std::string& setup, int i, EpisodeKind kind = EpisodeKind::eval) {
  EpisodeRequest req = kind == EpisodeKind::demo ? EpisodeRequest::demonstration(0, "t", i)
                                                 : EpisodeRequest::evaluation(0, "t", setup, i);
  EpisodeScene scene;
  Status s = task.make_episode(req, &scene);
  if (!s) throw std::runtime_error(s.message);
  return scene;
}

// One episode of `scene` on a fresh backend of `engine`, driven by `controller`.
EpisodeOutcome run_controlled(const Task& task, const EpisodeScene& scene, const Controller& controller, uint64_t seed,
                              EpisodeOptions opt = {}, const std::string& engine = "bullet") {
  auto backend = plugin(PluginKind::backend, engine).create_backend({});
  std::string why;
  auto observer = make_observer(plugin(PluginKind::backend, engine), &why);
  return run_episode(task, *backend, *observer, scene, controller, seed, opt);
}

EpisodeOutcome run_expert(const Task& task, const EpisodeScene& scene, uint64_t seed, EpisodeOptions opt = {},
                          const std::string& engine = "bullet") {
  auto expert = task.make_expert(scene);
  return run_controlled(
      task, scene,
      [&](const Observation& o, Action* a) {
        *a = expert->act(o);
        return Status::success();
      },
      seed, opt, engine);
}

// --- the experts solve every setup on every engine (this is what shows the setups are sane) ---

class ExpertReachesReward : public ::testing::TestWithParam<std::tuple<std::string, std::string, std::string>> {};

TEST_P(ExpertReachesReward, AtLeast09OnAverageAnd08InEveryEpisode) {
  const auto& [engine, task_name, setup] = GetParam();
  if (!registry().find(PluginKind::backend, engine)) GTEST_SKIP() << engine << " backend not built";
  auto task = plugin(PluginKind::task, task_name).create_task();
  // ODE's and Simbody's cloths cost about 3 s and 8 s an episode: fewer episodes there
  const int episodes = engine != "bullet" && task_name != "box_close" ? 3 : 6;
  double total = 0;
  for (int i = 0; i < episodes; ++i) {
    const EpisodeScene scene = episode(*task, setup, i);
    EpisodeOutcome o = run_expert(*task, scene, 100 + i, {}, engine);
    EXPECT_TRUE(o.failure.empty()) << engine << " " << task_name << " " << setup << " episode " << i << ": "
                                   << o.failure;
    EXPECT_GE(o.reward, 0.8) << engine << " " << task_name << " " << setup << " episode " << i;
    EXPECT_EQ(o.empty_cloud_events, 0);
    total += o.reward;
  }
  EXPECT_GE(total / episodes, 0.9) << engine << " " << task_name << " " << setup;
}

INSTANTIATE_TEST_SUITE_P(AllEnginesTasksSetups, ExpertReachesReward,
                         ::testing::Combine(::testing::Values("bullet", "ode", "simbody"),
                                            ::testing::Values("cloth_fold", "object_cover", "box_close"),
                                            ::testing::Values("original", "rot", "scale", "rot_scale", "pos", "large")),
                         [](const auto& info) {
                           return std::get<0>(info.param) + "_" + std::get<1>(info.param) + "_" +
                                  std::get<2>(info.param);
                         });

TEST(Episodes, DeterministicPerSeedOnEveryEngine) {
  for (const std::string engine : {"bullet", "ode", "simbody"}) {
    if (!registry().find(PluginKind::backend, engine)) continue;
    for (const std::string task_name : {"object_cover", "box_close"}) {
      auto task = plugin(PluginKind::task, task_name).create_task();
      EpisodeOptions opt;
      opt.record = true;
      const EpisodeScene scene = episode(*task, "rot", 2);
      const EpisodeOutcome a = run_expert(*task, scene, 9, opt, engine), b = run_expert(*task, scene, 9, opt, engine);
      EXPECT_EQ(a.record.obs_points, b.record.obs_points) << engine << " " << task_name;
      EXPECT_EQ(a.final_state.cloth_nodes, b.final_state.cloth_nodes) << engine << " " << task_name;
      EXPECT_EQ(a.final_state.joint_angles, b.final_state.joint_angles) << engine << " " << task_name;
    }
  }
}

// --- rewards on constructed states ---

TEST(FoldReward, MatchesHandComputedValues) {
  auto task = plugin(PluginKind::task, "cloth_fold").create_task();
  const EpisodeScene scene = episode(*task, "scale", 2);
  const double sy = std::stod(scene.info.at("scale_cloth_y"));
  WorldState s;
  s.cloth_nodes = {scene.scene.cloths[0].rest_positions};
  auto& n = s.cloth_nodes[0];
  auto move = [&](int to, int from, double dz) {
    for (int d = 0; d < 3; ++d) n[3 * to + d] = scene.scene.cloths[0].rest_positions[3 * from + d];
    n[3 * to + 2] += dz;
  };
  move(420, 0, 0.0);
  move(440, 20, 0.0);  // perfectly folded: the +y corners on the -y corners
  EXPECT_DOUBLE_EQ(task->reward(scene, s), 1.0);
  move(420, 0, 0.015);
  move(440, 20, 0.015);  // within the 2 cm tolerance
  EXPECT_DOUBLE_EQ(task->reward(scene, s), 1.0);
  move(420, 0, 0.07);
  move(440, 20, 0.03);  // d = 0.05
  EXPECT_NEAR(task->reward(scene, s), 1.0 - (0.05 - 0.02) / (0.275 * sy - 0.02), 1e-9);
  s.cloth_nodes = {scene.scene.cloths[0].rest_positions};  // flat, unfolded: d = the side length
  EXPECT_NEAR(task->reward(scene, s), std::max(0.0, 1.0 - (0.275 * sy - 0.02) / (0.275 * sy - 0.02)), 1e-6);
}

// A cloth state whose hull is the box [x0, x1] x [y0, y1] x [0, z1] (nodes on its corners).
WorldState hull_state(double x0, double x1, double y0, double y1, double z1, double rest_gap) {
  WorldState s;
  std::vector<double> nodes;
  for (int i = 0; i < 441; ++i) {
    const int c = i % 8;
    nodes.insert(nodes.end(), {c & 1 ? x1 : x0, c & 2 ? y1 : y0, (c & 4 ? z1 : 0.0) + rest_gap});
  }
  s.cloth_nodes = {nodes};
  return s;
}

TEST(CoverReward, FullHalfAndNoCoverMatchHandComputedValues) {
  auto task = plugin(PluginKind::task, "object_cover").create_task();
  const EpisodeScene scene = episode(*task, "original", 0);  // box 0.10 x 0.07 x 0.05 at the origin
  const double gap = std::stod(scene.info.at("rest_gap"));
  EXPECT_DOUBLE_EQ(task->reward(scene, hull_state(-0.2, 0.2, -0.2, 0.2, 0.1, gap)), 1.0);
  // a hull that ends at x = 0 holds exactly half the box; the grid's error is at most 1/(2n) = 0.025
  EXPECT_NEAR(task->reward(scene, hull_state(-0.2, 0.0, -0.2, 0.2, 0.1, gap)), 0.5, 0.025);
  // half the height: the rest gap is subtracted first, so exactly half of it
  EXPECT_NEAR(task->reward(scene, hull_state(-0.2, 0.2, -0.2, 0.2, 0.025, gap)), 0.5, 0.025);
  // a flat cloth on the floor: a degenerate hull scores 0
  WorldState flat;
  flat.cloth_nodes = {scene.scene.cloths[0].rest_positions};
  EXPECT_DOUBLE_EQ(task->reward(scene, flat), 0.0);
  // invariant under moving, turning and scaling the whole scene: the rot_scale box
  const EpisodeScene turned = episode(*task, "rot_scale", 4);
  const BoxBody& b = turned.scene.boxes[0];
  WorldState around;
  std::vector<double> nodes;
  for (int i = 0; i < 441; ++i) {
    const int c = i % 8;
    const geo::Vec3 local{(c & 1 ? 2.0 : -2.0) * b.half_extents[0], (c & 2 ? 2.0 : -2.0) * b.half_extents[1],
                          (c & 4 ? 2.0 : -1.0) * b.half_extents[2]};
    const geo::Vec3 w = geo::transform(b.pose, local);
    nodes.insert(nodes.end(), {w[0], w[1], std::max(0.0, w[2]) + gap});
  }
  around.cloth_nodes = {nodes};
  EXPECT_DOUBLE_EQ(task->reward(turned, around), 1.0);
}

// Exact volume fraction of the box [-h, h] (per axis) on the side n.x <= d of a plane, by the
// inclusion-exclusion formula over the corners (all n_i != 0).
double exact_cut_fraction(const geo::Vec3& h, geo::Vec3 n, double d) {
  // move to the box [0, 2h] with a positive normal
  for (int i = 0; i < 3; ++i) {
    if (n[i] < 0) n[i] = -n[i];  // mirror the axis: the box is symmetric
    d += n[i] * h[i];
  }
  double v = 0;
  for (int c = 0; c < 8; ++c) {
    double dot = 0;
    int upper = 0;
    for (int i = 0; i < 3; ++i)
      if (c >> i & 1) {
        dot += n[i] * 2 * h[i];
        ++upper;
      }
    const double r = std::max(0.0, d - dot);
    v += (upper % 2 ? -1 : 1) * r * r * r;
  }
  return v / (6 * n[0] * n[1] * n[2]) / (8 * h[0] * h[1] * h[2]);
}

TEST(CoverReward, GridErrorForPlanarCutsStaysWithinTheDocumentedBound) {
  auto task = plugin(PluginKind::task, "object_cover").create_task();
  const EpisodeScene scene = episode(*task, "original", 0);
  const double gap = std::stod(scene.info.at("rest_gap"));
  const geo::Vec3 h = scene.scene.boxes[0].half_extents;
  const geo::Vec3 c = scene.scene.boxes[0].pose.position;
  Rng rng(11, "test");
  double worst = 0, sum = 0;
  const int trials = 40;
  for (int t = 0; t < trials; ++t) {
    // a random plane through the box; the hull is a large box clipped by it
    geo::Vec3 n = geo::normalized({rng.normal(), rng.normal(), rng.normal()});
    for (double& x : n)
      if (std::abs(x) < 0.05) x = x < 0 ? -0.05 : 0.05;
    n = geo::normalized(n);
    const geo::Vec3 p{rng.uniform(-h[0], h[0]), rng.uniform(-h[1], h[1]), rng.uniform(-h[2], h[2])};
    const double d_local = geo::dot(n, p);
    // vertices of a large box around the small one (its bottom on the floor, so that lowering by the
    // gap moves nothing below z = 0) clipped by n.x <= d_local: kept corners and edge crossings
    const double B = 0.3;
    const geo::Vec3 lo{-B, -B, -c[2]}, hi{B, B, B};
    std::vector<geo::Vec3> verts;
    for (int k = 0; k < 8; ++k) {
      const geo::Vec3 v{k & 1 ? hi[0] : lo[0], k & 2 ? hi[1] : lo[1], k & 4 ? hi[2] : lo[2]};
      if (geo::dot(n, v) <= d_local) verts.push_back(v);
      for (int axis = 0; axis < 3; ++axis) {
        if (k >> axis & 1) continue;
        geo::Vec3 w = v;
        w[axis] = hi[axis];
        const double a = geo::dot(n, v) - d_local, b = geo::dot(n, w) - d_local;
        if ((a < 0) != (b < 0)) verts.push_back(geo::add(v, geo::scale(geo::sub(w, v), a / (a - b))));
      }
    }
    WorldState s;
    std::vector<double> nodes;
    for (int i = 0; i < 441; ++i) {
      const geo::Vec3& v = verts[i % verts.size()];
      nodes.insert(nodes.end(), {c[0] + v[0], c[1] + v[1], c[2] + v[2] + gap});  // the reward lowers z by the gap
    }
    s.cloth_nodes = {nodes};
    const double err = std::abs(task->reward(scene, s) - exact_cut_fraction(h, n, d_local));
    worst = std::max(worst, err);
    sum += err;
  }
  // docs/tasks.md: mean 0.0003, worst 0.016 for planar cuts; the bound is 1 / (2 n) = 0.025
  EXPECT_LT(worst, 0.025);
  EXPECT_LT(sum / trials, 0.005);
}

TEST(CloseReward, FlapsAtKnownAnglesGiveTheMeanAngleOverPi) {
  auto task = plugin(PluginKind::task, "box_close").create_task();
  const EpisodeScene scene = episode(*task, "original", 0);
  WorldState s;
  s.joint_angles = {geo::kPi, geo::kPi / 2, 0.0};
  EXPECT_NEAR(task->reward(scene, s), 0.5, 1e-12);
  s.joint_angles = {geo::kPi + 0.1, geo::kPi, -0.2};  // clamped to [0, pi]
  EXPECT_NEAR(task->reward(scene, s), 2.0 / 3.0, 1e-12);
  s.joint_angles = {geo::kPi, geo::kPi, geo::kPi};
  EXPECT_DOUBLE_EQ(task->reward(scene, s), 1.0);
}

// A policy that never moves leaves every flap open, so it scores 0 in every setup on every engine. Until
// Bullet 1.3.0 an open flap in a turned scene could read 2 pi (the engine's quaternion of the other sign)
// and counted as closed: this policy then scored 1 in a Rot+Scale scene.
TEST(CloseReward, APolicyThatNeverMovesScoresZeroInEverySetupOnEveryEngine) {
  auto task = plugin(PluginKind::task, "box_close").create_task();
  for (const std::string engine : {"bullet", "ode", "simbody"}) {
    if (!registry().find(PluginKind::backend, engine)) continue;
    for (const std::string setup : {"original", "rot", "scale", "rot_scale", "pos", "large"})
      for (int i = 0; i < (engine == "simbody" ? 2 : 4); ++i) {  // Simbody's episodes cost ten times more
        const EpisodeScene scene = episode(*task, setup, i);
        const EpisodeOutcome o = run_controlled(
            *task, scene,
            [](const Observation& obs, Action* a) {
              a->values.assign(4 * obs.num_effectors(), 0.f);
              return Status::success();
            },
            7, {}, engine);
        ASSERT_TRUE(o.failure.empty()) << engine << " " << setup << " " << i << ": " << o.failure;
        EXPECT_NEAR(o.reward, 0.0, 1e-3) << engine << " " << setup << " episode " << i;
        // Simbody's joint limit is a soft stop: its flaps rest up to a degree below 0 under `large`
        for (double q : o.final_state.joint_angles)
          EXPECT_NEAR(q, 0.0, 0.05) << engine << " " << setup << " episode " << i << ": an open flap";
      }
  }
}

// Table I's real-robot measures (Task::metrics): flaps fully closed over three, and the box's top covered
// seen from above.
double metric(const Task& task, const EpisodeScene& scene, const WorldState& s, const std::string& name) {
  for (const TaskMetric& m : task.metrics(scene, s))
    if (m.name == name) return m.value;
  ADD_FAILURE() << "no metric " << name;
  return -1;
}

TEST(CloseMetric, CountsFlapsWithinTenDegreesOfClosed) {
  auto task = plugin(PluginKind::task, "box_close").create_task();
  const EpisodeScene scene = episode(*task, "original", 0);
  WorldState s;
  s.joint_angles = {geo::kPi, geo::kPi / 2, 0.0};
  EXPECT_NEAR(metric(*task, scene, s, "flaps_closed"), 1.0 / 3.0, 1e-12);
  const double deg = geo::kPi / 180;
  s.joint_angles = {geo::kPi - 9 * deg, geo::kPi - 11 * deg, geo::kPi + 0.1};  // the second is not closed
  EXPECT_NEAR(metric(*task, scene, s, "flaps_closed"), 2.0 / 3.0, 1e-12);
  s.joint_angles = {geo::kPi, geo::kPi, geo::kPi};
  EXPECT_DOUBLE_EQ(metric(*task, scene, s, "flaps_closed"), 1.0);
  EXPECT_TRUE(task->metrics(scene, WorldState{}).empty()) << "no flap state, no measure";
}

// The scene's own cloth grid, laid flat at height z over [x0, x1] x [y0, y1].
WorldState flat_cloth(const EpisodeScene& scene, double x0, double x1, double y0, double y1, double z) {
  const ClothPatch& c = scene.scene.cloths[0];
  WorldState s;
  std::vector<double> nodes;
  for (int j = 0; j < c.ny; ++j)
    for (int i = 0; i < c.nx; ++i)
      nodes.insert(nodes.end(), {x0 + (x1 - x0) * i / (c.nx - 1), y0 + (y1 - y0) * j / (c.ny - 1), z});
  s.cloth_nodes = {nodes};
  return s;
}

TEST(CoverMetric, TopCoveredSeenFromAboveMatchesHandComputedValues) {
  auto task = plugin(PluginKind::task, "object_cover").create_task();
  const EpisodeScene scene = episode(*task, "original", 0);  // box 0.10 x 0.07 x 0.05 at the origin
  const BoxBody& box = scene.scene.boxes[0];
  const double top = box.pose.position[2] + box.half_extents[2];
  const double hx = box.half_extents[0];
  // a cloth over the whole top, just above it: all covered
  EXPECT_DOUBLE_EQ(metric(*task, scene, flat_cloth(scene, -0.2, 0.2, -0.2, 0.2, top + 0.002), "top_covered"), 1.0);
  // over the half x < 0 only: the 20 x 20 grid's cell centres split exactly in half
  EXPECT_DOUBLE_EQ(metric(*task, scene, flat_cloth(scene, -0.2, 0.0, -0.2, 0.2, top + 0.002), "top_covered"), 0.5);
  // over a quarter of the top (x < -hx/2): 5 of 20 columns
  EXPECT_DOUBLE_EQ(metric(*task, scene, flat_cloth(scene, -0.2, -hx / 2, -0.2, 0.2, top + 0.002), "top_covered"), 0.25);
  // beside the box, and under its top (on the floor around it), nothing is covered seen from above
  EXPECT_DOUBLE_EQ(metric(*task, scene, flat_cloth(scene, hx + 0.01, 0.3, -0.2, 0.2, top), "top_covered"), 0.0);
  EXPECT_DOUBLE_EQ(metric(*task, scene, flat_cloth(scene, -0.2, 0.2, -0.2, 0.2, 0.0), "top_covered"), 0.0);
}

// --- determinism ---

TEST(Episodes, SameSeedGivesBitIdenticalCloudsAndRewardsAndEpisodesDiffer) {
  auto task = plugin(PluginKind::task, "object_cover").create_task();
  EpisodeOptions opt;
  opt.record = true;
  const EpisodeScene scene = episode(*task, "rot_scale", 1);
  const EpisodeOutcome a = run_expert(*task, scene, 7, opt), b = run_expert(*task, scene, 7, opt);
  EXPECT_EQ(a.record.obs_points, b.record.obs_points);
  EXPECT_EQ(a.reward, b.reward);
  const EpisodeScene other = episode(*task, "rot_scale", 2);
  EXPECT_NE(other.info.at("psi"), scene.info.at("psi"));
  const EpisodeOutcome c = run_expert(*task, other, 7, opt);
  EXPECT_NE(a.record.obs_points, c.record.obs_points);
  // the observation has the configured size and lies around the scene
  ASSERT_EQ(a.record.points, 1024);
}

TEST(Episodes, EvaluationSceneDependsOnlyOnSetupAndIndex) {
  auto task = plugin(PluginKind::task, "box_close").create_task();
  const EpisodeScene a = episode(*task, "large", 3), b = episode(*task, "large", 3);
  EXPECT_EQ(a.info, b.info);
  EXPECT_EQ(a.scene.boxes.size(), 8u);  // no contents at test time
  const EpisodeScene demo = episode(*task, "original", 0, EpisodeKind::demo);
  EXPECT_EQ(demo.scene.boxes.size(), 8u + 3u);  // contents in demonstrations
}

// pretrain.pairs: `instances` gives each member of a group its own instance, `views` one instance seen
// through each member's own camera (the same scale factors and contents, another eye), `mixed` alternates.
TEST(Pretraining, ViewPairsShareTheInstanceAndNotTheCamera) {
  for (const std::string name : {"cloth_fold", "object_cover", "box_close"}) {
    auto task = plugin(PluginKind::task, name).create_task();
    auto member = [&](int m, const std::string& pairs) {
      EpisodeScene scene;
      const EpisodeRequest req = EpisodeRequest::pretraining(0, name, 3, m, {{"pretrain.pairs", pairs}});
      if (Status s = task->make_episode(req, &scene); !s) throw std::runtime_error(s.message);
      return scene;
    };
    const std::string scale = name == "box_close" ? "scale_x" : "scale_cloth_x";
    const EpisodeScene i0 = member(0, "instances"), i1 = member(1, "instances");
    const EpisodeScene v0 = member(0, "views"), v1 = member(1, "views");
    ASSERT_TRUE(i0.info.count(scale)) << name << ": no " << scale;
    EXPECT_NE(i0.info.at(scale), i1.info.at(scale)) << name;
    EXPECT_EQ(v0.info.at(scale), v1.info.at(scale)) << name;
    EXPECT_NE(v0.camera.eye, v1.camera.eye) << name;
    auto direction = [](const Camera& c) {  // the member's camera in both settings; its distance follows the size
      return geo::normalized(geo::sub(c.eye, c.target));
    };
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(direction(v0.camera)[d], direction(i0.camera)[d], 1e-12) << name;
    ASSERT_EQ(v0.scene.boxes.size(), v1.scene.boxes.size()) << name;
    for (size_t b = 0; b < v0.scene.boxes.size(); ++b)  // box parts and contents in the same place
      EXPECT_EQ(v0.scene.boxes[b].pose.position, v1.scene.boxes[b].pose.position) << name << " box " << b;
    // mixed: group 3 is odd, so two instances; group 4 one
    EXPECT_NE(member(0, "mixed").info.at(scale), member(1, "mixed").info.at(scale)) << name;
    auto group4 = [&](int m) {
      EpisodeScene scene;
      if (Status s =
              task->make_episode(EpisodeRequest::pretraining(0, name, 4, m, {{"pretrain.pairs", "mixed"}}), &scene);
          !s)
        throw std::runtime_error(s.message);
      return scene;
    };
    EXPECT_EQ(group4(0).info.at(scale), group4(1).info.at(scale)) << name;
    EpisodeScene bad;
    const Status s =
        task->make_episode(EpisodeRequest::pretraining(0, name, 3, 0, {{"pretrain.pairs", "views2"}}), &bad);
    EXPECT_FALSE(s.ok) << name;
    EXPECT_NE(s.message.find("pretrain.pairs"), std::string::npos) << s.message;
  }
}

// The first observed cloud of an episode, from the shared camera on Bullet.
std::vector<float> first_cloud(const Task& task, const EpisodeScene& scene, uint64_t points_seed = 11) {
  auto backend = plugin(PluginKind::backend, "bullet").create_backend({});
  std::string why;
  auto observer = make_observer(plugin(PluginKind::backend, "bullet"), &why);
  if (Status s = backend->build(scene.scene); !s) throw std::runtime_error(s.message);
  Rng points_rng(points_seed, "points");
  Observation obs;
  if (Status s = observer->observe(*backend, scene, points_rng, &obs); !s) throw std::runtime_error(s.message);
  return obs.points;
}

// rot_view turns the camera with the scene: its first cloud is the Original cloud turned by the
// episode's yaw (up to the world-aligned voxel filter and the point draw), while `rot` with the same
// yaw sees the object from another side. This is what lets the rot_view setup isolate the partial view.
TEST(Setups, RotViewSeesTheOriginalSceneTurnedAndRotDoesNot) {
  for (const std::string name : {"cloth_fold", "object_cover", "box_close"}) {
    auto task = plugin(PluginKind::task, name).create_task();
    auto make = [&](const std::string& setup) {
      EpisodeRequest req = EpisodeRequest::evaluation(0, name, setup, 0);
      req.seed = 1234;  // one seed for all three setups: the same yaw in rot and rot_view
      EpisodeScene scene;
      if (Status s = task->make_episode(req, &scene); !s) throw std::runtime_error(s.message);
      return scene;
    };
    const EpisodeScene original = make("original"), view = make("rot_view"), rot = make("rot");
    const double psi = std::stod(view.info.at("psi"));
    ASSERT_EQ(view.info.at("psi"), rot.info.at("psi")) << name;  // same stream, same yaw
    ASSERT_GT(std::abs(std::sin(psi / 2)), 0.3) << name << ": pick a seed with a real turn";
    std::vector<float> turned = first_cloud(*task, original);
    const geo::Quat yaw = geo::quat_yaw(psi);
    for (size_t i = 0; i < turned.size(); i += 3) {  // the pivot is the origin in both setups
      const geo::Vec3 p = geo::rotate(yaw, {turned[i], turned[i + 1], turned[i + 2]});
      for (int d = 0; d < 3; ++d) turned[i + d] = static_cast<float>(p[d]);
    }
    // two point draws of the same cloud differ by about half the point spacing: the noise floor
    const double draws = chamfer_distance(first_cloud(*task, original, 11), first_cloud(*task, original, 12));
    const double view_gap = chamfer_distance(turned, first_cloud(*task, view)),
                 rot_gap = chamfer_distance(turned, first_cloud(*task, rot));
    // measured at this seed: view 1.2-1.8x the draws (the voxel grid is world-aligned), Box Closing's rot 4.7x
    EXPECT_LT(view_gap, 2 * draws) << name;
    if (name == "box_close") {
      EXPECT_GT(rot_gap, 3 * draws) << name << ": the fixed camera sees another side";
    }
  }
}

// The two *_view setups draw the scene of the setup they diagnose (the same yaw and scales from the same
// episode seed) and only turn the camera with it, so a rot_scale_view episode is a Scale scene seen from
// Scale's viewpoint (H30) and a rot_view one an Original scene seen from Original's.
TEST(Setups, TheViewSetupsDrawTheirSetupsSceneAndTurnOnlyTheCamera) {
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const SetupSample rot = sample_setup("rot", 3, seed), rot_view = sample_setup("rot_view", 3, seed),
                      rot_scale = sample_setup("rot_scale", 3, seed),
                      rot_scale_view = sample_setup("rot_scale_view", 3, seed);
    EXPECT_EQ(rot_view.placement.psi, rot.placement.psi);
    EXPECT_EQ(rot_view.scales, rot.scales);
    EXPECT_EQ(rot_scale_view.placement.psi, rot_scale.placement.psi);
    EXPECT_EQ(rot_scale_view.scales, rot_scale.scales);
    EXPECT_EQ(rot.camera_yaw, 0.0);
    EXPECT_EQ(rot_scale.camera_yaw, 0.0);
    EXPECT_EQ(rot_view.camera_yaw, rot.placement.psi);
    EXPECT_EQ(rot_scale_view.camera_yaw, rot_scale.placement.psi);
    EXPECT_GT(*std::max_element(rot_scale_view.scales.begin(), rot_scale_view.scales.end()), 1.0);
  }
  EXPECT_NE(std::find(evaluation_setups().begin(), evaluation_setups().end(), "rot_scale_view"),
            evaluation_setups().end());
}

// --- datasets ---

TEST(Datasets, DemosAndPretrainSamplesHaveTheDocumentedSchema) {
  const fs::path dir = fs::temp_directory_path() / ("eb_data_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (const std::string task : {"cloth_fold", "box_close"}) {
    DataRequest r;
    r.task = &plugin(PluginKind::task, task);
    r.backend = &plugin(PluginKind::backend, "bullet");
    r.kind = "demos";
    r.count = 2;
    r.path = (dir / (task + "-demos.h5")).string();
    nlohmann::json summary;
    ASSERT_TRUE(generate_dataset(r, nullptr, &summary).ok) << task;
    DatasetReader reader;
    ASSERT_TRUE(reader.open(r.path).ok);
    ASSERT_EQ(reader.num_demos(), 2);
    DemoRecord d;
    ASSERT_TRUE(reader.read_demo(1, &d).ok);
    EXPECT_EQ(d.points, 1024);
    EXPECT_EQ(d.effectors, 2);
    EXPECT_GT(d.steps, 30);
    EXPECT_LE(d.steps, task == "box_close" ? 100 : 50);  // the sketch length, not T
    EXPECT_GE(d.attrs.numbers.at("final_reward"), 0.9);
    EXPECT_EQ(d.obs_points.size(), size_t(d.steps) * 1024 * 3);
    EXPECT_EQ(d.actions.size(), size_t(d.steps) * 8);
    for (float v : d.actions) EXPECT_LE(std::abs(v), 1.0f);
    EXPECT_TRUE(d.attrs.numbers.count("noise_u"));

    r.kind = "pretrain";
    r.count = 4;
    r.path = (dir / (task + "-pretrain.h5")).string();
    ASSERT_TRUE(generate_dataset(r, nullptr, &summary).ok) << task;
    ASSERT_TRUE(reader.open(r.path).ok);
    ASSERT_EQ(reader.num_groups(), 2);
    PretrainMember m0, m1;
    ASSERT_TRUE(reader.read_member(1, 0, &m0).ok);
    ASSERT_TRUE(reader.read_member(1, 1, &m1).ok);
    EXPECT_EQ(m0.vertices, task == "box_close" ? 784 : 441);
    EXPECT_EQ(m0.frames, m1.frames);  // members share the script, so the frame count
    EXPECT_EQ(m0.points, 1024);
    EXPECT_NE(
        m0.attrs.numbers.at("scale_" + std::string(task == "box_close" ? "x" : "cloth_x")),
        m1.attrs.numbers.at("scale_" + std::string(task == "box_close" ? "x" : "cloth_x")));  // different instances
    if (task == "box_close") {
      EXPECT_EQ(m0.frames, 1);
      EXPECT_EQ(m0.attrs.numbers.at("q0_2"), m1.attrs.numbers.at("q0_2"));  // the same flap angles
    }
  }
  // demonstrations in the evaluation scenes of another setup (for `fit`): demo k is evaluation episode k
  DataRequest r;
  r.task = &plugin(PluginKind::task, "cloth_fold");
  r.backend = &plugin(PluginKind::backend, "bullet");
  r.kind = "demos";
  r.count = 1;
  r.setup = "rot";
  r.path = (dir / "rot-demos.h5").string();
  nlohmann::json summary;
  ASSERT_TRUE(generate_dataset(r, nullptr, &summary).ok);
  ASSERT_EQ(summary.value("attempts", 0), 1);  // attempt 0 kept, so demo 0 is evaluation episode 0
  DatasetReader reader;
  ASSERT_TRUE(reader.open(r.path).ok);
  DemoRecord d;
  ASSERT_TRUE(reader.read_demo(0, &d).ok);
  EpisodeScene scene;
  auto task = r.task->create_task();
  const EpisodeRequest eval = EpisodeRequest::evaluation(0, "cloth_fold", "rot", 0);
  ASSERT_TRUE(task->make_episode(eval, &scene).ok);
  EXPECT_EQ(d.attrs.texts.at("setup"), "rot");
  EXPECT_EQ(d.attrs.texts.at("episode_seed"), std::to_string(eval.seed));
  EXPECT_DOUBLE_EQ(d.attrs.numbers.at("psi"), std::stod(scene.info.at("psi")));
  fs::remove_all(dir);
}

// data.demo_views: each demonstration also recorded by cameras turned about the vertical through the
// target; a view is the same states and actions under another partial cloud, and the first file's
// demonstration is the one a single camera records.
TEST(Datasets, DemoViewsRecordTheSameDemonstrationFromTurnedCameras) {
  const fs::path dir = fs::temp_directory_path() / ("eb_views_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  DataRequest r;
  r.task = &plugin(PluginKind::task, "box_close");
  r.backend = &plugin(PluginKind::backend, "bullet");
  r.kind = "demos";
  r.count = 1;
  r.path = (dir / "one.h5").string();
  nlohmann::json summary;
  ASSERT_TRUE(generate_dataset(r, nullptr, &summary).ok);
  r.demo_views = 4;
  r.path = (dir / "four.h5").string();
  ASSERT_TRUE(generate_dataset(r, nullptr, &summary).ok);
  DatasetReader one, four;
  ASSERT_TRUE(one.open((dir / "one.h5").string()).ok);
  ASSERT_TRUE(four.open((dir / "four.h5").string()).ok);
  ASSERT_EQ(four.num_demos(), 4);
  DemoRecord single, own;
  ASSERT_TRUE(one.read_demo(0, &single).ok);
  ASSERT_TRUE(four.read_demo(0, &own).ok);
  EXPECT_EQ(own.obs_points, single.obs_points);  // the scene's own camera and draw are untouched
  EXPECT_EQ(own.actions, single.actions);
  const auto& q = [&](int i) { return own.attrs.numbers.at("camera_target_" + std::to_string(i)); };
  const auto& eye = [](const DemoRecord& d, int i) { return d.attrs.numbers.at("camera_eye_" + std::to_string(i)); };
  for (int j = 1; j < 4; ++j) {
    DemoRecord view;
    ASSERT_TRUE(four.read_demo(j, &view).ok);
    EXPECT_EQ(view.attrs.numbers.at("view"), j);
    EXPECT_EQ(view.steps, own.steps);
    EXPECT_EQ(view.actions, own.actions);
    EXPECT_EQ(view.obs_ee_pos, own.obs_ee_pos);
    EXPECT_EQ(view.obs_gripper, own.obs_gripper);
    ASSERT_EQ(view.obs_points.size(), own.obs_points.size());
    EXPECT_NE(view.obs_points, own.obs_points);
    // the eye turned by 90 j degrees about the vertical through the target, at the same height
    const double a = 0.5 * geo::kPi * j, dx = eye(own, 0) - q(0), dy = eye(own, 1) - q(1);
    EXPECT_NEAR(eye(view, 0), q(0) + std::cos(a) * dx - std::sin(a) * dy, 1e-9);
    EXPECT_NEAR(eye(view, 1), q(1) + std::sin(a) * dx + std::cos(a) * dy, 1e-9);
    EXPECT_EQ(eye(view, 2), eye(own, 2));
    // the clouds are of one box: their centroids differ by less than the box's half-length (0.1 m)
    double c[2][3] = {};
    const size_t n = own.obs_points.size() / 3;
    for (size_t k = 0; k < n; ++k)
      for (int d = 0; d < 3; ++d) {
        c[0][d] += own.obs_points[3 * k + d] / n;
        c[1][d] += view.obs_points[3 * k + d] / n;
      }
    EXPECT_LT(std::hypot(c[0][0] - c[1][0], c[0][1] - c[1][1], c[0][2] - c[1][2]), 0.1) << "view " << j;
  }
  EXPECT_EQ(four.file_attributes().numbers.at("demo_views"), 4);

  // a backend that delivers its own clouds (a robot; here the fixture) has no camera the harness can turn
  PluginRegistry fixtures;
  fixtures.scan({FIXTURE_PLUGIN_DIR});
  r.task = fixtures.find(PluginKind::task, "fixture_reach")->descriptor;
  r.backend = fixtures.find(PluginKind::backend, "fixture_points")->descriptor;
  r.path = (dir / "robot.h5").string();
  const Status refused = generate_dataset(r, nullptr, &summary);
  EXPECT_FALSE(refused.ok);
  EXPECT_NE(refused.message.find("data.demo_views 4: backend fixture_points observes with its own camera"),
            std::string::npos)
      << refused.message;
  EXPECT_FALSE(fs::exists(r.path + ".partial"));
  fs::remove_all(dir);
}

}  // namespace
