// Helpers for backends that simulate a ClothPatch: the spring lattice of a particle cloth, the bounds
// of a node set, and the blow-up rule every engine applies after each physics step.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "equivbench/geometry.h"
#include "equivbench/interfaces.h"

namespace equivbench::cloth {

using geo::Vec3;

// One spring of a particle cloth: structural and shear links join grid neighbours and diagonals,
// bending links join nodes two apart (docs/design/physics.md 7).
struct Link {
  int a, b;
  bool bending;
};

inline std::vector<Link> lattice(int nx, int ny) {
  std::vector<Link> links;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = nx * j + i;
      if (i + 1 < nx) links.push_back({a, a + 1, false});
      if (j + 1 < ny) links.push_back({a, a + nx, false});
      if (i + 1 < nx && j + 1 < ny) {
        links.push_back({a, a + nx + 1, false});
        links.push_back({a + 1, a + nx, false});
      }
      if (i + 2 < nx) links.push_back({a, a + 2, true});
      if (j + 2 < ny) links.push_back({a, a + 2 * nx, true});
    }
  return links;
}

// The ClothPatch::material keys a particle cloth reads (the rest are Bullet's soft-body settings).
inline const std::vector<ParamSpec>& particle_material_specs() {
  static const std::vector<ParamSpec> s = {
      {"margin", ParamType::number, "0.005", "node radius: the cloth rests one radius above a support (m)"},
      {"kdf", ParamType::number, "0.8", "friction of the cloth against rigid bodies (times a rigid friction of 0.5)"},
  };
  return s;
}

inline Vec3 node(const std::vector<double>& xyz, int i) { return {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]}; }

// Axis-aligned bounds of flat xyz points.
struct Bounds {
  Vec3 lo{1e30, 1e30, 1e30}, hi{-1e30, -1e30, -1e30};
  double diagonal() const { return geo::distance(lo, hi); }
  Vec3 centre() const { return geo::scale(geo::add(lo, hi), 0.5); }
};

inline Bounds bounds_of(const std::vector<double>& xyz) {
  Bounds b;
  for (size_t i = 0; i + 2 < xyz.size(); i += 3)
    for (int d = 0; d < 3; ++d) {
      b.lo[d] = std::min(b.lo[d], xyz[i + d]);
      b.hi[d] = std::max(b.hi[d], xyz[i + d]);
    }
  return b;
}

// The blow-up rule: a node that is not finite, a free node faster than 20 m/s, a cloth spread past
// three times its rest diagonal plus a metre, or one whose centre moved 10 m. Held nodes (driven by
// a gripper) are exempt from the speed limit.
inline Status check_blow_up(const std::vector<double>& xyz, const std::vector<double>& velocity,
                            const std::vector<int32_t>& held, const Bounds& rest) {
  const int n = static_cast<int>(xyz.size() / 3);
  for (int i = 0; i < n; ++i) {
    const Vec3 p = node(xyz, i), v = node(velocity, i);
    for (int d = 0; d < 3; ++d)
      if (!std::isfinite(p[d]) || !std::isfinite(v[d]))
        return Status::error("cloth node " + std::to_string(i) + " is not finite");
    const double speed = geo::norm(v);
    if (speed > 20 && std::find(held.begin(), held.end(), i) == held.end())
      return Status::error("cloth node " + std::to_string(i) + " moves at " + std::to_string(speed) + " m/s");
  }
  const Bounds now = bounds_of(xyz);
  if (now.diagonal() > 3 * rest.diagonal() + 1)
    return Status::error("cloth spread to " + std::to_string(now.diagonal()) + " m");
  if (geo::distance(now.centre(), rest.centre()) > 10) return Status::error("cloth left the scene");
  return Status::success();
}

}  // namespace equivbench::cloth
