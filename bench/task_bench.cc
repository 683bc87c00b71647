// Benchmarks of the simulation side: the camera pipeline and one control step of each task on each
// backend. Run: build/bin/equivbench_bench (figures in docs/tasks.md).
#include <benchmark/benchmark.h>

#include <algorithm>

#include "camera.h"
#include "episode.h"
#include "equivbench/cloth.h"
#include "equivbench/geometry.h"
#include "farthest_point.h"
#include "plugin_loader.h"

using namespace equivbench;

namespace {

const PluginRegistry& registry() {
  static PluginRegistry* reg = [] {
    auto* r = new PluginRegistry();
    r->scan_default();
    return r;
  }();
  return *reg;
}

struct Episode {
  std::unique_ptr<Task> task;
  std::unique_ptr<Backend> backend;
  EpisodeScene scene;
  std::unique_ptr<Expert> expert;
  const PluginDescriptor* backend_d = nullptr;
  bool ok = false;
  Episode(const std::string& task_name, const std::string& backend_name, const std::string& setup) {
    const LoadedPlugin* t = registry().find(PluginKind::task, task_name);
    const LoadedPlugin* b = registry().find(PluginKind::backend, backend_name);
    if (!t || !b) return;
    task = t->descriptor->create_task();
    backend_d = b->descriptor;
    backend = backend_d->create_backend({});
    const EpisodeRequest req = EpisodeRequest::evaluation(0, task_name, setup, 0);
    ok = task->make_episode(req, &scene).ok && backend->build(scene.scene).ok;
    expert = task->make_expert(scene);
  }
};

// The down-sampler alone on a real voxel-filtered cloud (the task's first observation): farthest-point
// sampling to 1024 points, the vectorised loop (argument 1) against the reference loop (0).
void BM_FarthestPoint(benchmark::State& state, const char* task) {
  Episode e(task, "bullet", "original");
  if (!e.ok) return state.SkipWithError("plugins not found");
  CameraPipeline camera;
  Rng rng(1, "points");
  Observation obs;
  camera.observe(*e.backend, e.scene, rng, &obs);
  const std::vector<float> cloud =
      voxel_filter(camera.last_raw_points(), 0.004 * geo::distance(e.scene.camera.eye, e.scene.camera.target));
  const bool fast = state.range(0) == 1;
  for (auto _ : state) {
    auto idx = fast ? farthest_point_indices(cloud, 1024, 0) : farthest_point_indices_reference(cloud, 1024, 0);
    benchmark::DoNotOptimize(idx.data());
  }
  state.counters["points"] = static_cast<double>(cloud.size() / 3);
}
BENCHMARK_CAPTURE(BM_FarthestPoint, cloth_fold, "cloth_fold")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FarthestPoint, object_cover, "object_cover")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// One observation: gather triangles, rasterise 256 x 256, unproject, voxel filter, FPS to 1024.
void BM_Observation(benchmark::State& state, const char* task) {
  Episode e(task, "bullet", "original");
  if (!e.ok) return state.SkipWithError("plugins not found");
  CameraPipeline camera;
  Rng rng(1, "points");
  Observation obs;
  for (auto _ : state) {
    camera.observe(*e.backend, e.scene, rng, &obs);
    benchmark::DoNotOptimize(obs.points.data());
  }
  state.counters["raw_points"] = static_cast<double>(camera.last_raw_points().size() / 3);
}
BENCHMARK_CAPTURE(BM_Observation, cloth_fold, "cloth_fold")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Observation, object_cover, "object_cover")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Observation, box_close, "box_close")->Unit(benchmark::kMillisecond);

// The rasteriser alone.
void BM_Rasterize(benchmark::State& state) {
  Episode e("object_cover", "bullet", "original");
  if (!e.ok) return state.SkipWithError("plugins not found");
  TriangleSoup soup;
  e.backend->triangles(&soup);
  CameraModel cam(e.scene.camera);
  DepthImage img;
  for (auto _ : state) {
    rasterize(cam, soup, &img);
    benchmark::DoNotOptimize(img.depth.data());
  }
  state.counters["triangles"] = static_cast<double>(soup.labels.size());
}
BENCHMARK(BM_Rasterize)->Unit(benchmark::kMillisecond);

// The largest relative stretch of a structural or shear link of cloth 0 (0 without a cloth): how
// stiff each engine's cloth really is while the expert lifts it.
double max_stretch(const SceneDesc& scene, const WorldState& s) {
  if (scene.cloths.empty() || s.cloth_nodes.empty()) return 0;
  const ClothPatch& c = scene.cloths[0];
  double worst = 0;
  for (const cloth::Link& l : cloth::lattice(c.nx, c.ny)) {
    if (l.bending) continue;
    const double rest = geo::distance(cloth::node(c.rest_positions, l.a), cloth::node(c.rest_positions, l.b));
    const double now = geo::distance(cloth::node(s.cloth_nodes[0], l.a), cloth::node(s.cloth_nodes[0], l.b));
    worst = std::max(worst, now / rest - 1);
  }
  return worst;
}

// One control step (0.2 s: all physics sub-steps) while the expert works, without observations;
// also reports the cloth's largest link stretch seen at the end of a control step.
void BM_ControlStep(benchmark::State& state, const char* task, const char* backend) {
  Episode e(task, backend, "original");
  if (!e.ok) return state.SkipWithError("plugins not found");
  double stretch = 0;
  WorldState s;
  Observation obs;
  const int substeps = static_cast<int>(std::lround(e.scene.control_dt / e.scene.scene.dt));
  int t = 0;
  for (auto _ : state) {
    if (t++ == 30) {  // restart the episode before the sketch runs out
      state.PauseTiming();
      e.backend->build(e.scene.scene);
      e.expert = e.task->make_expert(e.scene);
      t = 0;
      state.ResumeTiming();
    }
    e.backend->read_state(&s);
    obs.ee_pos.assign(s.gripper_positions.begin(), s.gripper_positions.end());
    obs.gripper.assign(2, 1.f);
    Action a = e.expert->act(obs);
    std::vector<std::array<double, 3>> v(2);
    for (int g = 0; g < 2; ++g)
      for (int d = 0; d < 3; ++d) v[g][d] = a.values[4 * g + d];
    apply_grasp(*e.backend, s, {a.values[3] >= 0.5f, a.values[7] >= 0.5f});
    e.backend->advance(v, substeps);
    state.PauseTiming();
    stretch = std::max(stretch, max_stretch(e.scene.scene, s));
    state.ResumeTiming();
  }
  state.counters["substeps"] = substeps;
  if (!e.scene.scene.cloths.empty()) state.counters["max_stretch_%"] = 100 * stretch;
}
BENCHMARK_CAPTURE(BM_ControlStep, cloth_fold_bullet, "cloth_fold", "bullet")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ControlStep, object_cover_bullet, "object_cover", "bullet")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ControlStep, box_close_bullet, "box_close", "bullet")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ControlStep, cloth_fold_ode, "cloth_fold", "ode")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ControlStep, object_cover_ode, "object_cover", "ode")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ControlStep, box_close_ode, "box_close", "ode")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ControlStep, cloth_fold_simbody, "cloth_fold", "simbody")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ControlStep, object_cover_simbody, "object_cover", "simbody")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ControlStep, box_close_simbody, "box_close", "simbody")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
