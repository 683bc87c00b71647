// Farthest-point sampling, the camera's down-sampler (docs/design/tasks.md 2.5): the indices of n points
// of a cloud, each the point farthest from those chosen before, the first given.
#pragma once

#include <vector>

namespace equivbench {

// points: m x 3 floats, m > n >= 1, every coordinate finite. Ties go to the lowest index.
std::vector<int> farthest_point_indices(const std::vector<float>& points, int n, int first);
// The same choice by the plain one-pass loop (squared distances in float, a strict > for the best),
// kept as the definition the fast one is tested and benchmarked against.
std::vector<int> farthest_point_indices_reference(const std::vector<float>& points, int n, int first);

}  // namespace equivbench
