// Equivariance and numerics of the VN layers, the SIM(3) encoder and the implicit decoder
// (docs/design/networks.md section 10): rotation equivariance per layer in float64 and float32, scale
// homogeneity, the encoder's contract under (s, R, t), decoder invariance, permutations, NaN safety,
// and a negative control that must fail.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "vn.h"

using namespace equivbench::nn;
using torch::Tensor;

namespace {

// A proper rotation: QR of a Gaussian, signs fixed so R has a positive-diagonal triangle, det +1.
Tensor random_rotation(torch::Dtype dtype) {
  auto [q, r] = torch::linalg_qr(torch::randn({3, 3}, torch::kDouble));
  q = q * torch::sign(r.diagonal()).unsqueeze(0);
  if (torch::det(q).item<double>() < 0) q.select(1, 0).neg_();
  return q.to(dtype);
}

// Anisotropic Gaussian clouds [B, N, 3].
Tensor random_cloud(int64_t B, int64_t N, torch::Dtype dtype) {
  return (torch::randn({B, N, 3}, torch::kDouble) * torch::tensor({1.0, 0.5, 0.2}, torch::kDouble)).to(dtype);
}

double rel(const Tensor& a, const Tensor& b) {
  return ((a - b).abs().max() / b.abs().max().clamp_min(1e-300)).item<double>();
}

// Rotate VN features [B, C, 3, ...] by R (column vectors: v -> R v on axis 2).
Tensor rotate_vn(const Tensor& x, const Tensor& R) {
  auto moved = x.movedim(2, -1);  // [..., 3]
  return torch::matmul(moved, R.t()).movedim(-1, 2);
}

Tensor random_vn(int64_t B, int64_t C, int64_t N, torch::Dtype dtype) { return torch::randn({B, C, 3, N}, dtype); }

class Layers : public ::testing::TestWithParam<torch::Dtype> {
 protected:
  void SetUp() override { torch::manual_seed(0); }
  double gate() const { return GetParam() == torch::kDouble ? 1e-10 : 1e-5; }
};

TEST_P(Layers, VNLinearIsRotationEquivariant) {
  VNLinear l(6, 5);
  l->to(GetParam());
  const auto x = random_vn(2, 6, 40, GetParam());
  const auto R = random_rotation(GetParam());
  EXPECT_LT(rel(l->forward(rotate_vn(x, R)), rotate_vn(l->forward(x), R)), gate());
}

TEST_P(Layers, VNLeakyReLUIsRotationEquivariantForEachAlphaAndDirectionSharing) {
  for (double alpha : {0.0, 0.2})
    for (bool share : {false, true}) {
      VNLeakyReLU a(6, alpha, share);
      a->to(GetParam());
      const auto x = random_vn(2, 6, 40, GetParam());
      const auto R = random_rotation(GetParam());
      EXPECT_LT(rel(a->forward(rotate_vn(x, R)), rotate_vn(a->forward(x), R)), gate()) << alpha << " " << share;
    }
}

TEST_P(Layers, EdgeInputLayerIsRotationEquivariantWithSharedIndices) {
  VNEdgeInput e(8, 0.0);
  e->to(GetParam());
  const auto x = random_cloud(2, 64, GetParam());
  const auto R = random_rotation(GetParam());
  const auto idx = knn(x, 8);
  EXPECT_LT(rel(e->forward(torch::matmul(x, R.t()), idx), rotate_vn(e->forward(x, idx), R)), gate());
}

TEST_P(Layers, MeanPoolAndInvariantLayer) {
  VNInvariant inv(6);
  inv->to(GetParam());
  const auto x = random_vn(2, 6, 30, GetParam());
  const auto R = random_rotation(GetParam());
  EXPECT_LT(rel(rotate_vn(x, R).mean(3), rotate_vn(x.mean(3), R)), gate());
  const auto g = x.mean(3);
  EXPECT_LT(rel(inv->forward(rotate_vn(g.unsqueeze(3), R).squeeze(3)), inv->forward(g)), gate());
}

INSTANTIATE_TEST_SUITE_P(Float64AndFloat32, Layers, ::testing::Values(torch::kDouble, torch::kFloat),
                         [](const auto& info) { return info.param == torch::kDouble ? "f64" : "f32"; });

TEST(Layers, ScaleHomogeneityInFloat64) {
  torch::manual_seed(1);
  VNLinear l(6, 5);
  VNLeakyReLU a(6, 0.2);
  VNEdgeInput e(8, 0.0);
  l->to(torch::kDouble);
  a->to(torch::kDouble);
  e->to(torch::kDouble);
  const auto x = random_vn(2, 6, 40, torch::kDouble);
  const auto p = random_cloud(2, 50, torch::kDouble);
  const auto idx = knn(p, 8);
  for (double lambda : {0.5, 1.7}) {
    EXPECT_LT(rel(l->forward(lambda * x), lambda * l->forward(x)), 1e-10);
    EXPECT_LT(rel(a->forward(lambda * x), lambda * a->forward(x)), 1e-10);
    EXPECT_LT(rel(e->forward(lambda * p, idx), lambda * e->forward(p, idx)), 1e-10);
  }
}

EncoderConfig small_encoder() {
  EncoderConfig c;
  c.hidden = 16;
  c.out_channels = 16;
  c.blocks = 2;
  c.knn = 8;
  return c;
}

// g = (s, R, t) with t != 0 and s in [0.5, 2]
struct Sim3 {
  double s;
  Tensor R, t;
};
Sim3 random_sim3(torch::Dtype dtype) {
  return {0.5 + 1.5 * torch::rand({1}).item<double>(), random_rotation(dtype),
          (2.0 * torch::randn({3}, torch::kDouble)).to(dtype)};
}
Tensor apply(const Sim3& g, const Tensor& x) { return g.s * torch::matmul(x, g.R.t()) + g.t; }

TEST(Encoder, Float32WithSharedIndicesMeetsTheContract) {
  torch::manual_seed(2);
  VNEncoder enc(small_encoder());
  enc->eval();
  torch::NoGradGuard no_grad;
  for (int trial = 0; trial < 5; ++trial) {
    const auto x = random_cloud(2, 512, torch::kFloat);
    const Sim3 g = random_sim3(torch::kFloat);
    const auto a = enc->forward(x);
    const auto b = enc->forward(apply(g, x), a.idx);
    EXPECT_LT(rel(b.R, torch::matmul(a.R, g.R.t())), 1e-4);  // Theta_R -> Theta_R R^T (rows are channels)
    EXPECT_LT(rel(b.inv, a.inv), 1e-4);
    EXPECT_LT(rel(b.V, rotate_vn(a.V, g.R)), 1e-4);
    EXPECT_LT(rel(b.c, g.s * torch::matmul(a.c, g.R.t()) + g.t), 1e-6);
    EXPECT_LT(rel(b.s, g.s * a.s), 1e-6);
  }
}

// Each block's context the mean over the cloud (VN-PointNet) or over a point's neighbours (H65): exactly
// equivariant either way.
TEST(Encoder, Float64WithRecomputedIndicesIsExactlyEquivariant) {
  for (const bool neighbours : {false, true}) {
    SCOPED_TRACE(neighbours ? "neighbour context" : "cloud context");
    torch::manual_seed(3);
    EncoderConfig c = small_encoder();
    c.neighbour_context = neighbours;
    VNEncoder enc(c);
    enc->to(torch::kDouble);
    enc->eval();
    torch::NoGradGuard no_grad;
    const auto x = random_cloud(2, 256, torch::kDouble);
    const Sim3 g = random_sim3(torch::kDouble);
    const auto a = enc->forward(x), b = enc->forward(apply(g, x));
    EXPECT_TRUE(torch::equal(a.idx, b.idx));
    EXPECT_LT(rel(b.R, torch::matmul(a.R, g.R.t())), 1e-10);
    EXPECT_LT(rel(b.inv, a.inv), 1e-10);
    EXPECT_LT(rel(b.V, rotate_vn(a.V, g.R)), 1e-10);
    EXPECT_LT(rel(b.s, g.s * a.s), 1e-10);
  }
}

TEST(Encoder, Float32WithRecomputedIndicesMedianOverTrials) {
  torch::manual_seed(4);
  VNEncoder enc(small_encoder());
  enc->eval();
  torch::NoGradGuard no_grad;
  std::vector<double> errors;
  for (int trial = 0; trial < 20; ++trial) {
    const auto x = random_cloud(1, 512, torch::kFloat);
    const Sim3 g = random_sim3(torch::kFloat);
    errors.push_back(rel(enc->forward(apply(g, x)).R, torch::matmul(enc->forward(x).R, g.R.t())));
  }
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[10], 1e-4);
  EXPECT_LT(errors.back(), 1e-2);
}

TEST(Encoder, PermutingPointsPermutesLocalFeaturesAndKeepsTheRest) {
  torch::manual_seed(5);
  VNEncoder enc(small_encoder());
  enc->to(torch::kDouble);
  enc->eval();
  torch::NoGradGuard no_grad;
  const auto x = random_cloud(1, 200, torch::kDouble);
  const auto perm = torch::randperm(200);
  const auto a = enc->forward(x), b = enc->forward(x.index_select(1, perm));
  EXPECT_LT(rel(b.V, a.V.index_select(3, perm)), 1e-10);
  EXPECT_LT(rel(b.R, a.R), 1e-10);
  EXPECT_LT(rel(b.inv, a.inv), 1e-10);
}

TEST(Decoder, FeaturesAreSim3Invariant) {
  for (bool local : {false, true})
    for (auto dtype : {torch::kDouble, torch::kFloat}) {
      SCOPED_TRACE(local ? "with the nearest point's local features" : "global latent only");
      torch::manual_seed(6);
      VNEncoder enc(small_encoder());
      DecoderConfig dc;
      dc.hidden = 32;
      dc.out_dim = 16;
      dc.local_features = local;
      ImplicitDecoder dec(16, dc);
      enc->to(dtype);
      dec->to(dtype);
      enc->eval();
      torch::NoGradGuard no_grad;
      const auto x = random_cloud(2, 256, dtype);
      const auto q = random_cloud(2, 100, dtype);
      const Sim3 g = random_sim3(dtype);
      const auto za = enc->forward(x);
      const auto zb = enc->forward(apply(g, x), za.idx);
      EXPECT_LT(rel(dec->forward(zb, apply(g, q)), dec->forward(za, q)), dtype == torch::kDouble ? 1e-10 : 1e-5);
    }
}

// With local features the loss reaches the per-point features V themselves, not only their mean
// Theta_R: a gradient that changes V without changing its mean changes the output.
TEST(Decoder, LocalFeaturesGiveThePerPointFeaturesTheirOwnGradient) {
  torch::manual_seed(8);
  DecoderConfig dc;
  dc.hidden = 32;
  dc.out_dim = 16;
  dc.local_features = true;
  ImplicitDecoder dec(16, dc);
  VNEncoder enc(small_encoder());
  enc->eval();
  const auto x = random_cloud(1, 128, torch::kDouble);
  const auto q = random_cloud(1, 40, torch::kDouble);
  enc->to(torch::kDouble);
  dec->to(torch::kDouble);
  Latent z = enc->forward(x);
  z.V = z.V.detach().requires_grad_(true);
  dec->forward(z, q).sum().backward();
  // the gradient on V differs from point to point (a mean-only path would give every point the same)
  const auto g = z.V.grad();
  ASSERT_TRUE(g.defined()) << "no gradient reaches the per-point features";
  EXPECT_GT((g - g.mean(3, true)).abs().max().item<double>(), 1e-6 * g.abs().max().item<double>() + 1e-12);
}

TEST(NegativeControl, TheScalarTwinIsNotRotationEquivariant) {
  torch::manual_seed(7);
  ScalarEncoder twin(20, 2, 8);
  twin->eval();
  torch::NoGradGuard no_grad;
  const auto x = random_cloud(2, 256, torch::kFloat);
  const auto yaw = torch::tensor({0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0}, torch::kFloat).view({3, 3});  // 90 deg
  const auto a = twin->forward(x), b = twin->forward(torch::matmul(x, yaw.t()), a.idx);
  EXPECT_GT(rel(b.global, a.global), 1e-2);  // an invariant feature would match; these do not
}

TEST(Numerics, DegenerateInputsGiveFiniteValuesAndGradients) {
  torch::manual_seed(8);
  VNEncoder enc(small_encoder());
  DecoderConfig dc;
  dc.hidden = 16;
  dc.out_dim = 8;
  ImplicitDecoder dec(16, dc);
  // a point exactly at the centroid: a symmetric cloud (pairs x, -x) plus the origin
  const auto half = random_cloud(1, 32, torch::kFloat);
  std::vector<Tensor> clouds = {
      torch::zeros({1, 64, 3}),                               // every point identical
      torch::cat({torch::zeros({1, 1, 3}), half, -half}, 1),  // one point at the centroid
      random_cloud(1, 32, torch::kFloat).repeat({1, 2, 1}),   // duplicate points
  };
  for (auto& x : clouds) {
    x = x.clone().requires_grad_(true);
    const auto z = enc->forward(x);
    const auto f = dec->forward(z, torch::zeros({1, 4, 3}));
    const auto loss = f.sum() + z.V.sum() + z.inv.sum();
    loss.backward();
    EXPECT_TRUE(torch::isfinite(f).all().item<bool>());
    EXPECT_TRUE(torch::isfinite(z.V).all().item<bool>());
    EXPECT_TRUE(torch::isfinite(x.grad()).all().item<bool>());
    for (const auto& p : enc->parameters()) EXPECT_TRUE(torch::isfinite(p.grad()).all().item<bool>());
  }
  // an all-zero channel through the activation and the invariant layer
  VNLeakyReLU act(4, 0.2);
  VNInvariant inv(4);
  auto zero = torch::zeros({1, 4, 3, 5}, torch::requires_grad());
  const auto y = act->forward(zero);
  (y.sum() + inv->forward(y.mean(3)).sum()).backward();
  EXPECT_TRUE(torch::isfinite(zero.grad()).all().item<bool>());
}

TEST(PointInfoNCE, MatchesTheDefinitionAndRewardsCorrespondence) {
  torch::manual_seed(9);
  const auto z1 = safe_normalize(torch::randn({16, 8}, torch::kDouble), 1);
  const auto z2 = safe_normalize(torch::randn({16, 8}, torch::kDouble), 1);
  // by hand: -(1/P) sum_i log(exp(l_ii) / sum_{j != i} exp(l_ij))
  const auto l = torch::matmul(z1, z2.t()) / 0.1;
  double want = 0;
  for (int i = 0; i < 16; ++i) {
    double denom = 0;
    for (int j = 0; j < 16; ++j)
      if (j != i) denom += std::exp(l[i][j].item<double>());
    want -= std::log(std::exp(l[i][i].item<double>()) / denom) / 16;
  }
  EXPECT_NEAR(point_info_nce(z1, z2, 0.1, false).item<double>(), want, 1e-10);
  // identical views score lower than unrelated ones, and retrieve every row
  EXPECT_LT(point_info_nce(z1, z1, 0.1, false).item<double>(), point_info_nce(z1, z2, 0.1, false).item<double>());
  EXPECT_DOUBLE_EQ(correspondence_accuracy(z1, z1), 1.0);
}

TEST(PointInfoNCE, ABatchOfPairsIsTheMeanOfItsPairsAndSoIsItsGradient) {
  torch::manual_seed(10);
  const auto z1 = safe_normalize(torch::randn({5, 16, 8}, torch::kDouble), 2).requires_grad_(true);
  const auto z2 = safe_normalize(torch::randn({5, 16, 8}, torch::kDouble), 2);
  for (bool with_positive : {false, true}) {
    std::vector<torch::Tensor> each;
    for (int64_t k = 0; k < 5; ++k) each.push_back(point_info_nce(z1[k], z2[k], 0.07, with_positive));
    const auto looped = torch::stack(each).mean(), batched = point_info_nce(z1, z2, 0.07, with_positive);
    EXPECT_NEAR(batched.item<double>(), looped.item<double>(), 1e-12);
    const auto g_looped = torch::autograd::grad({looped}, {z1})[0],
               g_batched = torch::autograd::grad({batched}, {z1})[0];
    EXPECT_LT((g_batched - g_looped).abs().max().item<double>(), 1e-12);
  }
}

// Runs check at one thread and at two, in float32 and float64, then restores LibTorch's thread count:
// the exact-index kernels (nearest_point, knn) must agree with their references in every combination.
template <typename Check>
void at_one_and_two_threads_in_both_dtypes(Check check) {
  const int threads = torch::get_num_threads();
  for (int t : {1, 2}) {
    torch::set_num_threads(t);
    for (auto dtype : {torch::kFloat, torch::kDouble}) check(dtype);
  }
  torch::set_num_threads(threads);
}

// nearest_point's loop returns the LibTorch formula's indices exactly: on random clouds, on a grid whose
// queries sit on exact ties (argmin's first index), on views that are not contiguous, on a NaN point, in
// float32 and float64, at one thread and at two.
TEST(NearestPoint, GivesTheLibTorchFormulasIndicesExactly) {
  torch::manual_seed(7);
  at_one_and_two_threads_in_both_dtypes([](torch::Dtype dtype) {
    for (auto [n, m] : std::vector<std::pair<int64_t, int64_t>>{{1, 5}, {7, 65}, {300, 200}, {1024, 130}}) {
      const auto x = torch::randn({3, n, 3}, dtype), y = torch::randn({3, m, 3}, dtype) * 1.5;
      EXPECT_TRUE(torch::equal(nearest_point(x, y), nearest_point_reference(x, y))) << n << " x " << m;
    }
    // integer grid points and half-integer queries: every query is equidistant from several points
    const auto g = torch::arange(4, dtype);
    const auto grid = torch::stack(torch::meshgrid({g, g, g}, "ij"), -1).reshape({1, 64, 3});
    const auto ties = (torch::randint(0, 7, {1, 200, 3}, dtype) * 0.5).contiguous();
    EXPECT_TRUE(torch::equal(nearest_point(grid, ties), nearest_point_reference(grid, ties)));
    const auto shuffled = grid.index_select(1, torch::randperm(64));
    EXPECT_TRUE(torch::equal(nearest_point(shuffled, ties), nearest_point_reference(shuffled, ties)));
    // a view with strides of its own, and a NaN among the points
    const auto wide = torch::randn({2, 3, 50}, dtype).transpose(1, 2), q = torch::randn({2, 9, 3}, dtype);
    EXPECT_TRUE(torch::equal(nearest_point(wide, q), nearest_point_reference(wide, q)));
    auto with_nan = torch::randn({2, 50, 3}, dtype);
    with_nan[1][17][1] = std::nan("");
    EXPECT_TRUE(torch::equal(nearest_point(with_nan, q), nearest_point_reference(with_nan, q)));
    // float32 takes eight points at a time: task-sized clouds off the origin, a NaN inside the vector part
    // and one in the tail, and points duplicated in other lanes (the first index must win)
    for (int64_t n : {256, 259}) {
      const auto cloud = torch::randn({2, n, 3}, dtype) * 0.05 + torch::tensor({0.3, -0.2, 0.1}, dtype);
      const auto near = torch::randn({2, 256, 3}, dtype) * 0.06 + torch::tensor({0.3, -0.2, 0.1}, dtype);
      EXPECT_TRUE(torch::equal(nearest_point(cloud, near), nearest_point_reference(cloud, near))) << n;
      auto nan_in = cloud.clone();
      nan_in[0][100][0] = std::nan("");
      nan_in[1][n - 1][2] = std::nan("");
      EXPECT_TRUE(torch::equal(nearest_point(nan_in, near), nearest_point_reference(nan_in, near))) << n;
      auto twice = cloud.clone();
      twice.slice(1, 9, 17).copy_(twice.slice(1, 0, 8));  // index 7 (lane 7) again at 16 (lane 0)
      EXPECT_TRUE(torch::equal(nearest_point(twice, twice), nearest_point_reference(twice, twice))) << n;
    }
  });
}

// knn's one-pass selection returns topk's indices exactly: on random clouds at both of topk's paths
// (nth_element for k * 64 > N, partial_sort otherwise) and k >= N, on integer grids where most distances
// tie (topk's own order decides), on duplicated points, on views that are not contiguous, on a NaN point,
// in float32 and float64, at one thread and at two. In float32 on a CPU with FMA knn computes each row's
// distances itself, so this also checks that they are knn_reference's floats.
TEST(Knn, GivesTopksIndicesExactly) {
  torch::manual_seed(8);
  at_one_and_two_threads_in_both_dtypes([](torch::Dtype dtype) {
    for (auto [n, k] : std::vector<std::pair<int64_t, int64_t>>{
             {1, 8}, {5, 8}, {8, 8}, {256, 8}, {600, 8}, {1024, 8}, {300, 16}, {256, 40}}) {
      const auto x = torch::randn({3, n, 3}, dtype);
      const auto fast = knn(x, k);
      EXPECT_TRUE(torch::equal(fast, knn_reference(x, k))) << n << " points, k = " << k;
      EXPECT_TRUE(torch::equal(fast.select(2, 0), torch::arange(n).expand({3, n}))) << "each point first";
    }
    const auto g = torch::arange(5, dtype);
    const auto grid = torch::stack(torch::meshgrid({g, g, g}, "ij"), -1).reshape({1, 125, 3});
    for (int64_t k : {1, 7, 8, 27}) {
      EXPECT_TRUE(torch::equal(knn(grid, k), knn_reference(grid, k))) << "grid, k = " << k;
      const auto shuffled = grid.index_select(1, torch::randperm(125));
      EXPECT_TRUE(torch::equal(knn(shuffled, k), knn_reference(shuffled, k))) << "shuffled grid, k = " << k;
    }
    const auto big_grid = torch::stack(torch::meshgrid({torch::arange(9, dtype), torch::arange(9, dtype), g}, "ij"), -1)
                              .reshape({1, 405, 3});  // 6 * 64 <= 405: topk's partial_sort path
    EXPECT_TRUE(torch::equal(knn(big_grid, 6), knn_reference(big_grid, 6)));
    auto doubled = torch::randn({2, 40, 3}, dtype);
    doubled.slice(1, 20, 40).copy_(doubled.slice(1, 0, 20));
    EXPECT_TRUE(torch::equal(knn(doubled, 8), knn_reference(doubled, 8)));
    const auto wide = torch::randn({2, 3, 50}, dtype).transpose(1, 2);
    EXPECT_TRUE(torch::equal(knn(wide, 8), knn_reference(wide, 8)));
    auto with_nan = torch::randn({2, 50, 3}, dtype);
    with_nan[1][17][1] = std::nan("");
    EXPECT_TRUE(torch::equal(knn(with_nan, 8), knn_reference(with_nan, 8)));
    // rows of a multiple of 32 points take the float32 path's vector bound: a task-sized cloud off the
    // origin (distances of centimetres beside norms of decimetres), a tied grid and a NaN there too
    for (int64_t n : {256, 1024}) {
      const auto cloud = torch::randn({2, n, 3}, dtype) * 0.05 + torch::tensor({0.3, -0.2, 0.1}, dtype);
      EXPECT_TRUE(torch::equal(knn(cloud, 8), knn_reference(cloud, 8))) << "cloud of " << n;
    }
    const auto grid256 =
        torch::stack(torch::meshgrid({torch::arange(4, dtype), torch::arange(8, dtype), torch::arange(8, dtype)}, "ij"),
                     -1)
            .reshape({1, 256, 3});
    EXPECT_TRUE(torch::equal(knn(grid256, 8), knn_reference(grid256, 8)));
    auto nan256 = torch::randn({2, 256, 3}, dtype);
    nan256[0][200][2] = std::nan("");
    EXPECT_TRUE(torch::equal(knn(nan256, 8), knn_reference(nan256, 8)));
  });
}

}  // namespace
