#include "cloth_common.h"

#include <cmath>

namespace equivbench {

ClothPatch make_task_cloth(double ax, double ay, double yc, const Placement& pl, double mass,
                           const ParamMap& material) {
  ClothPatch c = make_cloth_grid(kClothGrid, kClothGrid, -ax, yc - ay, ax / 10, ay / 10, kClothMargin, pl, mass);
  c.material = material;
  return c;
}

std::vector<int32_t> task_cloth_triangles() { return make_task_cloth(1, 1, 0, Placement{}, 1, {}).triangles; }

std::vector<SketchSegment> cloth_script_segments(const ClothScript& s, const ClothFrame& f, const ClothFrame& unit) {
  std::vector<SketchSegment> out;
  auto segment = [&](std::array<double, 3> left, std::array<double, 3> right, float gripper, int fixed = 0) {
    SketchSegment seg;
    seg.targets_world = {f.to_w(left[0], left[1], left[2]), f.to_w(right[0], right[1], right[2])};
    seg.targets_unit = {unit.to_o(left[0], left[1], left[2]), unit.to_o(right[0], right[1], right[2])};
    seg.gripper = gripper;
    seg.fixed_steps = fixed;
    out.push_back(seg);
  };
  const double c = std::cos(s.phi), sn = std::sin(s.phi);
  segment({-1, 1, s.zeta_lift}, {1, 1, s.zeta_lift}, 1.f);
  const std::array<double, 3> carry_l{s.mu_xi - s.rho * c, s.mu_eta - s.rho * sn, s.zeta_lift};
  const std::array<double, 3> carry_r{s.mu_xi + s.rho * c, s.mu_eta + s.rho * sn, s.zeta_lift};
  segment(carry_l, carry_r, 1.f);
  segment({carry_l[0], carry_l[1], 0.15}, {carry_r[0], carry_r[1], 0.15}, 0.f);
  segment({carry_l[0], carry_l[1], 0.15}, {carry_r[0], carry_r[1], 0.15}, 0.f, 3);
  return out;
}

ClothScript draw_cloth_script(uint64_t group_seed, double eta_lo, double eta_hi, const ClothFrame& unit,
                              const std::vector<geo::Vec3>& start_unit) {
  Rng rng(group_seed, "script");
  while (true) {
    ClothScript s;
    s.zeta_lift = rng.uniform(0.4, 1.2);
    s.mu_xi = rng.uniform(-0.5, 0.5);
    s.mu_eta = rng.uniform(eta_lo, eta_hi);
    s.phi = rng.uniform(-30.0, 30.0) * geo::kPi / 180.0;
    s.rho = rng.uniform(0.6, 1.0);
    SketchExpert probe(cloth_script_segments(s, unit, unit), start_unit, 1.f);
    if (probe.total_steps() <= 50) return s;
  }
}

void record_script(const ClothScript& s, EpisodeScene* scene) {
  scene->info["script_zeta_lift"] = exact(s.zeta_lift);
  scene->info["script_mu_xi"] = exact(s.mu_xi);
  scene->info["script_mu_eta"] = exact(s.mu_eta);
  scene->info["script_phi"] = exact(s.phi);
  scene->info["script_rho"] = exact(s.rho);
}

ClothScript read_script(const EpisodeScene& scene) {
  ClothScript s;
  s.zeta_lift = std::stod(scene.info.at("script_zeta_lift"));
  s.mu_xi = std::stod(scene.info.at("script_mu_xi"));
  s.mu_eta = std::stod(scene.info.at("script_mu_eta"));
  s.phi = std::stod(scene.info.at("script_phi"));
  s.rho = std::stod(scene.info.at("script_rho"));
  return s;
}

}  // namespace equivbench
