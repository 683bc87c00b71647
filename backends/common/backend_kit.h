// What every backend does the same way, whatever engine is underneath: the kinematic grippers' motion
// rule, the grasp bookkeeping (which cloth node each gripper pins, at what offset), the latch that keeps
// a world that blew up from being stepped again, the parts of WorldState that come from these, the
// flap rules, and the scene's renderable triangles. An engine keeps only what is its own: building
// bodies, stepping them, reading them back.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "equivbench/geometry.h"
#include "equivbench/interfaces.h"

namespace equivbench::backend_kit {

// A gripper commanded at velocity v from p for time dt, its centre kept at or above min_height
// (docs/design/physics.md: grippers are kinematic spheres that never enter the floor). Bullet and ODE
// apply it per physics step, Simbody in closed form over a control step: the same rule either way.
geo::Vec3 gripper_after(const geo::Vec3& p, const std::array<double, 3>& v, double dt, double min_height);

// Where a node held at `offset` from a gripper at `gripper_position` is: there, but never lower than
// `node_floor`. A gripper that grasped a node below its centre and is lowered to its own height clamp
// would otherwise press the node into the floor, where the floor's contact and the pin fight until the
// cloth blows up (docs/design/physics.md 4); a real gripper cannot push cloth through the table.
geo::Vec3 held_node_position(const geo::Vec3& gripper_position, const geo::Vec3& offset, double node_floor);

// The lowest a held node of the scene's cloth 0 may go: the height at which the floor holds a free node
// (its material's `margin`, read with the engine's own material keys), or no limit without a floor or cloth.
double held_node_floor(const SceneDesc& scene, const std::vector<ParamSpec>& cloth_material_specs);

// Which cloth node each gripper pins (cloth 0; -1 = none) and the node's offset from the gripper.
class Grasps {
 public:
  // `node_floor`: see held_node_floor.
  void reset(size_t grippers, double node_floor);
  // The reason `attach(gripper, cloth, node)` cannot be done, or success.
  Status check_attach(const std::string& engine, int gripper, int cloth, int node, size_t cloth_nodes) const;
  void pin(int gripper, int node, const geo::Vec3& offset);
  int unpin(int gripper);  // the node it held, or -1 (and nothing changes)
  int held(int gripper) const { return held_[gripper]; }
  // Where the node pinned by `gripper` must be when the gripper is at `gripper_position`.
  geo::Vec3 pinned_target(int gripper, const geo::Vec3& gripper_position) const;
  const std::vector<int32_t>& nodes() const { return held_; }

 private:
  std::vector<int32_t> held_;
  std::vector<geo::Vec3> offset_;
  double node_floor_ = 0;
};

// A world that blew up is never stepped again; its reason is reported in every later state.
class FailureLatch {
 public:
  void reset() { failed_ = false, why_.clear(); }
  // An error when the world has blown up: "<engine>: this world blew up earlier (...) and is never stepped again".
  Status guard(const std::string& engine) const;
  // Records the failure and hands it on.
  Status trip(const Status& s);
  bool failed() const { return failed_; }
  const std::string& why() const { return why_; }

 private:
  bool failed_ = false;
  std::string why_;
};

// The tail of read_state every engine shares: gripper positions, held nodes and the failure.
void report(const std::vector<geo::Vec3>& gripper_positions, const Grasps& grasps, const FailureLatch& latch,
            WorldState* s);

// The argument check of set_joint_angles: one angle per hinge.
Status check_joint_angles(const std::string& engine, const std::vector<double>& angles, size_t hinges);

// The flap speed limit every engine with hinge contact enforces after each physics step
// (docs/design/physics.md 6): its configuration key, and the limited angular velocity.
ParamSpec flap_speed_limit_spec();
geo::Vec3 limit_speed(const geo::Vec3& angular_velocity, double max_speed);
// A flap whose position or angular velocity is not finite has blown up.
Status check_flap(const geo::Vec3& position, const geo::Vec3& angular_velocity);

// The scene as the shared camera sees it: every box at its pose, every cloth (node positions per
// cloth) with its triangles, every gripper as a sphere.
void scene_triangles(const SceneDesc& scene, const std::vector<Pose>& box_poses,
                     const std::vector<std::vector<double>>& cloth_nodes,
                     const std::vector<geo::Vec3>& gripper_positions, TriangleSoup* soup);

}  // namespace equivbench::backend_kit
