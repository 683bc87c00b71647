// The fused VN kernels (vn_fused.h: the edge layer and the VN-LeakyReLU) against the LibTorch reference
// layers: the same values and the same gradients, in float64 to rounding and in float32 to its precision,
// for both LeakyReLU slopes, points whose direction is clamped, and rotation equivariance through the
// fused path.
#include <gtest/gtest.h>

#include "vn.h"
#include "vn_fused.h"

using namespace equivbench::nn;
using torch::Tensor;

namespace {

// Selects the kernels for one scope.
struct Kernels {
  explicit Kernels(VNKernels k) : before(vn_kernels()) { set_vn_kernels(k); }
  ~Kernels() { set_vn_kernels(before); }
  VNKernels before;
};

double rel(const Tensor& a, const Tensor& b) {
  return ((a - b).abs().max() / b.abs().max().clamp_min(1e-300)).item<double>();
}

struct Result {
  Tensor y, dW, dU;
};

// Forward and backward of one edge layer under `kernels`, with a fixed random upstream gradient.
Result run(VNEdgeInput& layer, const Tensor& x, const Tensor& idx, const Tensor& upstream, VNKernels kernels) {
  Kernels use(kernels);
  for (auto& p : layer->parameters()) p.mutable_grad() = Tensor();
  const auto y = layer->forward(x, idx);
  (y * upstream).sum().backward();
  return {y.detach(), layer->layer->linear->weight.grad().clone(), layer->layer->act->direction.grad().clone()};
}

class FusedEdgeLayer : public ::testing::TestWithParam<torch::Dtype> {
 protected:
  void SetUp() override { torch::manual_seed(3); }
  double gate() const { return GetParam() == torch::kDouble ? 1e-12 : 2e-5; }
};

TEST_P(FusedEdgeLayer, EqualsTheReferenceInValueAndGradient) {
  for (double alpha : {0.0, 0.2}) {
    VNEdgeInput layer(16, alpha);
    layer->to(GetParam());
    // 3 clouds of 100 points: the tiles (32 points) end inside a cloud and cross into the next
    auto x = torch::randn({3, 100, 3}, GetParam());
    x[0][5].zero_();  // a point at the origin: x_hat is clamped, its edges' directions too
    const auto idx = knn(x, 8);
    const auto upstream = torch::randn({3, 16, 3, 100}, GetParam());
    const Result ref = run(layer, x, idx, upstream, VNKernels::reference);
    const Result fused = run(layer, x, idx, upstream, VNKernels::fused);
    EXPECT_LT(rel(fused.y, ref.y), gate()) << "alpha " << alpha;
    // the kernel itself, not only the switch: called directly it gives the same values
    const auto direct = fused_edge_layer(x, idx, layer->layer->linear->weight, layer->layer->act->direction, alpha);
    EXPECT_LT(rel(direct.detach(), ref.y), gate()) << "alpha " << alpha;
    EXPECT_LT(rel(fused.dW, ref.dW), gate()) << "alpha " << alpha;
    EXPECT_LT(rel(fused.dU, ref.dU), gate()) << "alpha " << alpha;
  }
}

TEST_P(FusedEdgeLayer, IsRotationEquivariant) {
  Kernels use(VNKernels::fused);
  VNEdgeInput layer(8, 0.0);
  layer->to(GetParam());
  const auto x = torch::randn({2, 64, 3}, GetParam());
  auto [q, r] = torch::linalg_qr(torch::randn({3, 3}, torch::kDouble));
  q = q * torch::sign(r.diagonal()).unsqueeze(0);
  if (torch::det(q).item<double>() < 0)
    q.select(1, 0).neg_();  // proper: the cross product is not reflection-equivariant
  const auto R = q.to(GetParam());
  const auto idx = knn(x, 8);
  const auto turned = layer->forward(torch::matmul(x, R.t()), idx);
  const auto expected = torch::matmul(layer->forward(x, idx).movedim(2, -1), R.t()).movedim(-1, 2);
  EXPECT_LT(rel(turned, expected), GetParam() == torch::kDouble ? 1e-10 : 1e-5);
}

// A velocity head (two VN-Linear-LeakyReLU layers and a VN-Linear) under `kernels`: its map and the
// gradients of its input and of every weight, for a fixed upstream gradient.
struct HeadResult {
  Tensor map, dV;
  std::vector<Tensor> dparams;
};
HeadResult run_head(VNVelocityHead& head, const Tensor& V, const Tensor& upstream, VNKernels kernels) {
  Kernels use(kernels);
  head->zero_grad();
  const auto input = V.clone().requires_grad_(true);
  const auto map = head->forward(input);
  (map * upstream).sum().backward();
  HeadResult r{map.detach(), input.grad().clone(), {}};
  for (auto& p : head->parameters()) r.dparams.push_back(p.grad().clone());
  return r;
}

class FusedLeakyReLU : public ::testing::TestWithParam<torch::Dtype> {
 protected:
  void SetUp() override { torch::manual_seed(5); }
  double gate() const { return GetParam() == torch::kDouble ? 1e-12 : 2e-5; }
};

TEST_P(FusedLeakyReLU, AHeadEqualsTheReferenceInValueAndGradient) {
  for (double alpha : {0.0, 0.2}) {
    VNVelocityHead head(6, 16, alpha);
    head->to(GetParam());
    auto V = torch::randn({3, 6, 3, 50}, GetParam());
    V.select(3, 7).zero_();  // a point with zero features: its directions k are clamped
    const auto upstream = torch::randn({3, 3, 50}, GetParam());
    const auto ref = run_head(head, V, upstream, VNKernels::reference);
    const auto fused = run_head(head, V, upstream, VNKernels::fused);
    EXPECT_LT(rel(fused.map, ref.map), gate()) << "alpha " << alpha;
    EXPECT_LT(rel(fused.dV, ref.dV), gate()) << "alpha " << alpha;
    for (size_t i = 0; i < ref.dparams.size(); ++i)
      EXPECT_LT(rel(fused.dparams[i], ref.dparams[i]), gate()) << "alpha " << alpha << ", parameter " << i;
  }
}

TEST_P(FusedLeakyReLU, TheKernelAloneEqualsTheReferenceFormulaOnEveryTrailingShape) {
  // [B, C, 3] (a global feature), [B, C, 3, N] and [B, C, 3, N, K]
  for (const std::vector<int64_t>& shape : {std::vector<int64_t>{4, 5, 3}, {2, 5, 3, 9}, {2, 3, 3, 4, 6}}) {
    const auto q = torch::randn(shape, GetParam()).requires_grad_(true);
    const auto k = torch::randn(shape, GetParam()).requires_grad_(true);
    const auto upstream = torch::randn(shape, GetParam());
    const auto k_hat = safe_normalize(k, 2);
    const auto a = (q * k_hat).sum(2, true);
    const auto expected = q + (torch::leaky_relu(a, 0.2) - a) * k_hat;
    const auto got = fused_vn_leaky_relu(q, k, 0.2);
    EXPECT_LT(rel(got.detach(), expected.detach()), gate());
    const auto g_ref = torch::autograd::grad({(expected * upstream).sum()}, {q, k});
    const auto g_fused = torch::autograd::grad({(got * upstream).sum()}, {q, k});
    EXPECT_LT(rel(g_fused[0], g_ref[0]), gate());
    EXPECT_LT(rel(g_fused[1], g_ref[1]), gate());
  }
}

TEST_P(FusedLeakyReLU, AHeadIsRotationEquivariant) {
  Kernels use(VNKernels::fused);
  VNVelocityHead head(4, 8, 0.2);
  head->to(GetParam());
  const auto V = torch::randn({2, 4, 3, 40}, GetParam());
  auto [q, r] = torch::linalg_qr(torch::randn({3, 3}, torch::kDouble));
  const auto R = (q * torch::sign(r.diagonal()).unsqueeze(0)).to(GetParam());
  const auto turn = [&](const Tensor& v) { return torch::matmul(v.movedim(-2, -1), R.t()).movedim(-1, -2); };
  const auto turned = head->forward(turn(V));  // [B, 3, N]
  const auto expected = turn(head->forward(V));
  EXPECT_LT(rel(turned, expected), GetParam() == torch::kDouble ? 1e-10 : 1e-5);
}

TEST(FusedEncoder, APretrainingLossAndItsGradientsMatchTheReference) {
  torch::manual_seed(4);
  EncoderConfig ec;
  ec.hidden = ec.out_channels = 16;
  ec.blocks = 2;
  VNEncoder enc(ec);
  enc->to(torch::kDouble);
  const auto x = torch::randn({4, 128, 3}, torch::kDouble);
  std::vector<Tensor> grads[2];
  double loss[2];
  for (int f = 0; f < 2; ++f) {
    Kernels use(f ? VNKernels::fused : VNKernels::reference);
    enc->zero_grad();
    const auto z = safe_normalize(enc->forward(x).V.flatten(1, 2).transpose(1, 2), 2);  // [B, N, 3C]
    const auto l = point_info_nce(z.slice(0, 0, 2), z.slice(0, 2, 4), 0.07, false);
    l.backward();
    loss[f] = l.item<double>();
    for (auto& p : enc->parameters()) grads[f].push_back(p.grad().defined() ? p.grad().clone() : torch::zeros_like(p));
  }
  EXPECT_NEAR(loss[1], loss[0], 1e-12);
  for (size_t i = 0; i < grads[0].size(); ++i) EXPECT_LT(rel(grads[1][i], grads[0][i]), 1e-10) << "parameter " << i;
}

const auto dtype_name = [](const auto& info) {
  return info.param == torch::kDouble ? std::string("Float64") : std::string("Float32");
};
INSTANTIATE_TEST_SUITE_P(Dtypes, FusedEdgeLayer, ::testing::Values(torch::kDouble, torch::kFloat), dtype_name);
INSTANTIATE_TEST_SUITE_P(Dtypes, FusedLeakyReLU, ::testing::Values(torch::kDouble, torch::kFloat), dtype_name);

}  // namespace
