// Box Closing (docs/design/tasks.md section 5): two grippers push a box's two side flaps shut, then its lid.
// Contents are present in demonstrations and pre-training samples and removed at test time.
#include <algorithm>
#include <cmath>

#include "camera.h"
#include "equivbench/params.h"
#include "scene_kit.h"

namespace {

using namespace equivbench;
using geo::Vec3;

constexpr int kHorizon = 100;
constexpr double kWall = 0.005;  // T_w, fixed
constexpr int kParts = 8;        // bottom, 4 walls, left flap, right flap, lid
// a flap counts as fully closed within 10 degrees of flat [ours; the paper counts closed flaps by eye]
constexpr double kClosedWithin = 10 * geo::kPi / 180;
enum Part { kBottom = 0, kLeftWall, kRightWall, kFrontWall, kBackWall, kLeftFlap, kRightFlap, kLid };

std::vector<ParamSpec> specs() {
  // 1/960 s: at the 4-6x scale of `large` the grippers move 5x faster, and at 1/240 s the thin flaps
  // sometimes slipped past them (docs/tasks.md)
  std::vector<ParamSpec> s = observation_and_physics_specs("0.0010416666666666667");
  s.push_back({"box.contents", ParamType::integer, "3", "cubes inside the box in demonstrations and pre-training"});
  s.push_back({"eval.contents", ParamType::boolean, "false", "keep the contents at test time (diagnosis only)"});
  s.push_back({"pretrain.contents", ParamType::boolean, "true", "contents in pre-training samples"});
  s.push_back(pretrain_pairs_spec());
  s.push_back({"flap.mass", ParamType::number, "0.1", "mass of each flap (kg)"});
  s.push_back({"flap.friction", ParamType::number, "0.5", "contact friction of the flaps"});
  s.push_back({"expert.sweep_x", ParamType::number, "0.3",
               "inner x of the side-flap sweep, in box lengths L (EquiBot: 0.4; docs/tasks.md says why 0.3)"});
  s.push_back({"gripper.radius", ParamType::number, "0.02",
               "gripper sphere radius at unit scale (m); scales with the geometric mean"});
  return s;
}
const std::vector<ParamSpec>& param_specs() {
  static const std::vector<ParamSpec> s = specs();
  return s;
}

struct BoxGeometry {
  double L, W, H;
  explicit BoxGeometry(const std::vector<double>& s) : L(0.145 * s[0]), W(0.12 * s[1]), H(0.115 * s[2]) {}
  // part sizes (full) and centres in B, table order
  std::array<Vec3, kParts> sizes() const {
    return {{{L - kWall, W - kWall, kWall},
             {kWall, W - kWall, H},
             {kWall, W - kWall, H},
             {L + kWall, kWall, H - kWall},
             {L + kWall, kWall, H},
             {L / 3, W, kWall},
             {L / 3, W, kWall},
             {L + kWall, W + kWall, kWall}}};
  }
  std::array<Vec3, kParts> centres() const {
    return {{{0, 0, kWall / 2},
             {-L / 2, 0, H / 2},
             {L / 2, 0, H / 2},
             {0, -W / 2, (H - kWall) / 2},
             {0, W / 2, H / 2},
             {-(L + kWall) / 2 - L / 6, -kWall / 2, H - kWall / 2},
             {(L + kWall) / 2 + L / 6, -kWall / 2, H - kWall / 2},
             {0, W + kWall, H + kWall / 2}}};
  }
  // hinge lines in B: pivot and axis of the left flap, right flap and lid
  std::array<std::pair<Vec3, Vec3>, 3> hinges() const {
    return {{{{-(L + kWall) / 2, -kWall / 2, H - kWall / 2}, {0, 1, 0}},
             {{(L + kWall) / 2, -kWall / 2, H - kWall / 2}, {0, -1, 0}},
             {{0, W / 2 + kWall / 2, H + kWall / 2}, {1, 0, 0}}}};
  }
};

// B -> W: B sits at O (0, 0, H/2), then the placement.
Vec3 b_to_w(const Placement& pl, const BoxGeometry& g, const Vec3& b) {
  return pl.to_world({b[0], b[1], b[2] + g.H / 2});
}

// Pose of a flap (0 left, 1 right, 2 lid) at angle q, in B.
Pose flap_pose_b(const BoxGeometry& g, int flap, double q) {
  const auto [pivot, axis] = g.hinges()[flap];
  Pose at_zero;
  at_zero.position = g.centres()[kLeftFlap + flap];
  return geo::hinge_pose(pivot, axis, at_zero, q);
}

// Penetration depth of two oriented boxes: the smallest overlap over the 15 separating axes
// (0 when some axis separates them).
double obb_penetration(const Pose& a, const Vec3& ha, const Pose& b, const Vec3& hb) {
  std::array<Vec3, 3> ua, ub;
  for (int i = 0; i < 3; ++i) {
    Vec3 e{0, 0, 0};
    e[i] = 1;
    ua[i] = geo::rotate(a.rotation, e);
    ub[i] = geo::rotate(b.rotation, e);
  }
  std::vector<Vec3> axes(ua.begin(), ua.end());
  axes.insert(axes.end(), ub.begin(), ub.end());
  for (const auto& x : ua)
    for (const auto& y : ub) {
      const Vec3 c = geo::cross(x, y);
      if (geo::norm(c) > 1e-9) axes.push_back(geo::normalized(c));
    }
  const Vec3 t = geo::sub(b.position, a.position);
  double least = 1e30;
  for (const auto& n : axes) {
    double ra = 0, rb = 0;
    for (int i = 0; i < 3; ++i) {
      ra += ha[i] * std::abs(geo::dot(ua[i], n));
      rb += hb[i] * std::abs(geo::dot(ub[i], n));
    }
    const double overlap = ra + rb - std::abs(geo::dot(t, n));
    if (overlap <= 0) return 0.0;
    least = std::min(least, overlap);
  }
  return least;
}

// Do two flaps interpenetrate by more than 2 mm at these angles?
bool flaps_collide(const BoxGeometry& g, const std::array<double, 3>& q) {
  const auto sizes = g.sizes();
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j)
      if (obb_penetration(flap_pose_b(g, i, q[i]), geo::scale(sizes[kLeftFlap + i], 0.5), flap_pose_b(g, j, q[j]),
                          geo::scale(sizes[kLeftFlap + j], 0.5)) > 0.002)
        return true;
  return false;
}

// Pre-training members draw their scale factors from the group seed, so that every member can
// check the group's flap angles against every member's geometry.
std::vector<double> member_scales(uint64_t group_seed, int member) {
  Rng rng(group_seed, "scene_member_" + std::to_string(member));
  return sample_scales(rng, 3);
}

constexpr int kPretrainGroupSize = 2;  // members per pre-training group

class BoxClose final : public Task {
 public:
  Status make_episode(const EpisodeRequest& req, EpisodeScene* out) const override {
    EpisodeScene& e = *out;
    SetupSample sample;
    uint64_t instance_seed = 0;  // draws the contents of a pre-training member
    if (Status s = begin_scene(req, param_specs(), 3, &e, &sample, &instance_seed); !s) return s;
    Params p(req.params, param_specs());
    const bool pretrain = req.kind == EpisodeKind::pretrain;
    std::array<double, 3> q0{0, 0, 0};
    if (pretrain) {
      // members draw their scale factors from the group seed instead, so that each can check the group's
      // flap angles against every member's geometry
      const bool one_instance = pretrain_group_is_one_instance(req, p.text("pretrain.pairs"));
      sample.scales = member_scales(req.group_seed, one_instance ? 0 : req.member);
      Rng script(req.group_seed, "script");
      const int members = kPretrainGroupSize;
      while (true) {
        for (double& q : q0) q = script.uniform(0.0, geo::kPi);
        bool ok = true;
        for (int m = 0; m < members && ok; ++m) ok = !flaps_collide(BoxGeometry(member_scales(req.group_seed, m)), q0);
        if (ok) break;
      }
    }
    const BoxGeometry g(sample.scales);
    const Placement& pl = sample.placement;
    const auto sizes = g.sizes();
    const auto centres = g.centres();
    for (int i = 0; i < kParts; ++i) {
      BoxBody b;
      static const char* names[kParts] = {"bottom",    "left_wall", "right_wall", "front_wall",
                                          "back_wall", "left_flap", "right_flap", "lid"};
      b.name = names[i];
      b.label = i >= kLeftFlap ? kLabelFlap : kLabelBox;
      b.half_extents = geo::scale(sizes[i], 0.5);
      b.pose.position = b_to_w(pl, g, centres[i]);
      b.pose.rotation = pl.rotation();
      if (i >= kLeftFlap) {
        b.mass = p.number("flap.mass");
        b.friction = p.number("flap.friction");
        b.restitution = 0;
        const int hinge_wall = i == kLeftFlap ? kLeftWall : i == kRightFlap ? kRightWall : kBackWall;
        b.no_collision_with = {kBottom, hinge_wall};
      }
      e.scene.boxes.push_back(b);
    }
    for (int f = 0; f < 3; ++f) {
      Hinge h;
      h.body = kLeftFlap + f;
      h.parent = -1;
      h.pivot = b_to_w(pl, g, g.hinges()[f].first);
      h.axis = pl.rotate(g.hinges()[f].second);
      h.lower = 0;
      h.upper = geo::kPi;
      h.initial_angle = q0[f];
      e.scene.hinges.push_back(h);
    }
    const bool contents = req.kind == EpisodeKind::demo || (pretrain && p.boolean("pretrain.contents")) ||
                          (req.kind == EpisodeKind::eval && p.boolean("eval.contents"));
    if (contents) add_contents(g, pl, static_cast<int>(p.integer("box.contents")), instance_seed, &e);
    if (!pretrain) {  // snapshots have no grippers
      const double radius = p.number("gripper.radius") * geometric_mean(sample.scales);
      for (int sign : {-1, 1}) {
        GripperBody gr;
        gr.position = pl.to_world({sign * (g.L / 2 + 0.35 * g.L + g.L / 3), 0.1 * g.W, g.H});
        gr.radius = radius;
        gr.min_height = 0.01;
        gr.pushes_rigid = true;
        e.scene.grippers.push_back(gr);
      }
      e.info["radius"] = exact(radius);
    }
    e.segments = {kLabelBox, kLabelFlap, kLabelContents};
    e.horizon = kHorizon;
    e.pivot = {pl.dx, pl.dy, 0};
    const std::array<double, 3> target{pl.dx, pl.dy, 0.1};
    const double distance = 1.5 * std::max({g.L / 0.2, g.W / 0.2, g.H / 0.1});
    e.camera = pretrain ? pretrain_camera(req.seed, -70, -25, distance, target)
                        : camera_from_spherical(45.0 * geo::kPi / 180.0 + sample.camera_yaw, -45.0 * geo::kPi / 180.0,
                                                distance, target);
    record_sample(sample, {"x", "y", "z"}, &e);
    e.info["kind"] = episode_kind_name(req.kind);
    e.info["sweep_x"] = p.text("expert.sweep_x");
    for (int f = 0; f < 3; ++f) e.info["q0_" + std::to_string(f)] = exact(q0[f]);
    return Status::success();
  }

  std::unique_ptr<Expert> make_expert(const EpisodeScene& e) const override {
    const BoxGeometry g(
        {std::stod(e.info.at("scale_x")), std::stod(e.info.at("scale_y")), std::stod(e.info.at("scale_z"))});
    const BoxGeometry u({1, 1, 1});
    Placement pl{std::stod(e.info.at("psi")), std::stod(e.info.at("dx")), std::stod(e.info.at("dy"))};
    // sweep the side flaps past vertical, back out, around and under the lid, then flip the lid
    auto targets = [](const BoxGeometry& b, double x, double y, double z) {
      return std::array<double, 3>{x * b.L, y * b.W, z};
    };
    std::vector<SketchSegment> sketch;
    auto add = [&](double x, double y, double (*z)(const BoxGeometry&)) {
      const auto w = targets(g, x, y, z(g));
      const auto wu = targets(u, x, y, z(u));
      sketch.push_back({{pl.to_world({-w[0], w[1], w[2]}), pl.to_world({w[0], w[1], w[2]})},
                        {{-wu[0], wu[1], wu[2]}, {wu[0], wu[1], wu[2]}},
                        0.f});
    };
    add(std::stod(e.info.at("sweep_x")), 0.0, [](const BoxGeometry& b) { return b.H + b.L; });
    add(0.8, 0.7, [](const BoxGeometry& b) { return b.H + b.L / 2; });
    add(0.8, 1.8, [](const BoxGeometry& b) { return 0.8 * b.H; });
    add(0.4, 1.8, [](const BoxGeometry& b) { return 0.8 * b.H; });
    add(0.4, 0.3, [](const BoxGeometry& b) { return b.H + 1.5 * b.W; });
    const double x0 = u.L / 2 + 0.35 * u.L + u.L / 3;
    return std::make_unique<SketchExpert>(sketch, std::vector<Vec3>{{-x0, 0.1 * u.W, u.H}, {x0, 0.1 * u.W, u.H}}, 0.f);
  }

  double reward(const EpisodeScene&, const WorldState& s) const override {
    if (s.joint_angles.size() < 3) return 0.0;
    double sum = 0;
    for (int f = 0; f < 3; ++f) sum += std::clamp(s.joint_angles[f], 0.0, geo::kPi);
    return sum / (3 * geo::kPi);
  }

  // Table I's real-robot measure: the flaps fully closed (within kClosedWithin of pi), over three.
  std::vector<TaskMetric> metrics(const EpisodeScene&, const WorldState& s) const override {
    if (s.joint_angles.size() < 3) return {};
    int closed = 0;
    for (int f = 0; f < 3; ++f) closed += s.joint_angles[f] >= geo::kPi - kClosedWithin;
    return {{"flaps_closed", closed / 3.0}};
  }

  void mesh_vertices(const EpisodeScene& e, const WorldState& s, std::vector<float>* xyz) const override {
    xyz->clear();
    for (int i = 0; i < kParts && i < static_cast<int>(s.box_poses.size()); ++i)
      append_box_lattice(s.box_poses[i], e.scene.boxes[i].half_extents, 5, xyz);
  }

 private:
  static void add_contents(const BoxGeometry& g, const Placement& pl, int count, uint64_t seed, EpisodeScene* e) {
    Rng rng(seed, "contents");
    const double sx = g.L / 0.145, sy = g.W / 0.12, sz = g.H / 0.115;
    const double a = 0.03 * std::min({sx, sy, sz});
    const double shrink = a / std::sqrt(2.0);
    const double hx = (g.L - kWall) / 2 - shrink, hy = (g.W - kWall) / 2 - shrink;
    std::vector<std::array<double, 3>> placed;  // x, y, yaw
    for (int attempt = 0; static_cast<int>(placed.size()) < count && attempt < 10000; ++attempt) {
      if (attempt % 100 == 0) placed.clear();  // redraw the whole set when it jams
      const double x = rng.uniform(-hx, hx), y = rng.uniform(-hy, hy), yaw = rng.uniform(0.0, 2 * geo::kPi);
      bool ok = true;
      for (const auto& p : placed) ok &= std::hypot(p[0] - x, p[1] - y) >= std::sqrt(2.0) * a;
      if (ok) placed.push_back({x, y, yaw});
    }
    for (const auto& p : placed) {
      BoxBody c;
      c.name = "content";
      c.label = kLabelContents;
      c.half_extents = {a / 2, a / 2, a / 2};
      c.pose.position = b_to_w(pl, g, {p[0], p[1], kWall + a / 2});
      c.pose.rotation = geo::quat_mul(pl.rotation(), geo::quat_yaw(p[2]));
      e->scene.boxes.push_back(c);
    }
  }
};

PluginDescriptor describe() {
  PluginDescriptor d;
  d.kind = PluginKind::task;
  d.name = "box_close";
  d.version = "1.0.0";
  d.doc = "Box Closing: push the two side flaps shut, then the lid; reward = mean flap angle / pi (T = 100)";
  d.capabilities = {std::string(capability::rigid), std::string(capability::articulated)};
  d.task.setups = evaluation_setups();
  d.task.mesh_vertices = kParts * 98;
  d.task.pretrain_group_size = kPretrainGroupSize;
  d.task.pretrain_snapshots = true;
  d.params = param_specs();
  d.create_task = [] { return std::make_unique<BoxClose>(); };
  return d;
}

}  // namespace

EQUIVBENCH_PLUGIN(describe())
