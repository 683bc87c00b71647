// The sparse convolutions (sparse_conv.h) against LibTorch's dense conv3d and conv_transpose3d on the
// same occupied grid, in value and in both gradients (float64), and the invariances a voxel U-Net is
// built on: a translation by whole coarse voxels changes no feature, and a voxel size relative to the
// cloud's scale gives a scaled cloud the same voxels.
#include <gtest/gtest.h>

#include "sparse_conv.h"

using namespace equivbench::nn;
using torch::Tensor;

namespace {

constexpr int64_t kBatch = 2, kGrid = 6, kIn = 3, kOut = 4;
const auto kF64 = torch::TensorOptions().dtype(torch::kFloat64);

double rel(const Tensor& a, const Tensor& b) {
  return ((a - b).abs().max() / b.abs().max().clamp_min(1e-300)).item<double>();
}

// A random occupied grid: every (batch, x, y, z) in [0, kGrid)^3 with probability `fill`, at `stride`.
SparseCoords random_coords(double fill, int64_t stride = 1) {
  std::vector<int64_t> c;
  const auto keep = torch::rand({kBatch, kGrid, kGrid, kGrid}) < fill;
  const auto k = keep.accessor<bool, 4>();
  for (int64_t b = 0; b < kBatch; ++b)
    for (int64_t x = 0; x < kGrid; ++x)
      for (int64_t y = 0; y < kGrid; ++y)
        for (int64_t z = 0; z < kGrid; ++z)
          if (k[b][x][y][z]) c.insert(c.end(), {b, x * stride, y * stride, z * stride});
  return {torch::tensor(c, torch::kInt64).view({-1, 4}), stride};
}

// Row of each voxel in a dense [B, G, G, G] grid, its coordinates divided by `cell`.
Tensor dense_rows(const SparseCoords& s, int64_t cell, int64_t grid) {
  const auto c = torch::div(s.coords, cell, "floor");  // integer division (a plain / divides exactly)
  return ((s.coords.select(1, 0) * grid + c.select(1, 1)) * grid + c.select(1, 2)) * grid + c.select(1, 3);
}

// Sparse features as a dense [B, C, G, G, G] volume (zeros elsewhere), differentiably.
Tensor to_dense(const Tensor& features, const Tensor& rows, int64_t grid) {
  const int64_t c = features.size(1);
  return torch::zeros({kBatch * grid * grid * grid, c}, features.options())
      .index_add(0, rows, features)
      .view({kBatch, grid, grid, grid, c})
      .permute({0, 4, 1, 2, 3});
}

// A dense [B, C, G, G, G] volume read at the rows of a voxel list.
Tensor from_dense(const Tensor& dense, const Tensor& rows) {
  const int64_t c = dense.size(1);
  return dense.permute({0, 2, 3, 4, 1}).reshape({-1, c}).index_select(0, rows);
}

struct Grads {
  Tensor out, d_features, d_weight;
};

// The output of `f` and the gradients of <output, upstream> in the features and the weight.
template <class F>
Grads run(const Tensor& features, const Tensor& weight, const Tensor& upstream, F f) {
  const auto x = features.clone().requires_grad_(true), w = weight.clone().requires_grad_(true);
  const auto y = f(x, w);
  (y * upstream).sum().backward();
  return {y.detach(), x.grad(), w.grad()};
}

void expect_same(const Grads& sparse, const Grads& dense) {
  EXPECT_LT(rel(sparse.out, dense.out), 1e-12);
  EXPECT_LT(rel(sparse.d_features, dense.d_features), 1e-12);
  EXPECT_LT(rel(sparse.d_weight, dense.d_weight), 1e-12);
}

class SparseConv3d : public ::testing::Test {
 protected:
  void SetUp() override { torch::manual_seed(11); }
};

TEST_F(SparseConv3d, SubmanifoldEqualsDenseConvAtTheOccupiedVoxels) {
  const auto coords = random_coords(0.3);
  const auto rows = dense_rows(coords, 1, kGrid);
  for (int64_t k : {1, 3, 5}) {
    SCOPED_TRACE("kernel " + std::to_string(k));
    const auto map = submanifold_map(coords, k);
    const auto features = torch::randn({coords.size(), kIn}, kF64), weight = torch::randn({k * k * k, kIn, kOut}, kF64);
    const auto upstream = torch::randn({coords.size(), kOut}, kF64);
    const auto sparse =
        run(features, weight, upstream, [&](const Tensor& x, const Tensor& w) { return sparse_conv(x, w, map); });
    // offset (a k + b) k + c is the dense kernel's tap (a, b, c)
    const auto dense = run(features, weight, upstream, [&](const Tensor& x, const Tensor& w) {
      const auto kernel = w.view({k, k, k, kIn, kOut}).permute({4, 3, 0, 1, 2});
      return from_dense(torch::conv3d(to_dense(x, rows, kGrid), kernel, {}, 1, k / 2), rows);
    });
    expect_same(sparse, dense);
    if (k > 1) EXPECT_GT(map.pairs(), coords.size());  // neighbours exist: not the centre tap alone
  }
}

TEST_F(SparseConv3d, StridedEqualsDenseStrideTwoConvAndSubmanifoldWorksAtTheCoarseStride) {
  const auto fine = random_coords(0.3);
  const auto down = strided_map(fine);
  ASSERT_EQ(down.coarse.stride, 2);
  const auto fine_rows = dense_rows(fine, 1, kGrid), coarse_rows = dense_rows(down.coarse, 2, kGrid / 2);
  const auto features = torch::randn({fine.size(), kIn}, kF64), weight = torch::randn({8, kIn, kOut}, kF64);
  const auto upstream = torch::randn({down.coarse.size(), kOut}, kF64);
  const auto sparse =
      run(features, weight, upstream, [&](const Tensor& x, const Tensor& w) { return sparse_conv(x, w, down.map); });
  const auto dense = run(features, weight, upstream, [&](const Tensor& x, const Tensor& w) {
    const auto kernel = w.view({2, 2, 2, kIn, kOut}).permute({4, 3, 0, 1, 2});
    return from_dense(torch::conv3d(to_dense(x, fine_rows, kGrid), kernel, {}, 2), coarse_rows);
  });
  expect_same(sparse, dense);

  // a 3 x 3 x 3 submanifold convolution on the coarse voxels is the dense one on the coarse grid
  const auto coarse_map = submanifold_map(down.coarse);
  const auto f2 = torch::randn({down.coarse.size(), kIn}, kF64), w2 = torch::randn({27, kIn, kOut}, kF64);
  const auto up2 = torch::randn({down.coarse.size(), kOut}, kF64);
  const auto sparse2 =
      run(f2, w2, up2, [&](const Tensor& x, const Tensor& w) { return sparse_conv(x, w, coarse_map); });
  const auto dense2 = run(f2, w2, up2, [&](const Tensor& x, const Tensor& w) {
    const auto kernel = w.view({3, 3, 3, kIn, kOut}).permute({4, 3, 0, 1, 2});
    return from_dense(torch::conv3d(to_dense(x, coarse_rows, kGrid / 2), kernel, {}, 1, 1), coarse_rows);
  });
  expect_same(sparse2, dense2);
}

TEST_F(SparseConv3d, TransposedEqualsDenseConvTransposeAtTheFineVoxels) {
  const auto fine = random_coords(0.3);
  const auto down = strided_map(fine);
  const auto up = transposed_map(down, fine.size());
  const auto fine_rows = dense_rows(fine, 1, kGrid), coarse_rows = dense_rows(down.coarse, 2, kGrid / 2);
  const auto features = torch::randn({down.coarse.size(), kIn}, kF64), weight = torch::randn({8, kIn, kOut}, kF64);
  const auto upstream = torch::randn({fine.size(), kOut}, kF64);
  const auto sparse =
      run(features, weight, upstream, [&](const Tensor& x, const Tensor& w) { return sparse_conv(x, w, up); });
  const auto dense = run(features, weight, upstream, [&](const Tensor& x, const Tensor& w) {
    const auto kernel = w.view({2, 2, 2, kIn, kOut}).permute({3, 4, 0, 1, 2});  // [C_in, C_out, 2, 2, 2]
    return from_dense(torch::conv_transpose3d(to_dense(x, coarse_rows, kGrid / 2), kernel, {}, 2), fine_rows);
  });
  expect_same(sparse, dense);
}

// Points on a lattice of 1/1024 m so that the shifts and scalings below are exact in floating point.
Tensor lattice_cloud(int64_t n) {
  return (torch::randint(0, 1024, {1, n, 3}, torch::kInt64).to(torch::kFloat64) + 0.5) / 1024;
}

// conv, down, conv, up, per-point features: a two-level U-Net's data path.
Tensor two_level_features(const Tensor& points, SparseConv& a, SparseConv& b, SparseConv& c, SparseConv& d) {
  const auto v = voxelise(points, 0.125);
  const auto x0 = voxel_mean(torch::ones({points.size(1), 1}, kF64), v.point_voxel, v.voxels.size());
  const auto down = strided_map(v.voxels);
  const auto h0 = torch::relu(a->forward(x0, submanifold_map(v.voxels)));
  auto h1 = torch::relu(b->forward(h0, down.map));
  h1 = torch::relu(c->forward(h1, submanifold_map(down.coarse)));
  const auto h = h0 + d->forward(h1, transposed_map(down, v.voxels.size()));
  return h.index_select(0, v.point_voxel);
}

TEST_F(SparseConv3d, TranslationByWholeCoarseVoxelsLeavesEveryFeatureUnchanged) {
  SparseConv a(1, 8, 27), b(8, 8, 8), c(8, 8, 27), d(8, 8, 8);
  for (auto* m : {&a, &b, &c, &d}) (*m)->to(torch::kFloat64);
  const auto points = lattice_cloud(300);
  const auto before = two_level_features(points, a, b, c, d);
  // the coarse stride is 2 voxels of 0.125 m: shift by 3 coarse voxels in x, -2 in y, 5 in z
  const auto shift = torch::tensor({6 * 0.125, -4 * 0.125, 10 * 0.125}, kF64).view({1, 1, 3});
  const auto after = two_level_features(points + shift, a, b, c, d);
  EXPECT_TRUE(torch::equal(before, after));
  EXPECT_GT(before.abs().max().item<double>(), 0);
}

TEST_F(SparseConv3d, VoxelsRelativeToTheCloudsScaleDoNotChangeWithItsScale) {
  const auto points = lattice_cloud(300);
  const auto v = voxelise(points, 0.2, true), doubled = voxelise(points * 2, 0.2, true);
  EXPECT_TRUE(torch::equal(v.point_voxel, doubled.point_voxel));
  EXPECT_TRUE(torch::equal(v.voxels.coords, doubled.voxels.coords));
  // in metres, the doubled cloud covers more voxels
  EXPECT_GT(voxelise(points * 2, 0.05).voxels.size(), voxelise(points, 0.05).voxels.size());
}

TEST_F(SparseConv3d, BadInputIsRefusedWithItsReason) {
  EXPECT_THROW(voxelise(torch::zeros({1, 4, 2}), 0.1), std::invalid_argument);
  EXPECT_THROW(voxelise(torch::zeros({1, 4, 3}), 0), std::invalid_argument);
  try {
    voxelise(torch::full({1, 1, 3}, 1e9), 0.01);
    FAIL() << "a point beyond the hash's range was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("voxels from the origin"), std::string::npos) << e.what();
  }
  const auto map = submanifold_map(random_coords(0.3));
  EXPECT_THROW(sparse_conv(torch::zeros({map.outputs, 3}), torch::zeros({8, 3, 4}), map), std::invalid_argument);
}

}  // namespace
