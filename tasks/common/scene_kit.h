// Pieces every task builds its scenes from (docs/design/tasks.md sections 1, 2, 6, 8): the object frame's
// placement in the world, evaluation setups, the scale sampler, cloth grids, the sketch expert.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "equivbench/geometry.h"
#include "equivbench/interfaces.h"
#include "equivbench/random.h"

namespace equivbench {

// O -> W: p_W = R_z(psi) p_O + (dx, dy, 0).
struct Placement {
  double psi = 0, dx = 0, dy = 0;
  geo::Vec3 to_world(const geo::Vec3& o) const;
  geo::Vec3 rotate(const geo::Vec3& v) const;  // directions: yaw only
  geo::Quat rotation() const { return geo::quat_yaw(psi); }
};

// The evaluation setups: the paper's four, the Table I proxies `pos` and `large`, and the diagnostics
// `rot_view` (Rot with the camera turned with the scene, so an episode is an Original episode seen
// from the same relative viewpoint: what remains of the Rot gap is not the partial view) and
// `rot_scale_view` (Rot+Scale likewise: a Scale episode seen from Scale's viewpoint).
const std::vector<std::string>& evaluation_setups();

// Draws k factors i.i.d. from U(1, 2), redrawn together until max/min <= 1.33 (docs/design/tasks.md 2.6).
std::vector<double> sample_scales(Rng& rng, int k);

// A setup's sample, drawn from the episode's `scene` stream in the order yaw, offset, scales.
struct SetupSample {
  Placement placement;
  std::vector<double> scales;  // k factors, all 1 unless the setup scales
  double camera_yaw = 0.0;     // added to the evaluation camera's yaw (the *_view setups: the scene's yaw)
};
SetupSample sample_setup(const std::string& setup, int k, uint64_t episode_seed);

double geometric_mean(const std::vector<double>& v);

// A double as text that reads back exactly (%.17g), for EpisodeScene::info.
std::string exact(double v);

// A square-grid cloth lying flat: node (i, j) at O (x0 + i dx, y0 + j dy, z), index nx*j + i,
// two triangles per cell; rest positions mapped to W by `placement`.
ClothPatch make_cloth_grid(int nx, int ny, double x0, double y0, double spacing_x, double spacing_y, double z,
                           const Placement& placement, double mass);

// Records the sampled values of an episode for datasets and logs.
void record_sample(const SetupSample& s, const std::vector<std::string>& scale_names, EpisodeScene* scene);

// --- configuration every task accepts -------------------------------------------------------

// obs.n_points, obs.sampler, obs.voxel, physics.dt (with the task's default step)
std::vector<ParamSpec> observation_and_physics_specs(const std::string& default_dt = "0.004166666666666667");
// Applies them to a scene (n_points, sampler, voxel, dt); fails on a value out of range.
Status apply_observation_and_physics(const ParamMap& values, const std::vector<ParamSpec>& specs, EpisodeScene* scene);

// Cloth material keys cloth.* (passed to the backend in ClothPatch::material without the prefix).
std::vector<ParamSpec> cloth_material_specs();
ParamMap cloth_material(const ParamMap& values, const std::vector<ParamSpec>& specs);

// pretrain.pairs: what the two members of a pre-training group share (docs/design/tasks.md 7).
// `instances` (default, the paper's pairs): each member is its own instance (scale factors, contents)
// under its own camera; `views`: the group is one instance, each member sees it through its own camera
// (PointContrast's multi-view pairs, a diagnostic for view robustness); `mixed`: views in the even
// groups, instances in the odd ones.
ParamSpec pretrain_pairs_spec();
bool pretrain_group_is_one_instance(const EpisodeRequest& req, const std::string& pairs);
// The seed that draws a pre-training member's instance under that setting: the member's own seed
// or the group's. Fails on a value other than the three.
Status pretrain_instance_seed(const EpisodeRequest& req, const std::string& pairs, uint64_t* seed);

// The start of every task's make_episode: a fresh scene with the observation and physics settings
// applied, and its sample with k scale factors: the setup's for an evaluation, Original's for a
// demonstration or a pre-training member, whose scale factors are its instance's (pretrain.pairs) and
// whose instance seed is returned for whatever else the instance draws (contents).
Status begin_scene(const EpisodeRequest& req, const std::vector<ParamSpec>& specs, int k, EpisodeScene* scene,
                   SetupSample* sample, uint64_t* instance_seed);

// The camera of a pre-training member (docs/design/tasks.md 7): yaw U(0, 360 deg), pitch U(lo, hi) deg,
// distance x U(0.85, 1.15), drawn from the member's `camera` stream.
Camera pretrain_camera(uint64_t member_seed, double pitch_lo_deg, double pitch_hi_deg, double distance,
                       const std::array<double, 3>& target);

// The surface vertices of a lattice over a cuboid (n x n x n, kept when any index is on a face),
// i slowest, mapped through `pose`; appended to xyz.
void append_box_lattice(const Pose& pose, const geo::Vec3& half, int n, std::vector<float>* xyz);

// --- the scripted expert (docs/design/tasks.md 6.1) -----------------------------------------------------

struct SketchSegment {
  std::vector<geo::Vec3> targets_world;  // per gripper, in W (full placement, scale inside the formula)
  std::vector<geo::Vec3> targets_unit;   // the same targets at unit scale, for the step count
  float gripper = 0.f;                   // value the segment switches to on its last step
  int fixed_steps = 0;                   // > 0: this many steps whatever the length (a hold)
};

// Follows a sketch with a minimum-jerk profile and a proportional tracker; past its end it
// commands zero velocity with the final gripper value.
class SketchExpert final : public Expert {
 public:
  SketchExpert(std::vector<SketchSegment> segments, std::vector<geo::Vec3> start_unit, float initial_gripper);
  Action act(const Observation& obs) override;
  bool finished() const override { return segment_ >= segments_.size(); }
  int total_steps() const;  // the sketch length in control steps
  static int steps_for(double unit_length) { return std::max(1, static_cast<int>(std::floor(100.0 * unit_length))); }

 private:
  std::vector<SketchSegment> segments_;
  std::vector<int> steps_;
  size_t segment_ = 0;
  int k_ = 0;  // step within the segment
  std::vector<geo::Vec3> segment_start_;
  float gripper_;
};

}  // namespace equivbench
