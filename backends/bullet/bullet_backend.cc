// Bullet 3.24 backend (docs/design/physics.md sections 2-6): the classic soft-rigid world, cloth as a classic
// soft body with the settings that work in 3.24, kinematic sphere grippers, hinged flaps, grasp by
// pinning a node, blow-up detection after every physics step.
#include <BulletSoftBody/btSoftBodyHelpers.h>
#include <BulletSoftBody/btSoftBodyRigidBodyCollisionConfiguration.h>
#include <BulletSoftBody/btSoftRigidDynamicsWorld.h>
#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

#include "backend_kit.h"
#include "equivbench/cloth.h"
#include "equivbench/geometry.h"
#include "equivbench/interfaces.h"
#include "equivbench/params.h"

namespace {

using namespace equivbench;
using geo::Vec3;

// collision groups: grippers touch only dynamic rigid bodies, never cloth or static geometry
enum Group : int { kStatic = 1, kDynamic = 2, kGripper = 4, kSoft = 8 };

const std::vector<ParamSpec>& backend_specs() {
  static const std::vector<ParamSpec> s = {
      {"solver_iterations", ParamType::integer, "10", "rigid constraint solver iterations"},
      backend_kit::flap_speed_limit_spec(),
  };
  return s;
}

// Cloth material keys (ClothPatch::material), docs/design/physics.md section 2.
const std::vector<ParamSpec>& cloth_specs() {
  static const std::vector<ParamSpec> s = {
      {"margin", ParamType::number, "0.005", "collision margin (m)"},
      {"sdf_voxel", ParamType::number, "0.01", "sparse-SDF voxel size (m)"},
      {"k_lst", ParamType::number, "0.9", "linear stiffness of the structural links"},
      {"k_ast", ParamType::number, "0", "area stiffness"},
      {"bending_k_lst", ParamType::number, "0.3", "stiffness of the distance-2 bending links"},
      {"piterations", ParamType::integer, "10", "position solver iterations"},
      {"kdp", ParamType::number, "0.02", "damping"},
      {"kdf", ParamType::number, "0.8", "dynamic friction (times the rigid body's)"},
      {"kchr", ParamType::number, "1", "rigid contact hardness"},
      {"kkhr", ParamType::number, "1", "kinetic (static and kinematic) contact hardness"},
      {"kahr", ParamType::number, "1", "anchor hardness"},
      {"self_collision", ParamType::boolean, "false",
       "node-repulsion self-collision pass (docs/design/physics.md 3, workaround B)"},
  };
  return s;
}

btVector3 bt(const Vec3& v) {
  return btVector3(static_cast<btScalar>(v[0]), static_cast<btScalar>(v[1]), static_cast<btScalar>(v[2]));
}
Vec3 vec(const btVector3& v) { return {v.x(), v.y(), v.z()}; }
btQuaternion bt(const geo::Quat& q) {
  return btQuaternion(static_cast<btScalar>(q[1]), static_cast<btScalar>(q[2]), static_cast<btScalar>(q[3]),
                      static_cast<btScalar>(q[0]));
}
geo::Quat quat(const btQuaternion& q) { return {q.w(), q.x(), q.y(), q.z()}; }
btTransform bt(const Pose& p) { return btTransform(bt(p.rotation), bt(p.position)); }

struct HingeInfo {
  int body = -1;
  Vec3 pivot, axis;
  Pose pose0;  // the body's pose at q = 0
};

class BulletBackend final : public Backend {
 public:
  explicit BulletBackend(const ParamMap& params) {
    const Params p(params, backend_specs());
    solver_iterations_ = static_cast<int>(p.integer("solver_iterations"));
    flap_max_speed_ = p.number("flap_max_speed");
  }
  ~BulletBackend() override { destroy(); }

  Status build(const SceneDesc& scene) override {
    destroy();
    scene_ = scene;
    config_ = std::make_unique<btSoftBodyRigidBodyCollisionConfiguration>();
    dispatcher_ = std::make_unique<btCollisionDispatcher>(config_.get());
    broadphase_ = std::make_unique<btDbvtBroadphase>();
    solver_ = std::make_unique<btSequentialImpulseConstraintSolver>();
    world_ =
        std::make_unique<btSoftRigidDynamicsWorld>(dispatcher_.get(), broadphase_.get(), solver_.get(), config_.get());
    world_->setGravity(bt(scene.gravity));
    world_->getSolverInfo().m_numIterations = solver_iterations_;
    btSoftBodyWorldInfo& info = world_->getWorldInfo();
    info.m_gravity = bt(scene.gravity);
    info.air_density = 1.2f;
    info.water_density = 0;
    info.water_offset = 0;
    info.water_normal = btVector3(0, 0, 0);
    info.m_broadphase = broadphase_.get();
    info.m_dispatcher = dispatcher_.get();
    info.m_sparsesdf.Initialize();

    if (scene.floor) {
      // a 40 m x 40 m static slab whose top face is z = 0
      add_rigid(std::make_unique<btBoxShape>(btVector3(20, 20, 0.5)),
                btTransform(btQuaternion::getIdentity(), btVector3(0, 0, -0.5)), 0, 0.5, 0, kStatic, kDynamic | kSoft);
      floor_ = bodies_.back();
    }
    for (const auto& b : scene.boxes) {
      const bool dynamic = b.mass > 0;
      auto shape = std::make_unique<btBoxShape>(bt(b.half_extents));
      // Bullet's default 4 cm margin would round a 5 mm flap into an 8 cm slab: keep it a fraction
      // of the thinnest side
      const double thinnest = std::min({b.half_extents[0], b.half_extents[1], b.half_extents[2]});
      shape->setMargin(static_cast<btScalar>(std::min(0.04, 0.2 * thinnest)));
      btRigidBody* body =
          add_rigid(std::move(shape), bt(b.pose), b.mass, b.friction, b.restitution, dynamic ? kDynamic : kStatic,
                    dynamic ? (kStatic | kDynamic | kGripper | kSoft) : (kDynamic | kSoft));
      if (dynamic && (b.inertia[0] > 0 || b.inertia[1] > 0 || b.inertia[2] > 0)) {
        body->setMassProps(static_cast<btScalar>(b.mass), bt(b.inertia));
        body->updateInertiaTensor();
      }
      box_bodies_.push_back(body);
    }
    for (size_t i = 0; i < scene.boxes.size(); ++i)
      for (int other : scene.boxes[i].no_collision_with) {
        if (other < 0 || other >= static_cast<int>(box_bodies_.size()))
          return Status::error("no_collision_with names box " + std::to_string(other));
        box_bodies_[i]->setIgnoreCollisionCheck(box_bodies_[other], true);
        box_bodies_[other]->setIgnoreCollisionCheck(box_bodies_[i], true);
      }
    if (Status s = build_hinges(); !s) return s;
    for (const auto& c : scene.cloths)
      if (Status s = build_cloth(c); !s) return s;
    for (const auto& g : scene.grippers) {
      btRigidBody* body = add_rigid(std::make_unique<btSphereShape>(static_cast<btScalar>(g.radius)),
                                    btTransform(btQuaternion::getIdentity(), bt(g.position)), 0, 0.5, 0, kGripper,
                                    g.pushes_rigid ? kDynamic : 0);
      body->setCollisionFlags(body->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
      body->setActivationState(DISABLE_DEACTIVATION);
      gripper_bodies_.push_back(body);
      gripper_pos_.push_back(g.position);
    }
    grasps_.reset(scene.grippers.size(), backend_kit::held_node_floor(scene, cloth_specs()));
    cloth_rest_.clear();
    for (const ClothPatch& c : scene.cloths) cloth_rest_.push_back(cloth::bounds_of(c.rest_positions));
    latch_.reset();
    return Status::success();
  }

  Status advance(const std::vector<std::array<double, 3>>& velocity, int substeps) override {
    if (!world_) return Status::error("bullet: advance before build");
    if (Status s = latch_.guard("bullet"); !s) return s;
    const double h = scene_.dt;
    for (int k = 0; k < substeps; ++k) {
      for (size_t g = 0; g < gripper_bodies_.size(); ++g) {
        Vec3& p = gripper_pos_[g];
        p = backend_kit::gripper_after(p, velocity[g], h, scene_.grippers[g].min_height);
        btTransform t(btQuaternion::getIdentity(), bt(p));
        gripper_bodies_[g]->getMotionState()->setWorldTransform(t);
        gripper_bodies_[g]->setWorldTransform(t);
        // a pinned node follows its gripper exactly: velocity that lands it on the target
        if (const int node = grasps_.held(static_cast<int>(g)); node >= 0) {
          btSoftBody::Node& n = cloths_[0]->m_nodes[node];
          n.m_v = (bt(grasps_.pinned_target(static_cast<int>(g), p)) - n.m_x) / static_cast<btScalar>(h);
        }
      }
      world_->stepSimulation(static_cast<btScalar>(h), 0, static_cast<btScalar>(h));
      if (self_collision_) repel_nodes();
      limit_flap_speeds();
      if (Status s = latch_.trip(check_blow_up()); !s) return s;
    }
    return Status::success();
  }

  Status attach(int gripper, int cloth, int node) override {
    const size_t nodes = cloths_.empty() ? 0 : static_cast<size_t>(cloths_[0]->m_nodes.size());
    if (Status s = grasps_.check_attach("bullet", gripper, cloth, node, nodes); !s) return s;
    btSoftBody* c = cloths_[0];
    grasps_.pin(gripper, node, geo::sub(vec(c->m_nodes[node].m_x), gripper_pos_[gripper]));
    c->setMass(node, 0);  // pinned: the solver never moves it
    return Status::success();
  }

  Status release(int gripper) override {
    const int node = grasps_.unpin(gripper);
    if (node < 0) return Status::success();
    btSoftBody* c = cloths_[0];
    c->setMass(node, static_cast<btScalar>(scene_.cloths[0].mass / c->m_nodes.size()));
    c->m_nodes[node].m_v = btVector3(0, 0, 0);
    return Status::success();
  }

  void read_state(WorldState* s) const override {
    *s = WorldState();
    for (const btSoftBody* c : cloths_) s->cloth_nodes.push_back(node_positions(*c));
    s->box_poses = box_poses();
    for (const auto& h : hinges_) s->joint_angles.push_back(joint_angle(h));
    backend_kit::report(gripper_pos_, grasps_, latch_, s);
  }

  Status set_joint_angles(const std::vector<double>& angles) override {
    if (Status s = backend_kit::check_joint_angles("bullet", angles, hinges_.size()); !s) return s;
    for (size_t i = 0; i < hinges_.size(); ++i) place_at(hinges_[i], angles[i]);
    return Status::success();
  }

  void triangles(TriangleSoup* soup) const override {
    std::vector<std::vector<double>> cloths;
    for (const btSoftBody* c : cloths_) cloths.push_back(node_positions(*c));
    backend_kit::scene_triangles(scene_, box_poses(), cloths, gripper_pos_, soup);
  }

 private:
  std::vector<Pose> box_poses() const {
    std::vector<Pose> poses;
    for (const btRigidBody* b : box_bodies_) {
      const btTransform& t = b->getWorldTransform();
      poses.push_back({vec(t.getOrigin()), quat(t.getRotation())});
    }
    return poses;
  }

  static std::vector<double> node_positions(const btSoftBody& c) { return gather(c, &btSoftBody::Node::m_x); }
  static std::vector<double> node_velocities(const btSoftBody& c) { return gather(c, &btSoftBody::Node::m_v); }
  static std::vector<double> gather(const btSoftBody& c, btVector3 btSoftBody::Node::*field) {
    std::vector<double> xyz;
    xyz.reserve(3 * c.m_nodes.size());
    for (int i = 0; i < c.m_nodes.size(); ++i) {
      const btVector3& x = c.m_nodes[i].*field;
      xyz.insert(xyz.end(), {x.x(), x.y(), x.z()});
    }
    return xyz;
  }

  btRigidBody* add_rigid(std::unique_ptr<btCollisionShape> shape, const btTransform& t, double mass, double friction,
                         double restitution, int group, int mask) {
    btVector3 inertia(0, 0, 0);
    if (mass > 0) shape->calculateLocalInertia(static_cast<btScalar>(mass), inertia);  // uniform box: a plate's inertia
    auto motion = std::make_unique<btDefaultMotionState>(t);
    btRigidBody::btRigidBodyConstructionInfo ci(static_cast<btScalar>(mass), motion.get(), shape.get(), inertia);
    ci.m_friction = static_cast<btScalar>(friction);
    ci.m_restitution = static_cast<btScalar>(restitution);
    auto body = std::make_unique<btRigidBody>(ci);
    if (mass > 0) body->setActivationState(DISABLE_DEACTIVATION);
    world_->addRigidBody(body.get(), group, mask);
    btRigidBody* raw = body.get();
    shapes_.push_back(std::move(shape));
    motions_.push_back(std::move(motion));
    rigid_.push_back(std::move(body));
    bodies_.push_back(raw);
    return raw;
  }

  Status build_hinges() {
    for (const auto& h : scene_.hinges) {
      if (h.body < 0 || h.body >= static_cast<int>(box_bodies_.size()) || scene_.boxes[h.body].mass <= 0)
        return Status::error("bullet: hinge body " + std::to_string(h.body) + " is not a dynamic box");
      HingeInfo info{h.body, h.pivot, geo::normalized(h.axis), scene_.boxes[h.body].pose};
      btRigidBody* flap = box_bodies_[h.body];
      // hinge frames: z along the axis; frame B is frame A turned by +pi/2, so that Bullet's angle is
      // q - pi/2 and the limits [0, pi] sit away from its wrap point at +-pi
      const Vec3 z = info.axis;
      const Vec3 x = geo::normalized(std::abs(z[2]) < 0.9 ? geo::cross({0, 0, 1}, z) : geo::cross({1, 0, 0}, z));
      const Vec3 y = geo::cross(z, x);
      btMatrix3x3 basis_a(x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]);
      btMatrix3x3 basis_b(y[0], -x[0], z[0], y[1], -x[1], z[1], y[2], -x[2], z[2]);
      const btTransform world_a(basis_a, bt(h.pivot)), world_b(basis_b, bt(h.pivot));
      const btTransform flap0 = bt(info.pose0);
      btTransform parent_t = btTransform::getIdentity();
      btRigidBody* parent = nullptr;
      if (h.parent >= 0) {
        parent = box_bodies_.at(h.parent);
        parent_t = parent->getWorldTransform();
      }
      std::unique_ptr<btHingeConstraint> c;
      if (parent)
        c = std::make_unique<btHingeConstraint>(*flap, *parent, flap0.inverse() * world_a,
                                                parent_t.inverse() * world_b);
      else
        c = std::make_unique<btHingeConstraint>(*flap, flap0.inverse() * world_a);
      if (!parent) {
        // the single-body constructor puts frame B at frame A in the world: turn it as above
        c->getBFrame() = world_b;
      }
      const double half_pi = geo::kPi / 2;
      c->setLimit(static_cast<btScalar>(h.lower - half_pi), static_cast<btScalar>(h.upper - half_pi), 0.9f, 0.3f, 1.0f);
      world_->addConstraint(c.get(), false);  // keep flap-parent collision on (docs/design/physics.md 6)
      hinges_.push_back(info);
      constraints_.push_back(std::move(c));
      place_at(info, h.initial_angle);
    }
    return Status::success();
  }

  void place_at(const HingeInfo& h, double q) {
    btRigidBody* b = box_bodies_[h.body];
    const btTransform t = bt(geo::hinge_pose(h.pivot, h.axis, h.pose0, q));
    b->setWorldTransform(t);
    b->getMotionState()->setWorldTransform(t);
    b->setLinearVelocity(btVector3(0, 0, 0));
    b->setAngularVelocity(btVector3(0, 0, 0));
    b->activate(true);
  }

  double joint_angle(const HingeInfo& h) const {
    return geo::hinge_angle(quat(box_bodies_[h.body]->getWorldTransform().getRotation()), h.pose0.rotation, h.axis);
  }

  Status build_cloth(const ClothPatch& patch) {
    Params m(patch.material, cloth_specs());
    const int n = static_cast<int>(patch.rest_positions.size() / 3);
    std::vector<btVector3> x(n);
    std::vector<btScalar> masses(n, static_cast<btScalar>(patch.mass / n));
    for (int i = 0; i < n; ++i)
      x[i] = btVector3(static_cast<btScalar>(patch.rest_positions[3 * i]),
                       static_cast<btScalar>(patch.rest_positions[3 * i + 1]),
                       static_cast<btScalar>(patch.rest_positions[3 * i + 2]));
    auto body = std::make_unique<btSoftBody>(&world_->getWorldInfo(), n, x.data(), masses.data());
    for (size_t t = 0; t + 2 < patch.triangles.size(); t += 3)
      body->appendFace(patch.triangles[t], patch.triangles[t + 1], patch.triangles[t + 2]);
    const auto edges = geo::triangle_edges(patch.triangles);
    for (const auto& e : edges) body->appendLink(e.first, e.second);
    btSoftBody::Material* mat = body->m_materials[0];
    mat->m_kLST = static_cast<btScalar>(m.number("k_lst"));
    mat->m_kAST = static_cast<btScalar>(m.number("k_ast"));
    btSoftBody::Material* bending = body->appendMaterial();
    bending->m_kLST = static_cast<btScalar>(m.number("bending_k_lst"));
    body->generateBendingConstraints(2, bending);
    body->m_cfg.piterations = static_cast<int>(m.integer("piterations"));
    body->m_cfg.viterations = 0;
    body->m_cfg.diterations = 0;
    body->m_cfg.kDP = static_cast<btScalar>(m.number("kdp"));
    body->m_cfg.kDF = static_cast<btScalar>(m.number("kdf"));
    body->m_cfg.kCHR = static_cast<btScalar>(m.number("kchr"));
    body->m_cfg.kKHR = static_cast<btScalar>(m.number("kkhr"));
    body->m_cfg.kAHR = static_cast<btScalar>(m.number("kahr"));
    body->m_cfg.collisions = btSoftBody::fCollision::SDF_RS;
    body->getCollisionShape()->setMargin(static_cast<btScalar>(m.number("margin")));
    world_->getWorldInfo().m_sparsesdf.setDefaultVoxelsz(static_cast<btScalar>(m.number("sdf_voxel")));
    world_->getWorldInfo().m_sparsesdf.Reset();
    body->randomizeConstraints();
    self_collision_ = m.boolean("self_collision");
    if (self_collision_) {
      rest_ = patch.rest_positions;
      spacing_ = 1e9;
      for (const auto& e : edges)
        spacing_ =
            std::min(spacing_, geo::distance({rest_[3 * e.first], rest_[3 * e.first + 1], rest_[3 * e.first + 2]},
                                             {rest_[3 * e.second], rest_[3 * e.second + 1], rest_[3 * e.second + 2]}));
    }
    world_->addSoftBody(body.get(), kSoft, kStatic | kDynamic);
    cloths_.push_back(body.get());
    soft_.push_back(std::move(body));
    return Status::success();
  }

  // Self-collision workaround B (docs/design/physics.md 3): push apart node pairs closer than the spacing whose
  // rest distance exceeds 1.5 spacings, cancelling their approaching velocity. Pairs by spatial hash.
  void repel_nodes() {
    btSoftBody* c = cloths_[0];
    const double d = spacing_;
    std::map<std::array<int64_t, 3>, std::vector<int>> cells;
    const int n = c->m_nodes.size();
    auto cell_of = [d](const btVector3& x) {
      return std::array<int64_t, 3>{static_cast<int64_t>(std::floor(x.x() / d)),
                                    static_cast<int64_t>(std::floor(x.y() / d)),
                                    static_cast<int64_t>(std::floor(x.z() / d))};
    };
    for (int i = 0; i < n; ++i) cells[cell_of(c->m_nodes[i].m_x)].push_back(i);
    for (int i = 0; i < n; ++i) {
      btSoftBody::Node& a = c->m_nodes[i];
      const auto ci = cell_of(a.m_x);
      for (int64_t dx = -1; dx <= 1; ++dx)
        for (int64_t dy = -1; dy <= 1; ++dy)
          for (int64_t dz = -1; dz <= 1; ++dz) {
            auto it = cells.find({ci[0] + dx, ci[1] + dy, ci[2] + dz});
            if (it == cells.end()) continue;
            for (int j : it->second) {
              if (j <= i) continue;
              btSoftBody::Node& b = c->m_nodes[j];
              btVector3 delta = b.m_x - a.m_x;
              const double dist = delta.length();
              if (dist >= d || dist < 1e-9) continue;
              const double rest = geo::distance({rest_[3 * i], rest_[3 * i + 1], rest_[3 * i + 2]},
                                                {rest_[3 * j], rest_[3 * j + 1], rest_[3 * j + 2]});
              if (rest <= 1.5 * d) continue;
              const btVector3 normal = delta / static_cast<btScalar>(dist);
              const btScalar push = static_cast<btScalar>(0.5 * (d - dist));
              const btScalar wa = a.m_im > 0 ? 1 : 0, wb = b.m_im > 0 ? 1 : 0;
              if (wa + wb == 0) continue;
              a.m_x -= normal * push * (2 * wa / (wa + wb));
              b.m_x += normal * push * (2 * wb / (wa + wb));
              const btScalar approach = (b.m_v - a.m_v).dot(normal);
              if (approach < 0) {
                a.m_v += normal * approach * (wa / (wa + wb));
                b.m_v -= normal * approach * (wb / (wa + wb));
              }
            }
          }
    }
  }

  // The expert's flaps peak at 27 rad/s (unit scale, falling shut onto the wall); a policy's gripper
  // that wedges a flap against a wall makes the solver spin it at 100-240 rad/s within one step.
  void limit_flap_speeds() {
    for (const auto& h : hinges_) {
      btRigidBody* b = box_bodies_[h.body];
      b->setAngularVelocity(bt(backend_kit::limit_speed(vec(b->getAngularVelocity()), flap_max_speed_)));
    }
  }

  Status check_blow_up() const {
    for (size_t c = 0; c < cloths_.size(); ++c) {
      const std::vector<int32_t> held = c == 0 ? grasps_.nodes() : std::vector<int32_t>{};  // grasps hold cloth 0
      if (Status s =
              cloth::check_blow_up(node_positions(*cloths_[c]), node_velocities(*cloths_[c]), held, cloth_rest_[c]);
          !s)
        return s;
    }
    for (const auto& h : hinges_) {
      const btRigidBody* b = box_bodies_[h.body];
      if (Status s = backend_kit::check_flap(vec(b->getWorldTransform().getOrigin()), vec(b->getAngularVelocity())); !s)
        return s;
    }
    return Status::success();
  }

  void destroy() {
    if (world_) {
      for (auto& c : constraints_) world_->removeConstraint(c.get());
      for (btSoftBody* s : cloths_) world_->removeSoftBody(s);
      for (auto& b : rigid_) world_->removeRigidBody(b.get());
    }
    constraints_.clear();
    soft_.clear();
    cloths_.clear();
    rigid_.clear();
    motions_.clear();
    shapes_.clear();
    bodies_.clear();
    box_bodies_.clear();
    gripper_bodies_.clear();
    gripper_pos_.clear();
    hinges_.clear();
    world_.reset();
    solver_.reset();
    broadphase_.reset();
    dispatcher_.reset();
    config_.reset();
  }

  int solver_iterations_ = 10;
  double flap_max_speed_ = 40;
  SceneDesc scene_;
  std::unique_ptr<btSoftBodyRigidBodyCollisionConfiguration> config_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btBroadphaseInterface> broadphase_;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver_;
  std::unique_ptr<btSoftRigidDynamicsWorld> world_;
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::vector<std::unique_ptr<btDefaultMotionState>> motions_;
  std::vector<std::unique_ptr<btRigidBody>> rigid_;
  std::vector<std::unique_ptr<btSoftBody>> soft_;
  std::vector<std::unique_ptr<btHingeConstraint>> constraints_;
  std::vector<btRigidBody*> bodies_, box_bodies_, gripper_bodies_;
  btRigidBody* floor_ = nullptr;
  std::vector<btSoftBody*> cloths_;
  std::vector<HingeInfo> hinges_;
  std::vector<Vec3> gripper_pos_;
  backend_kit::Grasps grasps_;
  std::vector<cloth::Bounds> cloth_rest_;  // per cloth, for the blow-up rule
  backend_kit::FailureLatch latch_;
  bool self_collision_ = false;
  std::vector<double> rest_;
  double spacing_ = 0;
};

PluginDescriptor describe() {
  PluginDescriptor d;
  d.kind = PluginKind::backend;
  d.name = "bullet";
  // 1.1: flap speed limit; 1.2: a held node stays on the floor; 1.3: hinge angles of either quaternion sign
  d.version = "1.3.0";
  d.doc = "Bullet 3.24: classic soft-rigid world, soft-body cloth, kinematic sphere grippers, hinged flaps";
  d.capabilities = {std::string(capability::rigid), std::string(capability::articulated),
                    std::string(capability::cloth)};
  d.params = backend_specs();
  d.libraries = {"bullet " + std::to_string(BT_BULLET_VERSION / 100) + "." + std::to_string(BT_BULLET_VERSION % 100)};
  d.create_backend = [](const ParamMap& p) { return std::make_unique<BulletBackend>(p); };
  return d;
}

}  // namespace

EQUIVBENCH_PLUGIN(describe())
