#include "scene_kit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "camera.h"
#include "equivbench/params.h"

namespace equivbench {

geo::Vec3 Placement::to_world(const geo::Vec3& o) const {
  const double c = std::cos(psi), s = std::sin(psi);
  return {c * o[0] - s * o[1] + dx, s * o[0] + c * o[1] + dy, o[2]};
}

geo::Vec3 Placement::rotate(const geo::Vec3& v) const {
  const double c = std::cos(psi), s = std::sin(psi);
  return {c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]};
}

const std::vector<std::string>& evaluation_setups() {
  static const std::vector<std::string> s = {"original", "rot",   "scale",    "rot_scale",
                                             "pos",      "large", "rot_view", "rot_scale_view"};
  return s;
}

std::vector<double> sample_scales(Rng& rng, int k) {
  std::vector<double> f(k);
  while (true) {
    for (double& x : f) x = rng.uniform(1.0, 2.0);
    const auto [lo, hi] = std::minmax_element(f.begin(), f.end());
    if (*hi / *lo <= 1.33) return f;
  }
}

SetupSample sample_setup(const std::string& setup, int k, uint64_t episode_seed) {
  Rng rng(episode_seed, "scene");
  SetupSample s;
  s.scales.assign(k, 1.0);
  const bool view = setup == "rot_view" || setup == "rot_scale_view";
  const bool rot = setup == "rot" || setup == "rot_scale" || view;
  const bool scale = setup == "scale" || setup == "rot_scale" || setup == "rot_scale_view";
  const bool near_pose = setup == "pos" || setup == "large";
  if (rot) s.placement.psi = rng.uniform(0.0, 2.0 * geo::kPi);
  if (near_pose) {
    s.placement.psi = rng.uniform(-15.0, 15.0) * geo::kPi / 180.0;
    s.placement.dx = rng.uniform(-0.2, 0.2);
    s.placement.dy = rng.uniform(-0.2, 0.2);
  }
  if (scale) s.scales = sample_scales(rng, k);
  if (setup == "large") s.scales.assign(k, rng.uniform(4.0, 6.0));
  if (view) s.camera_yaw = s.placement.psi;
  return s;
}

std::string exact(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

double geometric_mean(const std::vector<double>& v) {
  double log_sum = 0;
  for (double x : v) log_sum += std::log(x);
  return v.empty() ? 1.0 : std::exp(log_sum / v.size());
}

ClothPatch make_cloth_grid(int nx, int ny, double x0, double y0, double sx, double sy, double z, const Placement& pl,
                           double mass) {
  ClothPatch c;
  c.nx = nx;
  c.ny = ny;
  c.mass = mass;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const geo::Vec3 w = pl.to_world({x0 + i * sx, y0 + j * sy, z});
      c.rest_positions.insert(c.rest_positions.end(), w.begin(), w.end());
    }
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const int a = nx * j + i, b = a + 1, d = a + nx, e = d + 1;
      c.triangles.insert(c.triangles.end(), {a, b, e, a, e, d});
    }
  return c;
}

void record_sample(const SetupSample& s, const std::vector<std::string>& names, EpisodeScene* scene) {
  scene->info["psi"] = exact(s.placement.psi);
  scene->info["dx"] = exact(s.placement.dx);
  scene->info["dy"] = exact(s.placement.dy);
  for (size_t i = 0; i < names.size() && i < s.scales.size(); ++i)
    scene->info["scale_" + names[i]] = exact(s.scales[i]);
}

std::vector<ParamSpec> observation_and_physics_specs(const std::string& default_dt) {
  return {
      {"obs.n_points", ParamType::integer, "1024", "points per observation cloud"},
      {"obs.sampler", ParamType::text, "fps", "down-sampling: fps (farthest point) or random"},
      {"obs.voxel", ParamType::boolean, "true", "voxel pre-filter (leaf 0.004 x camera distance) before sampling"},
      {"physics.dt", ParamType::number, default_dt, "physics step h in seconds: 1/240, 1/480 or 1/960"},
  };
}

Status apply_observation_and_physics(const ParamMap& values, const std::vector<ParamSpec>& specs, EpisodeScene* scene) {
  try {
    Params p(values, specs);
    scene->n_points = static_cast<int32_t>(p.integer("obs.n_points"));
    scene->sampler = p.text("obs.sampler");
    scene->voxel = p.boolean("obs.voxel");
    scene->scene.dt = p.number("physics.dt");
  } catch (const BadParam& e) {
    return Status::error(e.what());
  }
  if (scene->n_points < 16) return Status::error("obs.n_points must be at least 16");
  if (scene->sampler != "fps" && scene->sampler != "random")
    return Status::error("obs.sampler must be fps or random, not '" + scene->sampler + "'");
  const double hz = 1.0 / scene->scene.dt;
  if (std::abs(hz - 240) > 1e-6 && std::abs(hz - 480) > 1e-6 && std::abs(hz - 960) > 1e-6)
    return Status::error("physics.dt must be 1/240, 1/480 or 1/960 s");
  return Status::success();
}

std::vector<ParamSpec> cloth_material_specs() {
  // 5 solver iterations since cloth_fold and object_cover 1.1.0 (10 before): every expert keeps 0.97-1.00
  // in every setup, the most stretched links stretch 2-4 points more, and a cloth episode costs 35-42 %
  // less (docs/performance.md, "The cloth solver's iterations").
  return {
      {"cloth.k_lst", ParamType::number, "0.9", "linear stiffness of the cloth's links"},
      {"cloth.bending_k_lst", ParamType::number, "0.3", "stiffness of the bending links"},
      {"cloth.piterations", ParamType::integer, "5", "cloth position-solver iterations"},
      {"cloth.kdf", ParamType::number, "0.8", "cloth dynamic friction factor"},
      {"cloth.self_collision", ParamType::boolean, "false", "node-repulsion self-collision (off, as EquiBot)"},
  };
}

ParamMap cloth_material(const ParamMap& values, const std::vector<ParamSpec>& specs) {
  Params p(values, specs);
  ParamMap m;
  for (const auto& s : cloth_material_specs()) m[s.key.substr(6)] = p.text(s.key);  // drop "cloth."
  return m;
}

ParamSpec pretrain_pairs_spec() {
  return {"pretrain.pairs", ParamType::text, "instances",
          "pre-training pairs: instances (two instances, two cameras), views (one instance, two cameras) or "
          "mixed (views in even groups, instances in odd ones)"};
}

bool pretrain_group_is_one_instance(const EpisodeRequest& req, const std::string& pairs) {
  return pairs == "views" || (pairs == "mixed" && req.index % 2 == 0);
}

Status pretrain_instance_seed(const EpisodeRequest& req, const std::string& pairs, uint64_t* seed) {
  if (pairs != "instances" && pairs != "views" && pairs != "mixed")
    return Status::error("pretrain.pairs must be instances, views or mixed, not '" + pairs + "'");
  *seed = pretrain_group_is_one_instance(req, pairs) ? req.group_seed : req.seed;
  return Status::success();
}

Status begin_scene(const EpisodeRequest& req, const std::vector<ParamSpec>& specs, int k, EpisodeScene* scene,
                   SetupSample* sample, uint64_t* instance_seed) {
  *scene = EpisodeScene();
  if (Status s = apply_observation_and_physics(req.params, specs, scene); !s) return s;
  *sample = sample_setup(req.kind == EpisodeKind::eval ? req.setup : "original", k, req.seed);
  *instance_seed = req.seed;
  if (req.kind != EpisodeKind::pretrain) return Status::success();
  // own scale factors (or the group's), canonical pose; the member's camera supplies the rotation
  const Params p(req.params, specs);
  if (Status s = pretrain_instance_seed(req, p.text("pretrain.pairs"), instance_seed); !s) return s;
  Rng rng(*instance_seed, "scene");
  sample->scales = sample_scales(rng, k);
  return Status::success();
}

Camera pretrain_camera(uint64_t member_seed, double pitch_lo, double pitch_hi, double distance,
                       const std::array<double, 3>& target) {
  Rng rng(member_seed, "camera");
  const double yaw = rng.uniform(0.0, 2.0 * geo::kPi);
  const double pitch = rng.uniform(pitch_lo, pitch_hi) * geo::kPi / 180.0;
  const double d = distance * rng.uniform(0.85, 1.15);
  return camera_from_spherical(yaw, pitch, d, target);
}

void append_box_lattice(const Pose& pose, const geo::Vec3& half, int n, std::vector<float>* xyz) {
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        if (i != 0 && i != n - 1 && j != 0 && j != n - 1 && k != 0 && k != n - 1) continue;
        const double f = 1.0 / (n - 1);
        const geo::Vec3 local{-half[0] + 2 * half[0] * i * f, -half[1] + 2 * half[1] * j * f,
                              -half[2] + 2 * half[2] * k * f};
        const geo::Vec3 w = geo::transform(pose, local);
        xyz->insert(xyz->end(), {static_cast<float>(w[0]), static_cast<float>(w[1]), static_cast<float>(w[2])});
      }
}

SketchExpert::SketchExpert(std::vector<SketchSegment> segments, std::vector<geo::Vec3> start_unit,
                           float initial_gripper)
    : segments_(std::move(segments)), gripper_(initial_gripper) {
  std::vector<geo::Vec3> prev = std::move(start_unit);
  for (const auto& s : segments_) {
    double longest = 0;
    for (size_t e = 0; e < s.targets_unit.size(); ++e)
      longest = std::max(longest, geo::distance(prev[e], s.targets_unit[e]));
    steps_.push_back(s.fixed_steps > 0 ? s.fixed_steps : steps_for(longest));
    prev = s.targets_unit;
  }
}

int SketchExpert::total_steps() const {
  int n = 0;
  for (int s : steps_) n += s;
  return n;
}

Action SketchExpert::act(const Observation& obs) {
  const size_t E = obs.gripper.size();
  Action a;
  a.values.assign(4 * E, 0.f);
  if (finished()) {
    for (size_t e = 0; e < E; ++e) a.values[4 * e + 3] = gripper_;
    return a;
  }
  const SketchSegment& seg = segments_[segment_];
  if (k_ == 0) {  // the segment starts from the observed position
    segment_start_.clear();
    for (size_t e = 0; e < E; ++e)
      segment_start_.push_back({obs.ee_pos[3 * e], obs.ee_pos[3 * e + 1], obs.ee_pos[3 * e + 2]});
  }
  const int n = steps_[segment_];
  ++k_;
  const double tau = static_cast<double>(k_) / n;
  const double sigma = tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);  // minimum jerk
  const bool last = k_ == n;
  for (size_t e = 0; e < E; ++e) {
    const geo::Vec3 w =
        geo::add(segment_start_[e], geo::scale(geo::sub(seg.targets_world[e], segment_start_[e]), sigma));
    for (int d = 0; d < 3; ++d)
      a.values[4 * e + d] = static_cast<float>(std::clamp(5.0 * (w[d] - obs.ee_pos[3 * e + d]), -1.0, 1.0));
    a.values[4 * e + 3] = last ? seg.gripper : gripper_;
  }
  if (last) {
    gripper_ = seg.gripper;
    ++segment_;
    k_ = 0;
  }
  return a;
}

}  // namespace equivbench
