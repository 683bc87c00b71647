// What the two cloth tasks share (docs/design/tasks.md 3, 4, 7): the 21 x 21 sheet, the pre-training script in
// normalised cloth coordinates, and the mapping of a script to a sketch.
#pragma once

#include "scene_kit.h"

namespace equivbench {

constexpr int kClothGrid = 21;             // nodes per side
constexpr double kClothHalfSide = 0.1375;  // a = 0.1375 s at scale 1 (side 0.275 m)
constexpr double kClothMargin = 0.005;     // m_c: the cloth rests one margin above the floor

// The sheet with half-sides (ax, ay) centred at O (0, yc): node (i, j), index 21 j + i, at
// (-ax + i ax / 10, yc - ay + j ay / 10, m_c) in O, mapped to W.
ClothPatch make_task_cloth(double ax, double ay, double yc, const Placement& pl, double mass, const ParamMap& material);
// Its triangles, the same at every size and placement: what a task's mesh_triangles() stores.
std::vector<int32_t> task_cloth_triangles();

// The shared draws of a pre-training group (stream `script` of the group seed).
struct ClothScript {
  double zeta_lift = 0.8, mu_xi = 0, mu_eta = 0, phi = 0, rho = 0.8;
};

// Normalised cloth coordinates (xi, eta, zeta) of one task: O = (ax xi, yc + ay eta, abar zeta).
struct ClothFrame {
  double ax, ay, yc;
  Placement pl;
  geo::Vec3 to_o(double xi, double eta, double zeta) const { return {ax * xi, yc + ay * eta, 0.5 * (ax + ay) * zeta}; }
  geo::Vec3 to_w(double xi, double eta, double zeta) const { return pl.to_world(to_o(xi, eta, zeta)); }
};

// The script's sketch (lift, carry, lower opening on its last step, then 3 steps at rest), in the
// frame `f`, with step counts from the unit-scale frame `unit`.
std::vector<SketchSegment> cloth_script_segments(const ClothScript& s, const ClothFrame& f, const ClothFrame& unit);

// Draws a script whose sketch, starting at `start_unit`, is at most 50 steps; `eta` is the range of mu_eta.
ClothScript draw_cloth_script(uint64_t group_seed, double eta_lo, double eta_hi, const ClothFrame& unit,
                              const std::vector<geo::Vec3>& start_unit);

void record_script(const ClothScript& s, EpisodeScene* scene);
ClothScript read_script(const EpisodeScene& scene);

}  // namespace equivbench
