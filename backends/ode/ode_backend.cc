// ODE 0.16.2 backend (docs/design/physics.md sections 5-7): hinged flaps as ODE hinges, kinematic sphere
// grippers, and a cloth built from ODE's own parts: one small sphere per node joined by soft
// distance joints (structural, shear and distance-2 bending links made spring-like through ERP and
// CFM). Bodies are validated before every collision pass, because ODE aborts the process on a NaN or
// huge body instead of failing.
#include <ode/ode.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <set>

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
      {"iterations", ParamType::integer, "20", "dWorldQuickStep iterations"},
      backend_kit::flap_speed_limit_spec(),
      {"cloth.k", ParamType::number, "2000", "stiffness of structural and shear links (N/m)"},
      {"cloth.k_bend", ParamType::number, "20", "stiffness of the distance-2 bending links (N/m)"},
      {"cloth.damping", ParamType::number, "0.05", "damping of every link (N s/m)"},
  };
  return s;
}

enum Kind : int { kStatic = 1, kFlap = 2, kGripper = 3, kNode = 4 };

struct GeomTag {
  Kind kind;
  int index;  // box, gripper or node index
};

void silent(int, const char*, va_list) {}

class OdeBackend final : public Backend {
 public:
  explicit OdeBackend(const ParamMap& params) {
    static std::once_flag init;
    std::call_once(init, [] {
      dInitODE2(0);
      dSetMessageHandler(silent);  // ODE's warnings go to stderr otherwise
    });
    Params p(params, backend_specs());
    iterations_ = static_cast<int>(p.integer("iterations"));
    flap_max_speed_ = p.number("flap_max_speed");
    k_ = p.number("cloth.k");
    k_bend_ = p.number("cloth.k_bend");
    damping_ = p.number("cloth.damping");
  }
  ~OdeBackend() override { destroy(); }

  Status build(const SceneDesc& scene) override {
    destroy();
    scene_ = scene;
    world_ = dWorldCreate();
    // determinism: the hash space orders pairs by memory address, sweep-and-prune by coordinates; and
    // QuickStep reorders constraints with ODE's global generator, reseeded for every episode
    space_ = dSweepAndPruneSpaceCreate(nullptr, dSAP_AXES_XYZ);
    dRandSetSeed(0);
    contacts_ = dJointGroupCreate(0);
    dWorldSetGravity(world_, scene.gravity[0], scene.gravity[1], scene.gravity[2]);
    dWorldSetERP(world_, 0.2);
    dWorldSetCFM(world_, 1e-6);
    dWorldSetQuickStepNumIterations(world_, iterations_);
    if (scene.floor) tag(dCreatePlane(space_, 0, 0, 1, 0), kStatic, -1);
    for (size_t i = 0; i < scene.boxes.size(); ++i) {
      const BoxBody& b = scene.boxes[i];
      dGeomID g = dCreateBox(space_, 2 * b.half_extents[0], 2 * b.half_extents[1], 2 * b.half_extents[2]);
      dBodyID body = nullptr;
      if (b.mass > 0) {
        body = dBodyCreate(world_);
        dMass m;
        dMassSetBoxTotal(&m, b.mass, 2 * b.half_extents[0], 2 * b.half_extents[1], 2 * b.half_extents[2]);
        dBodySetMass(body, &m);
        dGeomSetBody(g, body);
        dBodySetAutoDisableFlag(body, 0);
      }
      set_pose(g, b.pose);
      tag(g, b.mass > 0 ? kFlap : kStatic, static_cast<int>(i));
      box_geoms_.push_back(g);
      box_bodies_.push_back(body);
    }
    for (const auto& h : scene.hinges)
      if (Status s = add_hinge(h); !s) return s;
    if (scene.cloths.size() > 1) return Status::error("ode: one cloth per scene");
    if (!scene.cloths.empty()) build_cloth(scene.cloths[0]);
    for (size_t g = 0; g < scene.grippers.size(); ++g) {
      const GripperBody& gr = scene.grippers[g];
      dBodyID body = dBodyCreate(world_);
      dBodySetKinematic(body);
      dBodySetPosition(body, gr.position[0], gr.position[1], gr.position[2]);
      dGeomID geom = dCreateSphere(space_, gr.radius);
      dGeomSetBody(geom, body);
      tag(geom, kGripper, static_cast<int>(g));
      gripper_bodies_.push_back(body);
      gripper_pos_.push_back(gr.position);
    }
    grasps_.reset(scene.grippers.size(), backend_kit::held_node_floor(scene, cloth::particle_material_specs()));
    latch_.reset();
    return Status::success();
  }

  Status advance(const std::vector<std::array<double, 3>>& velocity, int substeps) override {
    if (!world_) return Status::error("ode: advance before build");
    if (Status s = latch_.guard("ode"); !s) return s;
    const double h = scene_.dt;
    for (int k = 0; k < substeps; ++k) {
      for (size_t g = 0; g < gripper_bodies_.size(); ++g) {
        const Vec3 target = backend_kit::gripper_after(gripper_pos_[g], velocity[g], h, scene_.grippers[g].min_height);
        drive(gripper_bodies_[g], target, h);
        gripper_pos_[g] = target;
        if (const int node = grasps_.held(static_cast<int>(g)); node >= 0)
          drive(nodes_[node], grasps_.pinned_target(static_cast<int>(g), target), h);  // pinned node
      }
      // ODE aborts on a NaN or huge body inside the collision pass: check first (docs/design/physics.md 5)
      if (Status s = latch_.trip(check_bodies()); !s) return s;
      dSpaceCollide(space_, this, &OdeBackend::near_callback);
      dWorldQuickStep(world_, h);
      dJointGroupEmpty(contacts_);
      if (Status s = latch_.trip(check_bodies()); !s) return s;
    }
    return Status::success();
  }

  Status attach(int gripper, int cloth, int node) override {
    if (Status s = grasps_.check_attach("ode", gripper, cloth, node, nodes_.size()); !s) return s;
    const dReal* p = dBodyGetPosition(nodes_[node]);
    grasps_.pin(gripper, node, geo::sub({p[0], p[1], p[2]}, gripper_pos_[gripper]));
    dBodySetKinematic(nodes_[node]);  // pinned: follows the gripper exactly
    return Status::success();
  }

  Status release(int gripper) override {
    const int node = grasps_.unpin(gripper);
    if (node < 0) return Status::success();
    dBodyID b = nodes_[node];
    dBodySetDynamic(b);
    dBodySetLinearVel(b, 0, 0, 0);
    dBodySetAngularVel(b, 0, 0, 0);
    return Status::success();
  }

  void read_state(WorldState* s) const override {
    *s = WorldState();
    if (!nodes_.empty()) s->cloth_nodes.push_back(node_positions());
    for (dGeomID g : box_geoms_) s->box_poses.push_back(pose_of(g));
    for (const auto& h : hinges_) s->joint_angles.push_back(joint_angle(h));
    backend_kit::report(gripper_pos_, grasps_, latch_, s);
  }

  Status set_joint_angles(const std::vector<double>& angles) override {
    if (Status s = backend_kit::check_joint_angles("ode", angles, hinges_.size()); !s) return s;
    for (size_t i = 0; i < hinges_.size(); ++i) place_at(hinges_[i], angles[i]);
    return Status::success();
  }

  void triangles(TriangleSoup* soup) const override {
    std::vector<Pose> boxes;
    for (dGeomID g : box_geoms_) boxes.push_back(pose_of(g));
    std::vector<std::vector<double>> cloths;
    if (!nodes_.empty()) cloths.push_back(node_positions());
    backend_kit::scene_triangles(scene_, boxes, cloths, gripper_pos_, soup);
  }

 private:
  std::vector<double> node_positions() const { return gather(dBodyGetPosition); }
  std::vector<double> node_velocities() const { return gather(dBodyGetLinearVel); }
  std::vector<double> gather(const dReal* (*field)(dBodyID)) const {
    std::vector<double> xyz;
    xyz.reserve(3 * nodes_.size());
    for (dBodyID b : nodes_) {
      const dReal* p = field(b);
      xyz.insert(xyz.end(), {p[0], p[1], p[2]});
    }
    return xyz;
  }

  struct HingeInfo {
    int body;
    Vec3 pivot, axis;
    Pose pose0;
  };

  void tag(dGeomID g, Kind kind, int index) {
    tags_.push_back(std::make_unique<GeomTag>(GeomTag{kind, index}));
    dGeomSetData(g, tags_.back().get());
  }

  static void set_pose(dGeomID g, const Pose& p) {
    dGeomSetPosition(g, p.position[0], p.position[1], p.position[2]);
    dQuaternion q = {p.rotation[0], p.rotation[1], p.rotation[2], p.rotation[3]};
    dGeomSetQuaternion(g, q);
  }

  static Pose pose_of(dGeomID g) {
    Pose p;
    const dReal* x = dGeomGetPosition(g);
    dQuaternion q;
    dGeomGetQuaternion(g, q);
    p.position = {x[0], x[1], x[2]};
    p.rotation = {q[0], q[1], q[2], q[3]};
    return p;
  }

  // Kinematic drive: the velocity that lands the body on `target` after one step.
  static void drive(dBodyID b, const Vec3& target, double h) {
    const dReal* p = dBodyGetPosition(b);
    dBodySetLinearVel(b, (target[0] - p[0]) / h, (target[1] - p[1]) / h, (target[2] - p[2]) / h);
  }

  Status add_hinge(const Hinge& h) {
    if (h.body < 0 || h.body >= static_cast<int>(box_bodies_.size()) || !box_bodies_[h.body])
      return Status::error("ode: hinge body " + std::to_string(h.body) + " is not a dynamic box");
    if (h.parent >= 0 && box_bodies_[h.parent]) return Status::error("ode: hinges to moving parents are not supported");
    HingeInfo info{h.body, h.pivot, geo::normalized(h.axis), scene_.boxes[h.body].pose};
    // ODE measures the hinge angle from the pose at attachment, and its stops act only inside
    // (-pi, pi): attach at the vertical pose q = pi/2, so that [0, pi] maps to [-pi/2, pi/2]
    place_at(info, geo::kPi / 2);
    dJointID j = dJointCreateHinge(world_, nullptr);
    dJointAttach(j, box_bodies_[h.body], nullptr);
    dBodySetMaxAngularSpeed(box_bodies_[h.body], flap_max_speed_);  // as Bullet's limit_flap_speeds()
    dJointSetHingeAnchor(j, h.pivot[0], h.pivot[1], h.pivot[2]);
    dJointSetHingeAxis(j, info.axis[0], info.axis[1], info.axis[2]);
    dJointSetHingeParam(j, dParamLoStop, h.lower - geo::kPi / 2);
    dJointSetHingeParam(j, dParamHiStop, h.upper - geo::kPi / 2);
    hinges_.push_back(info);
    place_at(info, h.initial_angle);
    return Status::success();
  }

  void place_at(const HingeInfo& h, double q) {
    const Pose p = geo::hinge_pose(h.pivot, h.axis, h.pose0, q);
    dBodyID b = box_bodies_[h.body];
    dBodySetPosition(b, p.position[0], p.position[1], p.position[2]);
    dQuaternion dq = {p.rotation[0], p.rotation[1], p.rotation[2], p.rotation[3]};
    dBodySetQuaternion(b, dq);
    dBodySetLinearVel(b, 0, 0, 0);
    dBodySetAngularVel(b, 0, 0, 0);
  }

  double joint_angle(const HingeInfo& h) const {
    const dReal* q = dBodyGetQuaternion(box_bodies_[h.body]);
    return geo::hinge_angle({q[0], q[1], q[2], q[3]}, h.pose0.rotation, h.axis);
  }

  void build_cloth(const ClothPatch& c) {
    Params m(c.material, cloth::particle_material_specs());
    const double radius = m.number("margin");
    cloth_friction_ = m.number("kdf") * 0.5;
    const int n = static_cast<int>(c.rest_positions.size() / 3);
    for (int i = 0; i < n; ++i) {
      dBodyID b = dBodyCreate(world_);
      dMass mass;
      dMassSetSphereTotal(&mass, c.mass / n, radius);
      dBodySetMass(b, &mass);
      dBodySetPosition(b, c.rest_positions[3 * i], c.rest_positions[3 * i + 1], c.rest_positions[3 * i + 2]);
      dBodySetMaxAngularSpeed(b, 0);  // nodes never roll
      dBodySetAutoDisableFlag(b, 0);
      dGeomID g = dCreateSphere(space_, radius);
      dGeomSetBody(g, b);
      tag(g, kNode, i);
      nodes_.push_back(b);
    }
    const double h = scene_.dt;
    for (const cloth::Link& l : cloth::lattice(c.nx, c.ny)) {
      const double k = l.bending ? k_bend_ : k_;
      dJointID j = dJointCreateDBall(world_, nullptr);
      dJointAttach(j, nodes_[l.a], nodes_[l.b]);
      dJointSetDBallAnchor1(j, c.rest_positions[3 * l.a], c.rest_positions[3 * l.a + 1], c.rest_positions[3 * l.a + 2]);
      dJointSetDBallAnchor2(j, c.rest_positions[3 * l.b], c.rest_positions[3 * l.b + 1], c.rest_positions[3 * l.b + 2]);
      // a spring of stiffness k and damping c through the constraint's softness (ODE manual)
      dJointSetDBallParam(j, dParamERP, h * k / (h * k + damping_));
      dJointSetDBallParam(j, dParamCFM, 1.0 / (h * k + damping_));
    }
    cloth_rest_ = cloth::bounds_of(c.rest_positions);
  }

  static void near_callback(void* data, dGeomID a, dGeomID b) { static_cast<OdeBackend*>(data)->collide(a, b); }

  void collide(dGeomID a, dGeomID b) {
    const auto* ta = static_cast<const GeomTag*>(dGeomGetData(a));
    const auto* tb = static_cast<const GeomTag*>(dGeomGetData(b));
    if (!ta || !tb) return;
    if (!collides(*ta, *tb)) return;
    dContact contact[8];
    const int n = dCollide(a, b, 8, &contact[0].geom, sizeof(dContact));
    const bool cloth = ta->kind == kNode || tb->kind == kNode;
    for (int i = 0; i < n; ++i) {
      contact[i].surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
      contact[i].surface.mu = cloth ? cloth_friction_ : 0.5;
      contact[i].surface.soft_erp = 0.5;
      contact[i].surface.soft_cfm = 1e-5;
      dJointID j = dJointCreateContact(world_, contacts_, &contact[i]);
      dJointAttach(j, dGeomGetBody(a), dGeomGetBody(b));
    }
  }

  // grippers push flaps only; nodes touch static geometry and flaps (no self-collision); flaps
  // skip their own no-collision list
  bool collides(const GeomTag& a, const GeomTag& b) const {
    const Kind x = std::min(a.kind, b.kind), y = std::max(a.kind, b.kind);
    if (x == kStatic && y == kStatic) return false;
    if (y == kGripper || x == kGripper) {
      const GeomTag& other = a.kind == kGripper ? b : a;
      if (other.kind != kFlap) return false;
      const GeomTag& grip = a.kind == kGripper ? a : b;
      return scene_.grippers[grip.index].pushes_rigid;
    }
    if (x == kNode && y == kNode) return false;
    if (a.kind != kNode && b.kind != kNode && a.index >= 0 && b.index >= 0) {
      const auto& na = scene_.boxes[a.index].no_collision_with;
      const auto& nb = scene_.boxes[b.index].no_collision_with;
      if (std::find(na.begin(), na.end(), b.index) != na.end() || std::find(nb.begin(), nb.end(), a.index) != nb.end())
        return false;
    }
    return true;
  }

  Status check_bodies() const {
    if (!nodes_.empty())
      if (Status s = cloth::check_blow_up(node_positions(), node_velocities(), grasps_.nodes(), cloth_rest_); !s)
        return s;
    for (const auto& h : hinges_) {
      dBodyID b = box_bodies_[h.body];
      const dReal* p = dBodyGetPosition(b);
      const dReal* w = dBodyGetAngularVel(b);
      if (Status s = backend_kit::check_flap({p[0], p[1], p[2]}, {w[0], w[1], w[2]}); !s) return s;
    }
    for (dBodyID b : gripper_bodies_) {
      const dReal* p = dBodyGetPosition(b);
      for (int d = 0; d < 3; ++d)
        if (!std::isfinite(p[d]) || std::abs(p[d]) > 1e3) return Status::error("a gripper is not finite");
    }
    return Status::success();
  }

  void destroy() {
    if (contacts_) dJointGroupDestroy(contacts_);
    if (space_) dSpaceDestroy(space_);  // destroys its geoms
    if (world_) dWorldDestroy(world_);  // destroys bodies and joints
    contacts_ = nullptr;
    space_ = nullptr;
    world_ = nullptr;
    tags_.clear();
    box_geoms_.clear();
    box_bodies_.clear();
    nodes_.clear();
    gripper_bodies_.clear();
    gripper_pos_.clear();
    hinges_.clear();
  }

  int iterations_ = 20;
  double flap_max_speed_ = 40;
  double k_ = 2000, k_bend_ = 20, damping_ = 0.05, cloth_friction_ = 0.4;
  SceneDesc scene_;
  dWorldID world_ = nullptr;
  dSpaceID space_ = nullptr;
  dJointGroupID contacts_ = nullptr;
  std::vector<std::unique_ptr<GeomTag>> tags_;
  std::vector<dGeomID> box_geoms_;
  std::vector<dBodyID> box_bodies_, nodes_, gripper_bodies_;
  std::vector<HingeInfo> hinges_;
  std::vector<Vec3> gripper_pos_;
  backend_kit::Grasps grasps_;
  cloth::Bounds cloth_rest_;
  backend_kit::FailureLatch latch_;
};

PluginDescriptor describe() {
  PluginDescriptor d;
  d.kind = PluginKind::backend;
  d.name = "ode";
  // 1.1: flap speed limit; 1.2: a held node stays on the floor; 1.3: hinge angles of either quaternion sign
  d.version = "1.3.0";
  d.doc = "ODE 0.16.2: hinged flaps, kinematic sphere grippers, a cloth of spheres joined by soft distance joints";
  d.capabilities = {std::string(capability::rigid), std::string(capability::articulated),
                    std::string(capability::cloth)};
  d.params = backend_specs();
  d.libraries = {"ode 0.16.2"};
  d.create_backend = [](const ParamMap& p) { return std::make_unique<OdeBackend>(p); };
  return d;
}

}  // namespace

EQUIVBENCH_PLUGIN(describe())
