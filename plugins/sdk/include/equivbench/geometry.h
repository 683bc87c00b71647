// Small geometry helpers on SDK types (std::array), shared by tasks and backends so that every
// backend renders the same triangles: poses, quaternions, cuboid and icosphere meshes.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <utility>
#include <vector>

#include "equivbench/interfaces.h"

namespace equivbench::geo {

using Vec3 = std::array<double, 3>;
using Quat = std::array<double, 4>;  // (w, x, y, z)

constexpr double kPi = 3.14159265358979323846;

inline Vec3 add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Vec3 scale(const Vec3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
inline Vec3 normalized(const Vec3& a) {
  const double n = norm(a);
  return n > 0 ? scale(a, 1.0 / n) : Vec3{0, 0, 0};
}
inline double distance(const Vec3& a, const Vec3& b) { return norm(sub(a, b)); }

inline Quat quat_mul(const Quat& a, const Quat& b) {
  return {a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3], a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
          a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1], a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
}
inline Quat quat_conj(const Quat& q) { return {q[0], -q[1], -q[2], -q[3]}; }
// Right-hand rotation by `angle` about unit `axis`.
inline Quat quat_axis_angle(const Vec3& axis, double angle) {
  const Vec3 u = normalized(axis);
  const double s = std::sin(angle / 2);
  return {std::cos(angle / 2), u[0] * s, u[1] * s, u[2] * s};
}
inline Quat quat_yaw(double psi) { return {std::cos(psi / 2), 0, 0, std::sin(psi / 2)}; }
inline Vec3 rotate(const Quat& q, const Vec3& v) {
  const Vec3 u{q[1], q[2], q[3]};
  const Vec3 t = scale(cross(u, v), 2.0);
  return add(add(v, scale(t, q[0])), cross(u, t));
}
// Signed rotation angle of `q` about `axis` (its twist), in [-pi, pi]. q and -q are the same rotation
// and an engine may return either (Bullet's matrix-to-quaternion conversion does), so the sign is fixed
// first: without it the identity could read 2 pi.
inline double twist_angle(const Quat& q, const Vec3& axis) {
  const Vec3 u = normalized(axis);
  const double along = q[1] * u[0] + q[2] * u[1] + q[3] * u[2];
  return q[0] < 0 ? 2.0 * std::atan2(-along, -q[0]) : 2.0 * std::atan2(along, q[0]);
}
inline Vec3 transform(const Pose& p, const Vec3& local) { return add(rotate(p.rotation, local), p.position); }

// A hinged body's pose at joint angle q: `pose0` (its pose at q = 0) turned by q about `axis` through
// `pivot` (the Hinge convention of interfaces.h). Every backend places flaps with this.
inline Pose hinge_pose(const Vec3& pivot, const Vec3& axis, const Pose& pose0, double q) {
  const Quat r = quat_axis_angle(axis, q);
  Pose p;
  p.position = add(pivot, rotate(r, sub(pose0.position, pivot)));
  p.rotation = quat_mul(r, pose0.rotation);
  return p;
}

// The joint angle of a hinged body from its rotation, in [-pi/2, 3pi/2) so that [0, pi] never wraps.
inline double hinge_angle(const Quat& rotation, const Quat& rotation0, const Vec3& axis) {
  double q = twist_angle(quat_mul(rotation, quat_conj(rotation0)), axis);
  if (q < -kPi / 2) q += 2 * kPi;
  return q;
}

// Appends the 12 triangles of a cuboid to `soup`.
inline void append_box(const Pose& pose, const Vec3& half, int32_t label, TriangleSoup* soup) {
  Vec3 c[8];
  for (int i = 0; i < 8; ++i)
    c[i] = transform(pose, {(i & 1 ? 1 : -1) * half[0], (i & 2 ? 1 : -1) * half[1], (i & 4 ? 1 : -1) * half[2]});
  static const int faces[12][3] = {{0, 1, 3}, {0, 3, 2}, {4, 6, 7}, {4, 7, 5}, {0, 4, 5}, {0, 5, 1},
                                   {2, 3, 7}, {2, 7, 6}, {0, 2, 6}, {0, 6, 4}, {1, 5, 7}, {1, 7, 3}};
  for (const auto& f : faces) {
    for (int k : f)
      for (int d = 0; d < 3; ++d) soup->vertices.push_back(static_cast<float>(c[k][d]));
    soup->labels.push_back(label);
  }
}

// The unit icosphere of 80 triangles (an icosahedron subdivided once), as triangle vertex triples.
inline const std::vector<Vec3>& unit_icosphere() {
  static const std::vector<Vec3> tris = [] {
    const double t = (1.0 + std::sqrt(5.0)) / 2.0;
    std::vector<Vec3> v = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                           {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
    for (auto& p : v) p = normalized(p);
    const int f[20][3] = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                          {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                          {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
    std::vector<Vec3> out;
    for (const auto& tri : f) {
      const Vec3 a = v[tri[0]], b = v[tri[1]], c = v[tri[2]];
      const Vec3 ab = normalized(add(a, b)), bc = normalized(add(b, c)), ca = normalized(add(c, a));
      for (const auto& s : {std::array<Vec3, 3>{a, ab, ca}, std::array<Vec3, 3>{b, bc, ab},
                            std::array<Vec3, 3>{c, ca, bc}, std::array<Vec3, 3>{ab, bc, ca}})
        out.insert(out.end(), s.begin(), s.end());
    }
    return out;
  }();
  return tris;
}

inline void append_sphere(const Vec3& centre, double radius, int32_t label, TriangleSoup* soup) {
  const auto& tris = unit_icosphere();
  for (size_t i = 0; i < tris.size(); ++i) {
    for (int d = 0; d < 3; ++d) soup->vertices.push_back(static_cast<float>(centre[d] + radius * tris[i][d]));
    if (i % 3 == 2) soup->labels.push_back(label);
  }
}

// Appends a cloth's faces given its node positions (n*3) and triangle indices.
inline void append_cloth(const std::vector<double>& nodes, const std::vector<int32_t>& triangles, int32_t label,
                         TriangleSoup* soup) {
  for (size_t t = 0; t + 2 < triangles.size(); t += 3) {
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) soup->vertices.push_back(static_cast<float>(nodes[3 * triangles[t + k] + d]));
    soup->labels.push_back(label);
  }
}

// The undirected edges of a triangle list, each once, sorted: a cloth's structural links as a backend
// builds them, and the links whose stretch `equivbench stretch` measures.
inline std::vector<std::pair<int32_t, int32_t>> triangle_edges(const std::vector<int32_t>& triangles) {
  std::set<std::pair<int32_t, int32_t>> edges;
  for (size_t t = 0; t + 2 < triangles.size(); t += 3)
    for (int k = 0; k < 3; ++k) edges.insert(std::minmax(triangles[t + k], triangles[t + (k + 1) % 3]));
  return {edges.begin(), edges.end()};
}

}  // namespace equivbench::geo
