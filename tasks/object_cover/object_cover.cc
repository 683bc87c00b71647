// Object Covering (docs/design/tasks.md section 4): two grippers pick a cloth up at two corners and drag it over
// a box; the reward is the fraction of the box inside the convex hull of the final cloth.
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/surface/convex_hull.h>

#include <algorithm>
#include <cmath>

#include "camera.h"
#include "cloth_common.h"
#include "equivbench/params.h"

namespace {

using namespace equivbench;
using geo::Vec3;

constexpr int kHorizon = 50;
constexpr int kGrid = 20;  // reward grid points per box axis

std::vector<ParamSpec> specs() {
  std::vector<ParamSpec> s = observation_and_physics_specs();
  for (auto& m : cloth_material_specs()) s.push_back(m);
  s.push_back(pretrain_pairs_spec());
  s.push_back({"cloth.mass", ParamType::number, "0.2", "total cloth mass (kg)"});
  s.push_back({"cloth.rest_gap", ParamType::number, "0.005",
               "measured resting height of a flat cloth above a support (m), subtracted before the hull"});
  s.push_back({"box.friction", ParamType::number, "0.3", "friction of the covered box"});
  return s;
}
const std::vector<ParamSpec>& param_specs() {
  static const std::vector<ParamSpec> s = specs();
  return s;
}

}  // namespace

namespace equivbench {

// R = (grid points of the box inside the hull of the lowered cloth nodes) / n^3 (docs/design/tasks.md 4).
// Exposed for tests through the task's reward; the grid lives in the box's own frame.
double cover_fraction(const std::vector<double>& nodes, double rest_gap, const Pose& box_pose, const Vec3& box_half,
                      int n) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (size_t i = 0; i + 2 < nodes.size(); i += 3)
    cloud->push_back(pcl::PointXYZ(static_cast<float>(nodes[i]), static_cast<float>(nodes[i + 1]),
                                   static_cast<float>(std::max(0.0, nodes[i + 2] - rest_gap))));
  // a cloth with no height (flat on the floor) has no volume: skip qhull, which would complain
  float zmin = 1e30f, zmax = -1e30f;
  for (const auto& p : *cloud) {
    zmin = std::min(zmin, p.z);
    zmax = std::max(zmax, p.z);
  }
  if (cloud->size() < 4 || zmax - zmin < 1e-4f) return 0.0;
  pcl::ConvexHull<pcl::PointXYZ> hull;
  hull.setInputCloud(cloud);
  hull.setDimension(3);  // left automatic, a nearly flat cloth gives a 2-D hull
  pcl::PointCloud<pcl::PointXYZ> vertices;
  std::vector<pcl::Vertices> polygons;
  hull.reconstruct(vertices, polygons);
  if (vertices.size() < 4 || polygons.size() < 4) return 0.0;  // qhull failed or the hull is degenerate
  Vec3 interior{0, 0, 0};
  for (const auto& p : vertices) interior = geo::add(interior, {p.x, p.y, p.z});
  interior = geo::scale(interior, 1.0 / vertices.size());
  struct Plane {
    Vec3 n;
    double d;
  };
  std::vector<Plane> planes;
  for (const auto& poly : polygons) {
    if (poly.vertices.size() < 3) continue;
    auto at = [&](int k) {
      const auto& p = vertices[poly.vertices[k]];
      return Vec3{p.x, p.y, p.z};
    };
    const Vec3 a = at(0), b = at(1), c = at(2);
    Vec3 normal = geo::cross(geo::sub(b, a), geo::sub(c, a));
    const double len = geo::norm(normal);
    if (len < 1e-12) continue;
    normal = geo::scale(normal, 1.0 / len);
    double d = -geo::dot(normal, a);
    if (geo::dot(normal, interior) + d > 0) {  // facet winding is unspecified: orient outward
      normal = geo::scale(normal, -1.0);
      d = -d;
    }
    planes.push_back({normal, d});
  }
  int inside = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Vec3 local{(2.0 * (i + 0.5) / n - 1) * box_half[0], (2.0 * (j + 0.5) / n - 1) * box_half[1],
                         (2.0 * (k + 0.5) / n - 1) * box_half[2]};
        const Vec3 p = geo::transform(box_pose, local);
        bool in = true;
        for (const auto& pl : planes)
          if (geo::dot(pl.n, p) + pl.d > 1e-9) {
            in = false;
            break;
          }
        inside += in;
      }
  return static_cast<double>(inside) / (n * n * n);
}

// Table I's real-robot measure: the fraction of an n x n grid over the box's top face (cell centres, in
// the box's frame) that some cloth triangle covers seen from above, i.e. lies over in the vertical
// projection, not lower than the face less the cloth's resting gap.
double top_covered_fraction(const std::vector<double>& nodes, const std::vector<int32_t>& triangles, double rest_gap,
                            const Pose& box_pose, const Vec3& box_half, int n) {
  int covered = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const Vec3 p = geo::transform(
          box_pose, {(2.0 * (i + 0.5) / n - 1) * box_half[0], (2.0 * (j + 0.5) / n - 1) * box_half[1], box_half[2]});
      bool over = false;
      for (size_t t = 0; t + 2 < triangles.size() && !over; t += 3) {
        const double* a = &nodes[3 * triangles[t]];
        const double* b = &nodes[3 * triangles[t + 1]];
        const double* c = &nodes[3 * triangles[t + 2]];
        // barycentric coordinates of p in the triangle's xy projection
        const double det = (b[1] - c[1]) * (a[0] - c[0]) + (c[0] - b[0]) * (a[1] - c[1]);
        if (std::abs(det) < 1e-14) continue;  // a triangle seen edge-on covers nothing
        const double u = ((b[1] - c[1]) * (p[0] - c[0]) + (c[0] - b[0]) * (p[1] - c[1])) / det;
        const double v = ((c[1] - a[1]) * (p[0] - c[0]) + (a[0] - c[0]) * (p[1] - c[1])) / det;
        const double w = 1 - u - v;
        if (u < 0 || v < 0 || w < 0) continue;
        over = u * a[2] + v * b[2] + w * c[2] >= p[2] - rest_gap;
      }
      covered += over;
    }
  return static_cast<double>(covered) / (n * n);
}

}  // namespace equivbench

namespace {

class ObjectCover final : public Task {
 public:
  Status make_episode(const EpisodeRequest& req, EpisodeScene* out) const override {
    EpisodeScene& e = *out;
    SetupSample sample;
    uint64_t instance_seed = 0;
    if (Status s = begin_scene(req, param_specs(), 5, &e, &sample, &instance_seed); !s) return s;
    Params p(req.params, param_specs());
    const bool pretrain = req.kind == EpisodeKind::pretrain;
    const auto& s = sample.scales;  // box x, y, z, cloth x, y
    const Placement& pl = sample.placement;
    const double ax = kClothHalfSide * s[3], ay = kClothHalfSide * s[4];
    BoxBody box;
    box.name = "covered_box";
    box.label = kLabelBox;
    box.half_extents = {0.05 * s[0], 0.035 * s[1], 0.025 * s[2]};
    box.pose.position = pl.to_world({0, 0, box.half_extents[2]});
    box.pose.rotation = pl.rotation();
    box.friction = p.number("box.friction");
    e.scene.boxes.push_back(box);
    e.scene.cloths.push_back(
        make_task_cloth(ax, ay, -1.5 * ay, pl, p.number("cloth.mass"), cloth_material(req.params, param_specs())));
    const double radius = 0.02 * geometric_mean(s);
    for (int sign : {-1, 1}) {
      GripperBody g;
      g.position = pl.to_world({sign * ax, -0.5 * ay, 0.01});
      g.radius = radius;
      g.min_height = 0.01;
      g.pushes_rigid = false;
      e.scene.grippers.push_back(g);
    }
    e.segments = {kLabelCloth, kLabelBox};
    e.horizon = kHorizon;
    e.pivot = {pl.dx, pl.dy, 0};
    const std::array<double, 3> target{pl.dx, pl.dy, 0.1};
    const double distance = 1.375 * std::max(s[3], s[4]);
    e.camera = pretrain ? pretrain_camera(req.seed, -85, -45, distance, target)
                        : camera_from_spherical(sample.camera_yaw, -75.0 * geo::kPi / 180.0, distance, target);
    record_sample(sample, {"box_x", "box_y", "box_z", "cloth_x", "cloth_y"}, &e);
    e.info["kind"] = episode_kind_name(req.kind);
    e.info["radius"] = exact(radius);
    e.info["rest_gap"] = p.text("cloth.rest_gap");
    if (pretrain) record_script(draw_cloth_script(req.group_seed, -0.5, 3.0, unit_frame(), unit_start()), &e);
    return Status::success();
  }

  std::unique_ptr<Expert> make_expert(const EpisodeScene& e) const override {
    Placement pl{std::stod(e.info.at("psi")), std::stod(e.info.at("dx")), std::stod(e.info.at("dy"))};
    const double ax = kClothHalfSide * std::stod(e.info.at("scale_cloth_x"));
    const double ay = kClothHalfSide * std::stod(e.info.at("scale_cloth_y"));
    if (e.info.at("kind") == "pretrain")
      return std::make_unique<SketchExpert>(
          cloth_script_segments(read_script(e), ClothFrame{ax, ay, -1.5 * ay, pl}, unit_frame()), unit_start(), 1.f);
    const double hb = 0.05 * std::stod(e.info.at("scale_box_z")), u = kClothHalfSide, hu = 0.05;
    auto both = [&](double x, double y, double z) {
      return std::vector<Vec3>{pl.to_world({-x, y, z}), pl.to_world({x, y, z})};
    };
    auto unit = [](double x, double y, double z) { return std::vector<Vec3>{{-x, y, z}, {x, y, z}}; };
    // lift to 2.5 box heights, carry over the box, lower and open on the last step
    std::vector<SketchSegment> sketch = {
        {both(ax, -0.5 * ay, 2.5 * hb), unit(u, -0.5 * u, 2.5 * hu), 1.f},
        {both(ax, 0.75 * ay, 2.5 * hb), unit(u, 0.75 * u, 2.5 * hu), 1.f},
        {both(ax, 0.75 * ay, 0.01), unit(u, 0.75 * u, 0.01), 0.f},
    };
    return std::make_unique<SketchExpert>(sketch, unit_start(), 1.f);
  }

  double reward(const EpisodeScene& e, const WorldState& s) const override {
    if (s.cloth_nodes.empty()) return 0.0;
    const BoxBody& box = e.scene.boxes[0];
    return cover_fraction(s.cloth_nodes[0], std::stod(e.info.at("rest_gap")), box.pose, box.half_extents, kGrid);
  }

  std::vector<TaskMetric> metrics(const EpisodeScene& e, const WorldState& s) const override {
    if (s.cloth_nodes.empty() || e.scene.cloths.empty()) return {};
    const BoxBody& box = e.scene.boxes[0];
    const Pose& pose = s.box_poses.empty() ? box.pose : s.box_poses[0];  // where the box ended up
    return {{"top_covered", top_covered_fraction(s.cloth_nodes[0], e.scene.cloths[0].triangles,
                                                 std::stod(e.info.at("rest_gap")), pose, box.half_extents, kGrid)}};
  }

  void mesh_vertices(const EpisodeScene& e, const WorldState& s, std::vector<float>* xyz) const override {
    xyz->clear();
    if (!s.cloth_nodes.empty())
      for (double v : s.cloth_nodes[0]) xyz->push_back(static_cast<float>(v));
    append_box_lattice(e.scene.boxes[0].pose, e.scene.boxes[0].half_extents, 7, xyz);
  }
  // The cloth's triangles, over the mesh's first kClothGrid^2 vertices; the box lattice after them has none.
  std::vector<int32_t> mesh_triangles() const override { return task_cloth_triangles(); }

 private:
  static ClothFrame unit_frame() { return {kClothHalfSide, kClothHalfSide, -1.5 * kClothHalfSide, Placement{}}; }
  static std::vector<Vec3> unit_start() {
    return {{-kClothHalfSide, -0.5 * kClothHalfSide, 0.01}, {kClothHalfSide, -0.5 * kClothHalfSide, 0.01}};
  }
};

PluginDescriptor describe() {
  PluginDescriptor d;
  d.kind = PluginKind::task;
  d.name = "object_cover";
  d.version = "1.1.0";
  d.doc = "Object Covering: drag a cloth over a box; reward = box volume inside the cloth's hull (T = 50)";
  d.capabilities = {std::string(capability::cloth), std::string(capability::rigid)};
  d.task.setups = evaluation_setups();
  d.task.mesh_vertices = kClothGrid * kClothGrid + 218;
  d.params = param_specs();
  d.create_task = [] { return std::make_unique<ObjectCover>(); };
  return d;
}

}  // namespace

EQUIVBENCH_PLUGIN(describe())
