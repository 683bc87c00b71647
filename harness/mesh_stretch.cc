#include "mesh_stretch.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "equivbench/dataset.h"
#include "equivbench/geometry.h"

namespace equivbench {

namespace {

double distance(const float* xyz, int32_t a, int32_t b) {
  const double dx = xyz[3 * a] - xyz[3 * b], dy = xyz[3 * a + 1] - xyz[3 * b + 1], dz = xyz[3 * a + 2] - xyz[3 * b + 2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

}  // namespace

Status measure_link_stretch(const std::string& path, LinkStretch* out) {
  DatasetReader reader;
  if (Status s = reader.open(path); !s) return s;
  std::vector<int32_t> triangles;
  if (Status s = reader.read_mesh_triangles(&triangles); !s) return s;
  if (reader.num_groups() == 0) return Status::error(path + ": no pre-training members (a demonstrations file?)");
  if (triangles.empty()) return Status::error(path + ": no mesh_triangles (the task stores none)");
  const auto edges = geo::triangle_edges(triangles);
  const auto [lowest, highest] = std::minmax_element(triangles.begin(), triangles.end());
  *out = LinkStretch{};
  out->links = static_cast<int>(edges.size());
  std::vector<double> frame_max;
  double sum_of_frame_means = 0;
  std::vector<double> rest(edges.size());
  for (int g = 0; g < reader.num_groups(); ++g)
    for (int m = 0; m < reader.group_size(g); ++m) {
      PretrainMember member;
      if (Status s = reader.read_member(g, m, &member); !s) return s;
      if (member.frames == 0) continue;
      const std::string name = "group " + std::to_string(g) + " member " + std::to_string(m);
      if (*lowest < 0 || *highest >= member.vertices)
        return Status::error(path + ": a triangle indexes past the " + std::to_string(member.vertices) +
                             " mesh vertices of " + name);
      const float* first = member.mesh_xyz.data();
      for (size_t e = 0; e < edges.size(); ++e) {
        rest[e] = distance(first, edges[e].first, edges[e].second);
        if (!(rest[e] > 0)) return Status::error(path + ": " + name + " has a link of zero length in its first frame");
      }
      for (int f = 0; f < member.frames; ++f) {
        const float* xyz = member.mesh_xyz.data() + static_cast<size_t>(f) * member.vertices * 3;
        double sum = 0, largest = -1;
        for (size_t e = 0; e < edges.size(); ++e) {
          const double elongation = distance(xyz, edges[e].first, edges[e].second) / rest[e] - 1;
          sum += elongation;
          largest = std::max(largest, elongation);
        }
        sum_of_frame_means += sum / static_cast<double>(edges.size());
        frame_max.push_back(largest);
      }
      ++out->members;
    }
  if (frame_max.empty()) return Status::error(path + ": the pre-training members have no frames");
  out->frames = static_cast<int>(frame_max.size());
  out->mean = sum_of_frame_means / out->frames;
  std::sort(frame_max.begin(), frame_max.end());
  out->p95_frame_max = frame_max[std::min(frame_max.size() - 1, static_cast<size_t>(0.95 * frame_max.size()))];
  out->max = frame_max.back();
  return Status::success();
}

}  // namespace equivbench
