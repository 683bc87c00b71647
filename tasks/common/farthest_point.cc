// Compiled with -ffinite-math-only -fno-signed-zeros (tasks/CMakeLists.txt) so that GCC vectorises the
// min update and the max reduction: the squared distances are finite and never -0, so neither flag
// changes a value, and -ffp-contract=off keeps each distance's rounding the reference's.
#include "farthest_point.h"

#include <algorithm>
#include <limits>

namespace equivbench {

std::vector<int> farthest_point_indices(const std::vector<float>& points, int n, int first) {
  const int m = static_cast<int>(points.size() / 3);
  // coordinate arrays, so that the distance update is one vectorised pass
  std::vector<float> xs(m), ys(m), zs(m), dist(m, std::numeric_limits<float>::infinity());
  for (int i = 0; i < m; ++i) {
    xs[i] = points[3 * i];
    ys[i] = points[3 * i + 1];
    zs[i] = points[3 * i + 2];
  }
  std::vector<int> chosen;
  chosen.reserve(n);
  int current = first;
  for (int k = 0; k < n; ++k) {
    chosen.push_back(current);
    const float cx = xs[current], cy = ys[current], cz = zs[current];
    float* __restrict d = dist.data();
    const float* __restrict x = xs.data(), * __restrict y = ys.data(), * __restrict z = zs.data();
    float best_d = -1;
    for (int i = 0; i < m; ++i) {
      const float dx = x[i] - cx, dy = y[i] - cy, dz = z[i] - cz;
      const float v = std::min(d[i], dx * dx + dy * dy + dz * dz);
      d[i] = v;
      best_d = std::max(best_d, v);
    }
    // the lowest index holding the largest distance: the reference's strict > in one pass
    int best = 0;
    while (d[best] != best_d) ++best;
    current = best;
  }
  return chosen;
}

std::vector<int> farthest_point_indices_reference(const std::vector<float>& points, int n, int first) {
  const int m = static_cast<int>(points.size() / 3);
  std::vector<float> dist(m, std::numeric_limits<float>::infinity());
  std::vector<int> chosen;
  int current = first;
  for (int k = 0; k < n; ++k) {
    chosen.push_back(current);
    const float* c = &points[3 * current];
    int best = 0;
    float best_d = -1;
    for (int i = 0; i < m; ++i) {
      const float dx = points[3 * i] - c[0], dy = points[3 * i + 1] - c[1], dz = points[3 * i + 2] - c[2];
      const float d = std::min(dist[i], dx * dx + dy * dy + dz * dz);
      dist[i] = d;
      if (d > best_d) {
        best_d = d;
        best = i;
      }
    }
    current = best;
  }
  return chosen;
}

}  // namespace equivbench
