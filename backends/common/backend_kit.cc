#include "backend_kit.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "equivbench/params.h"

namespace equivbench::backend_kit {

geo::Vec3 gripper_after(const geo::Vec3& p, const std::array<double, 3>& v, double dt, double min_height) {
  geo::Vec3 q{p[0] + dt * v[0], p[1] + dt * v[1], p[2] + dt * v[2]};
  q[2] = std::max(q[2], min_height);
  return q;
}

geo::Vec3 held_node_position(const geo::Vec3& gripper_position, const geo::Vec3& offset, double node_floor) {
  geo::Vec3 p = geo::add(gripper_position, offset);
  p[2] = std::max(p[2], node_floor);
  return p;
}

double held_node_floor(const SceneDesc& scene, const std::vector<ParamSpec>& cloth_material_specs) {
  if (!scene.floor || scene.cloths.empty()) return -std::numeric_limits<double>::infinity();
  return Params(scene.cloths[0].material, cloth_material_specs).number("margin");
}

void Grasps::reset(size_t grippers, double node_floor) {
  held_.assign(grippers, -1);
  offset_.assign(grippers, geo::Vec3{0, 0, 0});
  node_floor_ = node_floor;
}

Status Grasps::check_attach(const std::string& engine, int gripper, int cloth, int node, size_t cloth_nodes) const {
  if (gripper < 0 || gripper >= static_cast<int>(held_.size()))
    return Status::error(engine + ": no gripper " + std::to_string(gripper));
  if (cloth != 0 || cloth_nodes == 0) return Status::error(engine + ": no cloth " + std::to_string(cloth));
  if (node < 0 || node >= static_cast<int>(cloth_nodes))
    return Status::error(engine + ": no cloth node " + std::to_string(node));
  return Status::success();
}

void Grasps::pin(int gripper, int node, const geo::Vec3& offset) {
  held_[gripper] = node;
  offset_[gripper] = offset;
}

int Grasps::unpin(int gripper) {
  if (gripper < 0 || gripper >= static_cast<int>(held_.size())) return -1;
  const int node = held_[gripper];
  held_[gripper] = -1;
  return node;
}

geo::Vec3 Grasps::pinned_target(int gripper, const geo::Vec3& gripper_position) const {
  return held_node_position(gripper_position, offset_[gripper], node_floor_);
}

Status FailureLatch::guard(const std::string& engine) const {
  if (!failed_) return Status::success();
  return Status::error(engine + ": this world blew up earlier (" + why_ + ") and is never stepped again");
}

Status FailureLatch::trip(const Status& s) {
  if (!s) {
    failed_ = true;
    why_ = s.message;
  }
  return s;
}

void report(const std::vector<geo::Vec3>& gripper_positions, const Grasps& grasps, const FailureLatch& latch,
            WorldState* s) {
  for (const geo::Vec3& p : gripper_positions)
    s->gripper_positions.insert(s->gripper_positions.end(), p.begin(), p.end());
  s->held_node = grasps.nodes();
  s->failed = latch.failed();
  s->failure = latch.why();
}

Status check_joint_angles(const std::string& engine, const std::vector<double>& angles, size_t hinges) {
  if (angles.size() == hinges) return Status::success();
  return Status::error(engine + ": " + std::to_string(angles.size()) + " angles for " + std::to_string(hinges) +
                       " hinges");
}

ParamSpec flap_speed_limit_spec() {
  return {
      "flap_max_speed", ParamType::number, "40",
      "flap speed limit (rad/s), enforced after every physics step: a kinematic gripper wedging a flap against a wall "
      "drives it at hundreds of rad/s, which a force-limited real gripper cannot (docs/design/physics.md 6)"};
}

geo::Vec3 limit_speed(const geo::Vec3& w, double max_speed) {
  const double speed = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
  if (!std::isfinite(speed) || speed <= max_speed) return w;
  const double k = max_speed / speed;
  return {w[0] * k, w[1] * k, w[2] * k};
}

Status check_flap(const geo::Vec3& position, const geo::Vec3& angular_velocity) {
  for (int d = 0; d < 3; ++d)
    if (!std::isfinite(position[d]) || std::abs(position[d]) > 1e3) return Status::error("a flap is not finite");
  for (int d = 0; d < 3; ++d)
    if (!std::isfinite(angular_velocity[d])) return Status::error("a flap's angular velocity is not finite");
  return Status::success();
}

void scene_triangles(const SceneDesc& scene, const std::vector<Pose>& box_poses,
                     const std::vector<std::vector<double>>& cloth_nodes,
                     const std::vector<geo::Vec3>& gripper_positions, TriangleSoup* soup) {
  soup->clear();
  for (size_t i = 0; i < box_poses.size() && i < scene.boxes.size(); ++i)
    geo::append_box(box_poses[i], scene.boxes[i].half_extents, scene.boxes[i].label, soup);
  for (size_t c = 0; c < cloth_nodes.size() && c < scene.cloths.size(); ++c)
    geo::append_cloth(cloth_nodes[c], scene.cloths[c].triangles, scene.cloths[c].label, soup);
  for (size_t g = 0; g < gripper_positions.size() && g < scene.grippers.size(); ++g)
    geo::append_sphere(gripper_positions[g], scene.grippers[g].radius, kLabelGripper, soup);
}

}  // namespace equivbench::backend_kit
