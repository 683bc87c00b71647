// Cloth Folding (docs/design/tasks.md section 3): two grippers grasp the +y corners of a square cloth and lay
// them on the -y corners.
#include <algorithm>
#include <cmath>

#include "camera.h"
#include "cloth_common.h"
#include "equivbench/params.h"

namespace {

using namespace equivbench;
using geo::Vec3;

constexpr int kHorizon = 50;
constexpr double kFoldTolerance = 0.02;

std::vector<ParamSpec> specs() {
  std::vector<ParamSpec> s = observation_and_physics_specs();
  for (auto& m : cloth_material_specs()) s.push_back(m);
  s.push_back(pretrain_pairs_spec());
  s.push_back({"cloth.mass", ParamType::number, "0.5", "total cloth mass (kg)"});
  return s;
}
const std::vector<ParamSpec>& param_specs() {
  static const std::vector<ParamSpec> s = specs();
  return s;
}

class ClothFold final : public Task {
 public:
  Status make_episode(const EpisodeRequest& req, EpisodeScene* out) const override {
    EpisodeScene& e = *out;
    SetupSample sample;
    uint64_t instance_seed = 0;
    if (Status s = begin_scene(req, param_specs(), 2, &e, &sample, &instance_seed); !s) return s;
    Params p(req.params, param_specs());
    const bool pretrain = req.kind == EpisodeKind::pretrain;
    const double sx = sample.scales[0], sy = sample.scales[1];
    const double ax = kClothHalfSide * sx, ay = kClothHalfSide * sy;
    const Placement& pl = sample.placement;
    e.scene.cloths.push_back(
        make_task_cloth(ax, ay, 0.0, pl, p.number("cloth.mass"), cloth_material(req.params, param_specs())));
    const double radius = 0.02 * geometric_mean({sx, sy});
    for (int sign : {-1, 1}) {
      GripperBody g;
      g.position = pl.to_world({sign * 1.05 * ax, ay, 0.02});
      g.radius = radius;
      g.min_height = 0.01;
      g.pushes_rigid = false;
      e.scene.grippers.push_back(g);
    }
    e.segments = {kLabelCloth};
    e.horizon = kHorizon;
    e.pivot = {pl.dx, pl.dy, 0};
    const std::array<double, 3> target{pl.dx, pl.dy, 0.1};
    const double distance = 1.375 * std::max(sx, sy);
    e.camera = pretrain ? pretrain_camera(req.seed, -85, -45, distance, target)
                        : camera_from_spherical(sample.camera_yaw, -75.0 * geo::kPi / 180.0, distance, target);
    record_sample(sample, {"cloth_x", "cloth_y"}, &e);
    e.info["kind"] = episode_kind_name(req.kind);
    e.info["radius"] = exact(radius);
    if (pretrain) record_script(draw_cloth_script(req.group_seed, -1.5, 1.0, unit_frame(), unit_start()), &e);
    return Status::success();
  }

  std::unique_ptr<Expert> make_expert(const EpisodeScene& e) const override {
    const double sx = std::stod(e.info.at("scale_cloth_x")), sy = std::stod(e.info.at("scale_cloth_y"));
    Placement pl{std::stod(e.info.at("psi")), std::stod(e.info.at("dx")), std::stod(e.info.at("dy"))};
    const ClothFrame f{kClothHalfSide * sx, kClothHalfSide * sy, 0.0, pl};
    if (e.info.at("kind") == "pretrain")
      return std::make_unique<SketchExpert>(cloth_script_segments(read_script(e), f, unit_frame()), unit_start(), 1.f);
    // 1. lift the +y corners to mid-cloth, a half-side high; 2. lay them on the -y corners, opening
    const double ax = f.ax, ay = f.ay, u = kClothHalfSide;
    SketchSegment lift{{pl.to_world({-ax, 0, ay}), pl.to_world({ax, 0, ay})}, {{-u, 0, u}, {u, 0, u}}, 1.f};
    SketchSegment lay{
        {pl.to_world({-ax, -ay, 0.02}), pl.to_world({ax, -ay, 0.02})}, {{-u, -u, 0.02}, {u, -u, 0.02}}, 0.f};
    const std::vector<SketchSegment> sketch = {lift, lay};
    return std::make_unique<SketchExpert>(sketch, unit_start(), 1.f);
  }

  // d = 0.5 |c1(T) - c0(0)| + 0.5 |c3(T) - c2(0)|; R = clip(1 - max(0, d - 0.02) / (0.275 s_y - 0.02), 0, 1)
  double reward(const EpisodeScene& e, const WorldState& s) const override {
    if (s.cloth_nodes.empty()) return 0.0;
    const auto& rest = e.scene.cloths[0].rest_positions;
    const auto& now = s.cloth_nodes[0];
    auto node = [](const std::vector<double>& v, int k) { return Vec3{v[3 * k], v[3 * k + 1], v[3 * k + 2]}; };
    const double d =
        0.5 * geo::distance(node(now, 420), node(rest, 0)) + 0.5 * geo::distance(node(now, 440), node(rest, 20));
    const double sy = std::stod(e.info.at("scale_cloth_y"));
    return std::clamp(1.0 - std::max(0.0, d - kFoldTolerance) / (2 * kClothHalfSide * sy - kFoldTolerance), 0.0, 1.0);
  }

  void mesh_vertices(const EpisodeScene&, const WorldState& s, std::vector<float>* xyz) const override {
    xyz->assign(s.cloth_nodes.empty() ? 0 : s.cloth_nodes[0].size(), 0.f);
    for (size_t i = 0; i < xyz->size(); ++i) (*xyz)[i] = static_cast<float>(s.cloth_nodes[0][i]);
  }
  std::vector<int32_t> mesh_triangles() const override { return task_cloth_triangles(); }

 private:
  static ClothFrame unit_frame() { return {kClothHalfSide, kClothHalfSide, 0.0, Placement{}}; }
  static std::vector<Vec3> unit_start() {
    return {{-1.05 * kClothHalfSide, kClothHalfSide, 0.02}, {1.05 * kClothHalfSide, kClothHalfSide, 0.02}};
  }
};

PluginDescriptor describe() {
  PluginDescriptor d;
  d.kind = PluginKind::task;
  d.name = "cloth_fold";
  d.version = "1.1.0";
  d.doc = "Cloth Folding: grasp the two +y corners and lay them on the -y corners (T = 50)";
  d.capabilities = {std::string(capability::cloth)};
  d.task.setups = evaluation_setups();
  d.task.mesh_vertices = kClothGrid * kClothGrid;
  d.params = param_specs();
  d.create_task = [] { return std::make_unique<ClothFold>(); };
  return d;
}

}  // namespace

EQUIVBENCH_PLUGIN(describe())
