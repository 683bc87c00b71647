// Simbody 3.7 backend (docs/design/physics.md sections 6-7).
//
// Box Closing: each flap is a MobilizedBody::Pin with a MobilityLinearStop at its limits; the
// grippers are MobilizedBody::Translation bodies whose position is prescribed (Motion::Custom) and
// push the flaps through Simbody's compliant contact (sphere against a brick triangle mesh, elastic
// foundation), integrated by the error-controlled RungeKuttaMerson integrator.
//
// Cloth: one Translation point mass per node and ONE custom force element that computes every
// spring, damper and cloth contact (floor and static boxes, penalty with regularised Coulomb
// friction) in a loop over flat arrays, stepped by the fixed-step semi-explicit Euler integrator at
// a step chosen from the stiffest node's frequency. docs/design/physics.md measured a naive grid of Simbody
// force elements and Hertz contacts at 85 wall s per simulated s; this is the variant it suggested.
// A held node follows its gripper through a prescribed motion that is enabled while it is held.
#include <Simbody.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "backend_kit.h"
#include "equivbench/cloth.h"
#include "equivbench/geometry.h"
#include "equivbench/interfaces.h"
#include "equivbench/params.h"

namespace {

using namespace equivbench;
using geo::Vec3;

const std::vector<ParamSpec>& backend_specs() {
  static const std::vector<ParamSpec> s = {
      {"accuracy", ParamType::number, "1e-3", "accuracy of the error-controlled integrator (scenes without cloth)"},
      {"contact.stiffness", ParamType::number, "1e7",
       "gripper-flap compliant contact stiffness (elastic foundation, Pa/m)"},
      {"contact.dissipation", ParamType::number, "1.0", "gripper-flap contact dissipation (s/m)"},
      {"stop.stiffness", ParamType::number, "20", "flap joint-limit stiffness (N m/rad)"},
      {"stop.dissipation", ParamType::number, "0.5", "flap joint-limit dissipation (s/rad)"},
      {"hinge.damping", ParamType::number, "0.002", "viscous damping of every flap hinge (N m s/rad)"},
      {"cloth.k", ParamType::number, "1000", "stiffness of structural and shear links (N/m)"},
      {"cloth.k_bend", ParamType::number, "20", "stiffness of the distance-2 bending links (N/m)"},
      {"cloth.damping", ParamType::number, "0.05", "damping along every link (N s/m)"},
      {"cloth.contact_k", ParamType::number, "500", "penalty stiffness of a node against the floor and boxes (N/m)"},
      {"cloth.step_safety", ParamType::number, "0.9", "fraction of the explicit stability limit the cloth step uses"},
  };
  return s;
}

SimTK::Vec3 sim(const Vec3& v) { return {v[0], v[1], v[2]}; }
Vec3 ours(const SimTK::Vec3& v) { return {v[0], v[1], v[2]}; }

SimTK::Transform transform_of(const Pose& p) {
  const auto& q = p.rotation;
  return SimTK::Transform(SimTK::Rotation(SimTK::Quaternion(q[0], q[1], q[2], q[3])), sim(p.position));
}

Pose pose_of(const SimTK::Transform& X) {
  Pose p;
  p.position = ours(X.p());
  const SimTK::Vec4 q = X.R().convertRotationToQuaternion().asVec4();
  p.rotation = {q[0], q[1], q[2], q[3]};
  return p;
}

// Where every gripper is at time t: it moves at constant velocity from where the last control step
// left it, its centre clamped at min_height (the same rule as the other backends, applied in closed
// form so that the prescribed motion has exact derivatives).
struct GripperPaths {
  std::vector<Vec3> start, velocity;
  std::vector<double> min_height;
  double t0 = 0;
  // per cloth node: the gripper holding it (or -1) and its offset from that gripper
  std::vector<int> holder;
  std::vector<Vec3> offset;
  double node_floor = 0;  // backend_kit::held_node_floor

  Vec3 position(int g, double t) const {
    return backend_kit::gripper_after(start[g], velocity[g], t - t0, min_height[g]);
  }
  Vec3 speed(int g, double t) const {
    Vec3 v = velocity[g];
    if (start[g][2] + v[2] * (t - t0) <= min_height[g]) v[2] = 0;
    return v;
  }
  // A held node: its gripper's path plus its offset, never below the floor (backend_kit::held_node_position).
  Vec3 node_position(int node, int g, double t) const {
    return backend_kit::held_node_position(position(g, t), offset[node], node_floor);
  }
  Vec3 node_speed(int node, int g, double t) const {
    Vec3 v = speed(g, t);
    if (position(g, t)[2] + offset[node][2] <= node_floor) v[2] = 0;
    return v;
  }
};

// Prescribes a Translation body to a gripper's path: the gripper itself (node = -1) or a held node.
class FollowGripper final : public SimTK::Motion::Custom::Implementation {
 public:
  FollowGripper(std::shared_ptr<const GripperPaths> paths, int gripper, int node)
      : paths_(std::move(paths)), gripper_(gripper), node_(node) {}
  SimTK::Motion::Level getLevel(const SimTK::State&) const override { return SimTK::Motion::Position; }
  void calcPrescribedPosition(const SimTK::State& s, int nq, SimTK::Real* q) const override {
    const int g = which();
    const Vec3 p = node_ >= 0 ? paths_->node_position(node_, g, s.getTime()) : paths_->position(g, s.getTime());
    for (int d = 0; d < nq; ++d) q[d] = p[d];
  }
  void calcPrescribedPositionDot(const SimTK::State& s, int nq, SimTK::Real* qdot) const override {
    const int g = which();
    const Vec3 v = node_ >= 0 ? paths_->node_speed(node_, g, s.getTime()) : paths_->speed(g, s.getTime());
    for (int d = 0; d < nq; ++d) qdot[d] = v[d];
  }
  void calcPrescribedPositionDotDot(const SimTK::State&, int nq, SimTK::Real* qdotdot) const override {
    for (int d = 0; d < nq; ++d) qdotdot[d] = 0;
  }

 private:
  int which() const { return node_ >= 0 ? std::max(0, paths_->holder[node_]) : gripper_; }
  std::shared_ptr<const GripperPaths> paths_;
  int gripper_, node_;
};

// Everything the cloth force needs, as flat arrays.
struct ClothModel {
  int n = 0;
  double node_mass = 0, radius = 0.005, friction = 0.4;
  double k_contact = 500, c_contact = 0, c_friction = 0;
  std::vector<int> link_a, link_b;
  std::vector<double> rest, k, c;
  std::vector<int> q_index, u_index;  // of each node's Translation mobilizer, filled after realizeModel
  struct Obstacle {
    SimTK::Transform X_BW;  // world to box frame
    SimTK::Rotation R_WB;
    Vec3 half;
  };
  std::vector<Obstacle> boxes;  // static boxes
  bool floor = true;
};

// All springs, dampers and node contacts in one loop.
class ClothForce final : public SimTK::Force::Custom::Implementation {
 public:
  explicit ClothForce(std::shared_ptr<const ClothModel> m) : m_(std::move(m)) {}

  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>&, SimTK::Vector_<SimTK::Vec3>&,
                 SimTK::Vector& mobility) const override {
    const ClothModel& m = *m_;
    // the state's vectors are contiguous: read and write them as flat arrays (element access
    // through SimTK's matrix helpers cost more than the springs themselves)
    if (!s.getQ().hasContiguousData() || !s.getU().hasContiguousData() || !mobility.hasContiguousData())
      throw std::logic_error("simbody cloth force: state vectors are not contiguous");
    const double* q = s.getQ().getContiguousScalarData();
    const double* u = s.getU().getContiguousScalarData();
    double* out = mobility.updContiguousScalarData();
    auto pos = [&](int i) {
      const double* x = q + m.q_index[i];
      return SimTK::Vec3(x[0], x[1], x[2]);
    };
    auto vel = [&](int i) {
      const double* x = u + m.u_index[i];
      return SimTK::Vec3(x[0], x[1], x[2]);
    };
    auto push = [&](int i, const SimTK::Vec3& f) {
      double* x = out + m.u_index[i];
      x[0] += f[0];
      x[1] += f[1];
      x[2] += f[2];
    };
    for (size_t l = 0; l < m.link_a.size(); ++l) {
      const int a = m.link_a[l], b = m.link_b[l];
      const SimTK::Vec3 d = pos(b) - pos(a);
      const double len = d.norm();
      if (len < 1e-12) continue;
      const SimTK::Vec3 dir = d / len;
      const double stretch_rate = ~(vel(b) - vel(a)) * dir;
      const SimTK::Vec3 f = (m.k[l] * (len - m.rest[l]) + m.c[l] * stretch_rate) * dir;  // pulls a towards b
      push(a, f);
      push(b, -f);
    }
    for (int i = 0; i < m.n; ++i) {
      const SimTK::Vec3 p = pos(i), v = vel(i);
      if (m.floor) contact(v, SimTK::Vec3(0, 0, 1), m.radius - p[2], i, push);
      for (const auto& box : m.boxes) {
        SimTK::Vec3 normal;
        const double depth = penetration(box, p, &normal);
        if (depth > 0) contact(v, normal, depth, i, push);
      }
    }
  }

  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0; }  // not used for stepping

 private:
  // Penalty normal force with damping (never pulling), regularised Coulomb friction.
  template <class Push>
  void contact(const SimTK::Vec3& v, const SimTK::Vec3& n, double depth, int i, Push& push) const {
    if (depth <= 0) return;
    const ClothModel& m = *m_;
    const double vn = ~v * n;
    const double fn = std::max(0.0, m.k_contact * depth - m.c_contact * vn);
    const SimTK::Vec3 vt = v - vn * n;
    const double speed = vt.norm();
    SimTK::Vec3 f = fn * n;
    if (speed > 1e-12) f -= std::min(m.c_friction * speed, m.friction * fn) * (vt / speed);
    push(i, f);
  }

  // How deep a node sphere sits inside an oriented box, and the outward normal (world frame).
  double penetration(const ClothModel::Obstacle& box, const SimTK::Vec3& p_w, SimTK::Vec3* normal) const {
    const SimTK::Vec3 p = box.X_BW * p_w;
    SimTK::Vec3 c;
    bool inside = true;
    for (int d = 0; d < 3; ++d) {
      c[d] = std::clamp(p[d], -box.half[d], box.half[d]);
      inside &= std::abs(p[d]) < box.half[d];
    }
    const double r = m_->radius;
    if (!inside) {
      const SimTK::Vec3 gap = p - c;
      const double dist = gap.norm();
      if (dist >= r || dist < 1e-12) return 0;
      *normal = box.R_WB * (gap / dist);
      return r - dist;
    }
    int axis = 0;
    double least = 1e30;
    for (int d = 0; d < 3; ++d)
      if (box.half[d] - std::abs(p[d]) < least) {
        least = box.half[d] - std::abs(p[d]);
        axis = d;
      }
    SimTK::Vec3 nb(0);
    nb[axis] = p[axis] >= 0 ? 1 : -1;
    *normal = box.R_WB * nb;
    return r + least;
  }

  std::shared_ptr<const ClothModel> m_;
};

// One built world; rebuilt from scratch by every build().
struct World {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  SimTK::ContactTrackerSubsystem tracker{system};
  SimTK::CompliantContactSubsystem contact{system, tracker};
  std::vector<SimTK::MobilizedBody> boxes;       // per scene box: a Pin for a hinged flap, invalid when static
  std::vector<SimTK::MobilizedBody::Pin> flaps;  // per hinge
  std::vector<SimTK::MobilizedBody::Translation> grippers, nodes;
  std::vector<SimTK::Motion::Custom> node_motions;
  std::unique_ptr<SimTK::Integrator> integrator;
};

class SimbodyBackend final : public Backend {
 public:
  explicit SimbodyBackend(const ParamMap& params) : p_(params, backend_specs()) {}

  Status build(const SceneDesc& scene) override {
    try {
      return build_world(scene);
    } catch (const std::exception& e) {
      world_.reset();
      return Status::error(std::string("simbody: could not build the scene: ") + e.what());
    }
  }

  Status advance(const std::vector<std::array<double, 3>>& velocity, int substeps) override {
    if (!world_) return Status::error("simbody: advance before build");
    if (Status s = latch_.guard("simbody"); !s) return s;
    try {
      // the grippers' paths change only here: restart the integrator on the new prescribed motion
      SimTK::State s = world_->integrator->getState();
      const double t = s.getTime();
      for (size_t g = 0; g < paths_->start.size(); ++g) {
        paths_->start[g] = paths_->position(static_cast<int>(g), t);
        paths_->velocity[g] =
            g < velocity.size() ? Vec3{velocity[g][0], velocity[g][1], velocity[g][2]} : Vec3{0, 0, 0};
      }
      paths_->t0 = t;
      world_->integrator->initialize(s);
      for (int k = 1; k <= substeps; ++k) {
        step_to(t + k * scene_.dt);
        if (Status st = latch_.trip(check_bodies()); !st) return st;
      }
    } catch (const std::exception& e) {
      return latch_.trip(Status::error(std::string("simbody: integration failed: ") + e.what()));
    }
    return Status::success();
  }

  Status attach(int gripper, int cloth, int node) override {
    if (Status st = grasps_.check_attach("simbody", gripper, cloth, node, world_->nodes.size()); !st) return st;
    SimTK::State s = world_->integrator->getState();
    const double t = s.getTime();
    paths_->offset[node] = geo::sub(ours(world_->nodes[node].getQ(s)), paths_->position(gripper, t));
    paths_->holder[node] = gripper;
    world_->node_motions[node].enable(s);  // an Instance-stage change: the integrator starts again
    world_->system.realize(s, SimTK::Stage::Instance);
    grasps_.pin(gripper, node, paths_->offset[node]);
    world_->integrator->initialize(s);
    return Status::success();
  }

  Status release(int gripper) override {
    const int node = grasps_.unpin(gripper);
    if (node < 0) return Status::success();
    SimTK::State s = world_->integrator->getState();
    world_->node_motions[node].disable(s);
    world_->system.realize(s, SimTK::Stage::Instance);
    world_->nodes[node].setU(s, SimTK::Vec3(0));
    paths_->holder[node] = -1;
    world_->integrator->initialize(s);
    return Status::success();
  }

  void read_state(WorldState* out) const override {
    *out = WorldState();
    if (world_) {
      const SimTK::State& s = readable_state();
      if (!world_->nodes.empty()) out->cloth_nodes.push_back(node_positions(s));
      for (size_t i = 0; i < scene_.boxes.size(); ++i) out->box_poses.push_back(box_pose(s, i));
      for (const auto& f : world_->flaps) out->joint_angles.push_back(f.getOneQ(s, 0));
    }
    backend_kit::report(gripper_positions(), grasps_, latch_, out);
  }

  Status set_joint_angles(const std::vector<double>& angles) override {
    if (!world_) return Status::error("simbody: set_joint_angles before build");
    if (Status st = backend_kit::check_joint_angles("simbody", angles, world_->flaps.size()); !st) return st;
    SimTK::State s = world_->integrator->getState();
    for (size_t i = 0; i < angles.size(); ++i) {
      world_->flaps[i].setOneQ(s, 0, angles[i]);
      world_->flaps[i].setOneU(s, 0, 0);
    }
    world_->integrator->initialize(s);
    return Status::success();
  }

  void triangles(TriangleSoup* soup) const override {
    soup->clear();
    if (!world_) return;
    const SimTK::State& s = readable_state();
    std::vector<Pose> boxes;
    for (size_t i = 0; i < scene_.boxes.size(); ++i) boxes.push_back(box_pose(s, i));
    std::vector<std::vector<double>> cloths;
    if (!world_->nodes.empty()) cloths.push_back(node_positions(s));
    backend_kit::scene_triangles(scene_, boxes, cloths, gripper_positions(), soup);
  }

 private:
  std::vector<Vec3> gripper_positions() const {
    std::vector<Vec3> out;
    if (!world_) return out;
    const double t = world_->integrator->getState().getTime();
    for (size_t g = 0; g < world_->grippers.size(); ++g) out.push_back(paths_->position(static_cast<int>(g), t));
    return out;
  }

  Status build_world(const SceneDesc& scene) {
    world_.reset();
    scene_ = scene;
    latch_.reset();
    if (scene.cloths.size() > 1) return Status::error("simbody: one cloth per scene");
    auto w = std::make_unique<World>();
    SimTK::Force::UniformGravity(w->forces, w->matter, sim(scene.gravity));
    paths_ = std::make_shared<GripperPaths>();

    // hinged flaps; other boxes are static scenery (free rigid bodies would need rigid-rigid contact)
    const SimTK::ContactMaterial hard(p_.number("contact.stiffness"), p_.number("contact.dissipation"), 0.5, 0.3);
    // only gripper-flap contact: flaps never touch flaps, grippers never touch grippers (the stops
    // hold the flaps at their limits instead of the walls)
    const SimTK::ContactCliqueId flap_clique = SimTK::ContactSurface::createNewContactClique();
    const SimTK::ContactCliqueId gripper_clique = SimTK::ContactSurface::createNewContactClique();
    w->boxes.resize(scene.boxes.size());
    for (const Hinge& h : scene.hinges) {
      if (h.body < 0 || h.body >= static_cast<int>(scene.boxes.size()) || scene.boxes[h.body].mass <= 0)
        return Status::error("simbody: hinge body " + std::to_string(h.body) + " is not a dynamic box");
      if (h.parent >= 0 && scene.boxes[h.parent].mass > 0)
        return Status::error("simbody: hinges to moving parents are not supported");
      const BoxBody& b = scene.boxes[h.body];
      const SimTK::Vec3 half = sim(b.half_extents);
      const SimTK::Inertia inertia =
          b.inertia[0] > 0 ? SimTK::Inertia(sim(b.inertia)) : SimTK::Inertia(b.mass * SimTK::UnitInertia::brick(half));
      SimTK::Body::Rigid body(SimTK::MassProperties(b.mass, SimTK::Vec3(0), inertia));
      // Pin turns about the common z axis of its frames: F on the ground at the pivot with z along
      // the axis, M on the flap where F sits when q = 0 (the flap at its pose in BoxBody::pose)
      const SimTK::Transform X_GF(SimTK::Rotation(SimTK::UnitVec3(sim(h.axis)), SimTK::ZAxis), sim(h.pivot));
      const SimTK::Transform X_BM = ~transform_of(b.pose) * X_GF;
      body.addContactSurface(
          SimTK::Transform(),
          SimTK::ContactSurface(SimTK::ContactGeometry::TriangleMesh(SimTK::PolygonalMesh::createBrickMesh(half, 6)),
                                hard, 0.002)
              .joinClique(flap_clique));
      SimTK::MobilizedBody::Pin flap(w->matter.Ground(), X_GF, body, X_BM);
      SimTK::Force::MobilityLinearStop(w->forces, flap, SimTK::MobilizerQIndex(0), p_.number("stop.stiffness"),
                                       p_.number("stop.dissipation"), h.lower, h.upper);
      SimTK::Force::MobilityLinearDamper(w->forces, flap, SimTK::MobilizerUIndex(0), p_.number("hinge.damping"));
      w->boxes[h.body] = flap;
      w->flaps.push_back(flap);
    }
    for (size_t i = 0; i < scene.boxes.size(); ++i)
      if (scene.boxes[i].mass > 0 && !w->boxes[i].isInSubsystem())
        return Status::error("simbody: box '" + scene.boxes[i].name +
                             "' is dynamic but not hinged; free rigid bodies are not modelled");

    // grippers: prescribed Translation bodies; only those that push rigid bodies carry a contact sphere
    for (size_t g = 0; g < scene.grippers.size(); ++g) {
      const GripperBody& gr = scene.grippers[g];
      paths_->start.push_back(gr.position);
      paths_->velocity.push_back({0, 0, 0});
      paths_->min_height.push_back(gr.min_height);
      SimTK::Body::Rigid body(SimTK::MassProperties(1.0, SimTK::Vec3(0), SimTK::UnitInertia::sphere(gr.radius)));
      if (gr.pushes_rigid && !w->flaps.empty())
        body.addContactSurface(
            SimTK::Transform(),
            SimTK::ContactSurface(SimTK::ContactGeometry::Sphere(gr.radius), hard, 0.002).joinClique(gripper_clique));
      SimTK::MobilizedBody::Translation mobod(w->matter.Ground(), SimTK::Transform(), body, SimTK::Transform());
      SimTK::Motion::Custom(mobod, new FollowGripper(paths_, static_cast<int>(g), -1));
      w->grippers.push_back(mobod);
    }
    paths_->node_floor = backend_kit::held_node_floor(scene, cloth::particle_material_specs());
    grasps_.reset(scene.grippers.size(), paths_->node_floor);

    if (!scene.cloths.empty()) {
      if (!w->flaps.empty()) return Status::error("simbody: a cloth touching moving rigid bodies is not modelled");
      if (Status s = build_cloth(scene, w.get()); !s) return s;
    }

    w->system.realizeTopology();
    SimTK::State state = w->system.getDefaultState();
    w->system.realizeModel(state);
    for (size_t i = 0; i < w->nodes.size(); ++i) {
      cloth_->q_index[i] = w->nodes[i].getFirstQIndex(state);
      cloth_->u_index[i] = w->nodes[i].getFirstUIndex(state);
      const double* rest = &scene.cloths[0].rest_positions[3 * i];
      w->nodes[i].setQ(state, SimTK::Vec3(rest[0], rest[1], rest[2]));
    }
    for (size_t i = 0; i < scene.hinges.size(); ++i) w->flaps[i].setOneQ(state, 0, scene.hinges[i].initial_angle);
    if (w->nodes.empty()) {
      // rigid scenes: error control copes with the stiff contact (docs/design/physics.md 6)
      auto integ = std::make_unique<SimTK::RungeKuttaMersonIntegrator>(w->system);
      integ->setAccuracy(p_.number("accuracy"));
      w->integrator = std::move(integ);
    } else {
      w->integrator = std::make_unique<SimTK::SemiExplicitEulerIntegrator>(w->system, cloth_step_);
    }
    w->integrator->setAllowInterpolation(false);  // land exactly on each physics step
    w->integrator->initialize(state);
    world_ = std::move(w);
    return Status::success();
  }

  Status build_cloth(const SceneDesc& scene, World* w) {
    const ClothPatch& c = scene.cloths[0];
    Params material(c.material, cloth::particle_material_specs());
    auto m = std::make_shared<ClothModel>();
    m->n = static_cast<int>(c.rest_positions.size() / 3);
    if (m->n != c.nx * c.ny) return Status::error("simbody: cloth has " + std::to_string(m->n) + " nodes, not nx*ny");
    m->node_mass = c.mass / m->n;
    m->radius = material.number("margin");
    m->friction = material.number("kdf") * 0.5;  // as the other backends: kdf times a rigid friction of 0.5
    m->k_contact = p_.number("cloth.contact_k");
    m->floor = scene.floor;
    const double k = p_.number("cloth.k"), k_bend = p_.number("cloth.k_bend"), damping = p_.number("cloth.damping");
    std::vector<double> node_k(m->n, m->k_contact);
    for (const cloth::Link& l : cloth::lattice(c.nx, c.ny)) {
      const double stiffness = l.bending ? k_bend : k;
      m->link_a.push_back(l.a);
      m->link_b.push_back(l.b);
      m->rest.push_back(geo::distance(cloth::node(c.rest_positions, l.a), cloth::node(c.rest_positions, l.b)));
      m->k.push_back(stiffness);
      m->c.push_back(damping);
      node_k[l.a] += stiffness;
      node_k[l.b] += stiffness;
    }
    // explicit stability: by Gershgorin the highest frequency is below sqrt(2 max_i sum_k / m); the
    // step takes a fraction of 2/omega, and divides the physics step evenly
    const double omega = std::sqrt(2 * *std::max_element(node_k.begin(), node_k.end()) / m->node_mass);
    const double limit = p_.number("cloth.step_safety") * 2 / omega;
    const int split = std::max(1, static_cast<int>(std::ceil(scene.dt / limit)));
    cloth_step_ = scene.dt / split;
    m->c_contact = 2 * 0.5 * std::sqrt(m->k_contact * m->node_mass);  // half of critical damping
    m->c_friction = 0.5 * m->node_mass / cloth_step_;                 // stiction as stiff as the step allows
    for (size_t i = 0; i < scene.boxes.size(); ++i) {
      const SimTK::Transform X_WB = transform_of(scene.boxes[i].pose);
      m->boxes.push_back({~X_WB, X_WB.R(), scene.boxes[i].half_extents});
    }
    m->q_index.assign(m->n, 0);
    m->u_index.assign(m->n, 0);
    paths_->holder.assign(m->n, -1);
    paths_->offset.assign(m->n, Vec3{0, 0, 0});
    const SimTK::MassProperties point(m->node_mass, SimTK::Vec3(0), SimTK::UnitInertia::sphere(m->radius));
    for (int i = 0; i < m->n; ++i) {
      SimTK::MobilizedBody::Translation node(w->matter.Ground(), SimTK::Transform(), SimTK::Body::Rigid(point),
                                             SimTK::Transform());
      SimTK::Motion::Custom held(node, new FollowGripper(paths_, -1, i));
      held.setDisabledByDefault(true);
      w->nodes.push_back(node);
      w->node_motions.push_back(held);
    }
    SimTK::Force::Custom(w->forces, new ClothForce(m));
    cloth_ = m;
    cloth_rest_ = cloth::bounds_of(c.rest_positions);
    return Status::success();
  }

  void step_to(double t) {
    SimTK::Integrator& integ = *world_->integrator;
    while (integ.getTime() < t - 1e-12) {
      const auto status = integ.stepTo(t);
      if (status == SimTK::Integrator::StartOfContinuousInterval) continue;
      if (integ.isSimulationOver())
        throw std::runtime_error(integ.getTerminationReasonString(integ.getTerminationReason()));
    }
  }

  std::vector<double> node_positions(const SimTK::State& s) const {
    return gather([&](const SimTK::MobilizedBody::Translation& n) { return n.getQ(s); });
  }
  std::vector<double> node_velocities(const SimTK::State& s) const {
    return gather([&](const SimTK::MobilizedBody::Translation& n) { return n.getU(s); });
  }
  template <class Field>
  std::vector<double> gather(Field field) const {
    std::vector<double> xyz;
    xyz.reserve(3 * world_->nodes.size());
    for (const auto& n : world_->nodes) {
      const SimTK::Vec3 p = field(n);
      xyz.insert(xyz.end(), {p[0], p[1], p[2]});
    }
    return xyz;
  }

  // The state to read poses from. An integration that failed (advance caught it and tripped the latch) can
  // leave the integrator's state with cache entries out of date, and SimTK throws on reading a body's
  // transform from it; the episode's last state is then realized afresh from its variables, in a copy.
  const SimTK::State& readable_state() const {
    const SimTK::State& s = world_->integrator->getState();
    if (!latch_.failed()) return s;
    failed_state_ = s;
    failed_state_.invalidateAll(SimTK::Stage::Instance);
    world_->system.realize(failed_state_, SimTK::Stage::Position);
    return failed_state_;
  }

  Pose box_pose(const SimTK::State& s, size_t i) const {
    if (!world_->boxes[i].isInSubsystem()) return scene_.boxes[i].pose;
    return pose_of(world_->boxes[i].getBodyTransform(s));
  }

  Status check_bodies() const {
    const SimTK::State& s = world_->integrator->getState();
    if (!world_->nodes.empty())
      if (Status st = cloth::check_blow_up(node_positions(s), node_velocities(s), grasps_.nodes(), cloth_rest_); !st)
        return st;
    for (const auto& f : world_->flaps) {
      const double q = f.getOneQ(s, 0), u = f.getOneU(s, 0);
      if (!std::isfinite(q) || !std::isfinite(u)) return Status::error("a flap is not finite");
      if (std::abs(u) > 100) return Status::error("a flap spins faster than 100 rad/s");
    }
    return Status::success();
  }

  Params p_;
  SceneDesc scene_;
  std::unique_ptr<World> world_;
  mutable SimTK::State failed_state_;  // readable_state's copy after a failed integration
  std::shared_ptr<GripperPaths> paths_;
  std::shared_ptr<ClothModel> cloth_;
  double cloth_step_ = 1.0 / 240;
  backend_kit::Grasps grasps_;
  cloth::Bounds cloth_rest_;
  backend_kit::FailureLatch latch_;
};

PluginDescriptor describe() {
  PluginDescriptor d;
  d.kind = PluginKind::backend;
  d.name = "simbody";
  d.version = "1.1.0";  // 1.1: a held node stays on the floor
  d.doc =
      "Simbody 3.7: pinned flaps with joint stops pushed by prescribed grippers through compliant contact; "
      "a cloth of point masses driven by one custom spring-and-contact force at a fixed explicit step";
  d.capabilities = {std::string(capability::rigid), std::string(capability::articulated),
                    std::string(capability::cloth)};
  d.params = backend_specs();
  d.libraries = {"simbody 3.7"};
  d.create_backend = [](const ParamMap& p) { return std::make_unique<SimbodyBackend>(p); };
  return d;
}

}  // namespace

EQUIVBENCH_PLUGIN(describe())
