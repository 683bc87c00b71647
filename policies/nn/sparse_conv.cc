#include "sparse_conv.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace equivbench::nn {

namespace {

// A voxel's (batch, x, y, z) packed into 64 bits: 10 bits of batch index, 18 of each coordinate.
constexpr int64_t kCoordBits = 18, kCoordLimit = int64_t{1} << (kCoordBits - 1), kBatchLimit = 1 << 10;

uint64_t pack(int64_t b, int64_t x, int64_t y, int64_t z) {
  auto field = [](int64_t v) { return static_cast<uint64_t>(v + kCoordLimit) & ((uint64_t{1} << kCoordBits) - 1); };
  return (static_cast<uint64_t>(b) << (3 * kCoordBits)) | (field(x) << (2 * kCoordBits)) | (field(y) << kCoordBits) |
         field(z);
}

// Rows of a coordinate list by packed coordinate.
class CoordIndex {
 public:
  explicit CoordIndex(const SparseCoords& c) {
    const auto a = c.coords.accessor<int64_t, 2>();
    rows_.reserve(static_cast<size_t>(c.size()) * 2);
    for (int64_t i = 0; i < c.size(); ++i) rows_.emplace(pack(a[i][0], a[i][1], a[i][2], a[i][3]), i);
  }
  int64_t find(int64_t b, int64_t x, int64_t y, int64_t z) const {
    if (std::abs(x) >= kCoordLimit || std::abs(y) >= kCoordLimit || std::abs(z) >= kCoordLimit) return -1;
    const auto it = rows_.find(pack(b, x, y, z));
    return it == rows_.end() ? -1 : it->second;
  }

 private:
  std::unordered_map<uint64_t, int64_t> rows_;
};

torch::Tensor as_tensor(const std::vector<int64_t>& v) {
  return torch::tensor(v, torch::TensorOptions().dtype(torch::kInt64));
}

KernelMap make_map(int64_t offsets, int64_t outputs, const std::vector<std::vector<int64_t>>& in,
                   const std::vector<std::vector<int64_t>>& out) {
  KernelMap m;
  m.offsets = offsets;
  m.outputs = outputs;
  for (int64_t k = 0; k < offsets; ++k) {
    m.in.push_back(as_tensor(in[k]));
    m.out.push_back(as_tensor(out[k]));
  }
  return m;
}

int64_t floor_to(int64_t v, int64_t step) {
  const int64_t q = v / step;
  return (q * step > v ? q - 1 : q) * step;
}

void check_coords(const SparseCoords& c, const char* what) {
  if (c.coords.dim() != 2 || c.coords.size(1) != 4 || c.coords.scalar_type() != torch::kInt64)
    throw std::invalid_argument(std::string(what) + ": coordinates must be int64 [V, 4] (batch, x, y, z)");
  if (c.stride < 1) throw std::invalid_argument(std::string(what) + ": stride must be at least 1");
}

}  // namespace

int64_t KernelMap::pairs() const {
  int64_t n = 0;
  for (const auto& t : in) n += t.numel();
  return n;
}

Voxelised voxelise(const torch::Tensor& points, double voxel_size, bool relative_to_scale) {
  if (points.dim() != 3 || points.size(2) != 3) throw std::invalid_argument("voxelise: points must be [B, N, 3]");
  if (!(voxel_size > 0)) throw std::invalid_argument("voxelise: the voxel size must be positive");
  const auto p = points.detach().to(torch::kCPU, torch::kFloat64).contiguous();
  const int64_t batch = p.size(0), n = p.size(1);
  if (batch > kBatchLimit) throw std::invalid_argument("voxelise: at most 1024 clouds per batch");
  const auto a = p.accessor<double, 3>();
  std::unordered_map<uint64_t, int64_t> rows;
  std::vector<int64_t> coords, point_voxel(static_cast<size_t>(batch * n));
  for (int64_t b = 0; b < batch; ++b) {
    double size = voxel_size;
    if (relative_to_scale && n > 0) {
      double c[3] = {0, 0, 0}, ms = 0;
      for (int64_t i = 0; i < n; ++i)
        for (int d = 0; d < 3; ++d) c[d] += a[b][i][d] / n;
      for (int64_t i = 0; i < n; ++i)
        for (int d = 0; d < 3; ++d) ms += (a[b][i][d] - c[d]) * (a[b][i][d] - c[d]) / n;
      if (ms > 0) size *= std::sqrt(ms);
    }
    for (int64_t i = 0; i < n; ++i) {
      int64_t v[3];
      for (int d = 0; d < 3; ++d) {
        const double q = std::floor(a[b][i][d] / size);
        if (!(std::abs(q) < kCoordLimit))
          throw std::invalid_argument("voxelise: a point lies " + std::to_string(q) +
                                      " voxels from the origin, beyond the 131,071 the hash holds (voxel size " +
                                      std::to_string(size) + ")");
        v[d] = static_cast<int64_t>(q);
      }
      const auto [it, added] = rows.emplace(pack(b, v[0], v[1], v[2]), static_cast<int64_t>(coords.size() / 4));
      if (added) coords.insert(coords.end(), {b, v[0], v[1], v[2]});
      point_voxel[static_cast<size_t>(b * n + i)] = it->second;
    }
  }
  return {SparseCoords{as_tensor(coords).view({-1, 4}), 1}, as_tensor(point_voxel)};
}

torch::Tensor voxel_mean(const torch::Tensor& point_features, const torch::Tensor& point_voxel, int64_t voxels) {
  const auto sums = torch::zeros({voxels, point_features.size(1)}, point_features.options())
                        .index_add(0, point_voxel, point_features);
  const auto counts = torch::zeros({voxels}, point_features.options())
                          .index_add(0, point_voxel, torch::ones({point_voxel.size(0)}, point_features.options()));
  return sums / counts.clamp_min(1).unsqueeze(1);
}

KernelMap submanifold_map(const SparseCoords& coords, int64_t kernel) {
  check_coords(coords, "submanifold_map");
  if (kernel < 1 || kernel % 2 == 0) throw std::invalid_argument("submanifold_map: the kernel size must be odd");
  const CoordIndex index(coords);
  const auto c = coords.coords.accessor<int64_t, 2>();
  const int64_t s = coords.stride, volume = kernel * kernel * kernel, half = kernel / 2;
  std::vector<std::vector<int64_t>> in(volume), out(volume);
  for (int64_t k = 0; k < volume; ++k) {
    const int64_t da = (k / (kernel * kernel) - half) * s, db = (k / kernel % kernel - half) * s,
                  dc = (k % kernel - half) * s;
    for (int64_t i = 0; i < coords.size(); ++i) {
      const int64_t j = index.find(c[i][0], c[i][1] + da, c[i][2] + db, c[i][3] + dc);
      if (j >= 0) in[k].push_back(j), out[k].push_back(i);
    }
  }
  return make_map(volume, coords.size(), in, out);
}

Downsample strided_map(const SparseCoords& fine) {
  check_coords(fine, "strided_map");
  const int64_t s = fine.stride, step = 2 * s;
  const auto c = fine.coords.accessor<int64_t, 2>();
  std::unordered_map<uint64_t, int64_t> rows;
  std::vector<int64_t> coarse;
  std::vector<std::vector<int64_t>> in(8), out(8);
  for (int64_t i = 0; i < fine.size(); ++i) {
    const int64_t o[3] = {floor_to(c[i][1], step), floor_to(c[i][2], step), floor_to(c[i][3], step)};
    const auto [it, added] = rows.emplace(pack(c[i][0], o[0], o[1], o[2]), static_cast<int64_t>(coarse.size() / 4));
    if (added) coarse.insert(coarse.end(), {c[i][0], o[0], o[1], o[2]});
    const int64_t k = 4 * ((c[i][1] - o[0]) / s) + 2 * ((c[i][2] - o[1]) / s) + (c[i][3] - o[2]) / s;
    in[k].push_back(i);
    out[k].push_back(it->second);
  }
  Downsample d;
  d.coarse = SparseCoords{as_tensor(coarse).view({-1, 4}), step};
  d.map = make_map(8, d.coarse.size(), in, out);
  return d;
}

KernelMap transposed_map(const Downsample& down, int64_t fine_voxels) {
  KernelMap m;
  m.offsets = down.map.offsets;
  m.outputs = fine_voxels;
  m.in = down.map.out;
  m.out = down.map.in;
  return m;
}

torch::Tensor sparse_conv(const torch::Tensor& features, const torch::Tensor& weight, const KernelMap& map) {
  if (weight.dim() != 3 || weight.size(0) != map.offsets)
    throw std::invalid_argument("sparse_conv: weight must be [" + std::to_string(map.offsets) +
                                ", C_in, C_out] for this kernel map");
  if (features.dim() != 2 || features.size(1) != weight.size(1))
    throw std::invalid_argument("sparse_conv: features must be [V, " + std::to_string(weight.size(1)) + "]");
  // in place: the zeros need no gradient, and autograd records each scatter-add on them
  auto out = torch::zeros({map.outputs, weight.size(2)}, features.options());
  for (int64_t k = 0; k < map.offsets; ++k) {
    if (map.in[k].numel() == 0) continue;
    out.index_add_(0, map.out[k], features.index_select(0, map.in[k]).mm(weight[k]));
  }
  return out;
}

SparseConvImpl::SparseConvImpl(int64_t in_channels, int64_t out_channels, int64_t offsets) {
  // He initialisation over the kernel's fan-in, as for a dense convolution followed by ReLU
  weight = register_parameter("weight", torch::randn({offsets, in_channels, out_channels}) *
                                            std::sqrt(2.0 / static_cast<double>(offsets * in_channels)));
}

}  // namespace equivbench::nn
