// Vector Neuron layers, the SIM(3) encoder and implicit decoder, their scalar twins, PointInfoNCE
// (docs/design/networks.md sections 1-5, 7). One LibTorch library linked statically into the policy plugins;
// no LibTorch type crosses the plugin ABI.
//
// Layout: VN features [B, C, 3, N] (per point), [B, C, 3] (global), [B, C, 3, N, K] (per edge);
// scalar features [B, C, N] / [B, C]. Every module takes dtype and device from its inputs.
#pragma once

#include <torch/torch.h>

namespace equivbench::nn {

constexpr double kEps = 1e-12;

// ||x|| over `dim` with the square root of max(sum x^2, eps^2): finite gradient at 0, and scale-
// equivariant (never x / (||x|| + eps)).
torch::Tensor safe_norm(const torch::Tensor& x, int64_t dim, bool keepdim = true);
torch::Tensor safe_normalize(const torch::Tensor& x, int64_t dim);

// k nearest neighbours of each point of x [B, N, 3] (itself first): indices [B, N, K], from squared
// distances by one batched matrix product. knn_reference selects them with LibTorch's topk; knn with a
// selection per row that gives topk's indices exactly (its own steps where distances tie), which tests
// and the benchmark compare it with. In float32 on a CPU with FMA, knn computes each row's distances
// itself, as the same floats (checked once per process against the product), without the [B, N, N] tensor.
torch::Tensor knn(const torch::Tensor& x, int64_t k);
torch::Tensor knn_reference(const torch::Tensor& x, int64_t k);

// C [m, n] = A [m, 3] B [3, n] (row-major float arrays) as OpenBLAS's FMA kernels compute a product of
// inner dimension 3: a multiply-add chain from zero over the three terms (every entry of 16 x 3 by
// 3 x 768 and of knn's 256 x 256 products equal when this was written; at inner dimension 8 or more
// OpenBLAS's rounding depends on its blocking, so only K = 3 products can be reproduced this way).
// Needs a CPU with AVX2 and FMA; each caller checks once that it gives its own BLAS call's floats.
__attribute__((target("avx2,fma"))) void mm_k3_fma(const float* a, const float* b, float* c, int64_t m, int64_t n);
// Gathers points [B, N, D] at indices [B, N, K] -> [B, N, K, D].
torch::Tensor gather_neighbours(const torch::Tensor& points, const torch::Tensor& idx);

// U(-1/sqrt(fan_in), 1/sqrt(fan_in)) weights, as EquiBot (Kaiming-uniform, a = sqrt(5)).
torch::Tensor vn_weight(int64_t out, int64_t in);

struct VNLinearImpl : torch::nn::Module {
  VNLinearImpl(int64_t in, int64_t out);
  torch::Tensor forward(const torch::Tensor& x);  // [B, Cin, 3, ...] -> [B, Cout, 3, ...]
  torch::Tensor weight;
};
TORCH_MODULE(VNLinear);

// out_c = q_c + (f(a_c) - a_c) k_hat_c with k = U q, a_c = <q_c, k_hat_c>, f = LeakyReLU(alpha).
struct VNLeakyReLUImpl : torch::nn::Module {
  VNLeakyReLUImpl(int64_t channels, double alpha, bool share_direction = false);
  torch::Tensor forward(const torch::Tensor& q);
  torch::Tensor direction;  // U [C or 1, C]
  double alpha;
};
TORCH_MODULE(VNLeakyReLU);

struct VNLinearLeakyReLUImpl : torch::nn::Module {
  VNLinearLeakyReLUImpl(int64_t in, int64_t out, double alpha);
  torch::Tensor forward(const torch::Tensor& x) { return act->forward(linear->forward(x)); }
  VNLinear linear{nullptr};
  VNLeakyReLU act{nullptr};
};
TORCH_MODULE(VNLinearLeakyReLU);

// inv_c = <h_c, k_hat_c>, k = W h: C SO(3)-invariant scalars of degree 1.
struct VNInvariantImpl : torch::nn::Module {
  explicit VNInvariantImpl(int64_t channels);
  torch::Tensor forward(const torch::Tensor& h);  // [B, C, 3] -> [B, C]
  VNLinear linear{nullptr};
};
TORCH_MODULE(VNInvariant);

// Cross-product edge input layer: channels (x_hat_i x x_j, x_j - x_i, x_i) -> VN-LLR(3 -> H) -> mean_K.
struct VNEdgeInputImpl : torch::nn::Module {
  VNEdgeInputImpl(int64_t hidden, double alpha);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& idx);  // x [B, N, 3] -> [B, H, 3, N]
  VNLinearLeakyReLU layer{nullptr};
};
TORCH_MODULE(VNEdgeInput);

struct EncoderConfig {
  int64_t hidden = 32, out_channels = 32, blocks = 4, knn = 8;
  double alpha = 0.0;
  bool out_rms_norm = true;
  // each block's context: the mean over the cloud's points (VN-PointNet, the default), or over each point's
  // k nearest neighbours, so that a per-point feature sees only its neighbourhood (investigation H65)
  bool neighbour_context = false;
};

// Phi(X): V [B, C, 3, N], Theta_R [B, C, 3], Theta_inv [B, C], Theta_c [B, 3], Theta_s [B], and the
// normalised points x~ [B, N, 3] with the kNN indices used.
struct Latent {
  torch::Tensor V, R, inv, c, s, x_norm, idx;
};

struct VNEncoderImpl : torch::nn::Module {
  explicit VNEncoderImpl(const EncoderConfig& cfg);
  // points [B, N, 3]; center_offset [B, 3] (optional, training only) moves Theta_c by that many mean
  // radii, the EFEM-style centroid noise that stands for the shift a partial view makes
  Latent forward(const torch::Tensor& points, const torch::Tensor& idx = {}, const torch::Tensor& center_offset = {});
  EncoderConfig cfg;
  VNEdgeInput edge{nullptr};
  torch::nn::ModuleList blocks_a, blocks_b;
  VNLinear out{nullptr};
  VNInvariant invariant{nullptr};
};
TORCH_MODULE(VNEncoder);

struct DecoderConfig {
  int64_t hidden = 128, blocks = 1, out_dim = 32;
  // Also feed each query the features of the observed point nearest to it (VN: the invariants
  // <V_c, Theta_R,c> and <V_c, q>; twin: F), so that the contrastive loss trains the per-point
  // features the policy heads read, not only their mean Theta_R.
  bool local_features = false;
};

// z(x) = Psi(Theta_inv, <Theta_R, (x - Theta_c) / Theta_s>[, local invariants]), L2-normalised: SIM(3)-invariant.
struct ImplicitDecoderImpl : torch::nn::Module {
  ImplicitDecoderImpl(int64_t latent_channels, const DecoderConfig& cfg);
  torch::Tensor forward(const Latent& z, const torch::Tensor& queries);  // queries [B, M, 3] -> [B, M, D]
  bool local_features;
  torch::nn::Linear in{nullptr}, out{nullptr};
  torch::nn::ModuleList residual;
};
TORCH_MODULE(ImplicitDecoder);

// --- the scalar twins (no equivariance; docs/design/networks.md 7) ---------------------------------------

// Per-point F [B, Cs, N] and global mean_N F [B, Cs] on world coordinates.
struct ScalarLatent {
  torch::Tensor F, global, points, idx;
};

struct ScalarEncoderImpl : torch::nn::Module {
  ScalarEncoderImpl(int64_t width, int64_t blocks, int64_t knn);
  ScalarLatent forward(const torch::Tensor& points, const torch::Tensor& idx = {});
  int64_t width, k;
  torch::nn::Linear edge{nullptr}, out{nullptr};
  torch::nn::BatchNorm2d edge_bn{nullptr};
  torch::nn::ModuleList lin_a, lin_b, bn_a, bn_b;
};
TORCH_MODULE(ScalarEncoder);

// Psi_s: concat(global feature, query xyz) -> the MLP of Psi -> L2-normalised z.
struct ScalarDecoderImpl : torch::nn::Module {
  ScalarDecoderImpl(int64_t latent_channels, const DecoderConfig& cfg);
  torch::Tensor forward(const ScalarLatent& z, const torch::Tensor& queries);
  bool local_features;
  torch::nn::Linear in{nullptr}, out{nullptr};
  torch::nn::ModuleList residual;
};
TORCH_MODULE(ScalarDecoder);

// PointInfoNCE over corresponding rows of z1, z2 [P, D]: anchors from view 1, negatives the other
// rows of view 2; the denominator excludes the positive unless include_positive. For a batch of pairs
// [B, P, D] the mean over pairs, in one batched product.
torch::Tensor point_info_nce(const torch::Tensor& z1, const torch::Tensor& z2, double tau, bool include_positive);

// Fraction of rows i with argmax_j z1_i . z2_j = i.
double correspondence_accuracy(const torch::Tensor& z1, const torch::Tensor& z2);

}  // namespace equivbench::nn

namespace equivbench::nn {

// --- EquivAct's heads (docs/design/networks.md 6.2-6.3) ---------------------------------------------------

// Per-point vector channels [B, Cin, 3, N] (the local features V, optionally with end-effector and
// global channels) -> VN-LLR -> VN-LLR -> VN-Linear(-> 1): a velocity per point [B, 3, N].
struct VNVelocityHeadImpl : torch::nn::Module {
  VNVelocityHeadImpl(int64_t channels, int64_t hidden, double alpha);
  torch::Tensor forward(const torch::Tensor& V);
  VNLinearLeakyReLU a{nullptr}, b{nullptr};
  VNLinear out{nullptr};
};
TORCH_MODULE(VNVelocityHead);

// Per end-effector: concat(V_k (C), Theta_R (C), [y~ (1), y~ - x~_k (1)]) -> VN-LLR -> VN-LLR ->
// VN-Invariant -> Linear(-> 1): an open/close command, SIM(3)-invariant. `in_channels` counts all of
// the input's vector channels (2C + 2 with the end-effector channels, 2C without).
struct VNGripperHeadImpl : torch::nn::Module {
  VNGripperHeadImpl(int64_t in_channels, int64_t hidden, double alpha);
  torch::Tensor forward(const torch::Tensor& channels);  // [B, in_channels, 3] -> [B]
  VNLinearLeakyReLU a{nullptr}, b{nullptr};
  VNInvariant invariant{nullptr};
  torch::nn::Linear out{nullptr};
};
TORCH_MODULE(VNGripperHead);

// Scalar heads of similar size for the w/o-equivariance ablations (docs/design/networks.md 7.2).
struct ScalarVelocityHeadImpl : torch::nn::Module {
  ScalarVelocityHeadImpl(int64_t channels, int64_t hidden);
  torch::Tensor forward(const torch::Tensor& F);  // [B, Cs, N] -> [B, 3, N]
  torch::nn::Linear a{nullptr}, b{nullptr}, out{nullptr};
};
TORCH_MODULE(ScalarVelocityHead);

struct ScalarGripperHeadImpl : torch::nn::Module {
  ScalarGripperHeadImpl(int64_t in, int64_t hidden);
  torch::Tensor forward(const torch::Tensor& x);  // [B, in] -> [B]
  torch::nn::Linear a{nullptr}, b{nullptr}, out{nullptr};
};
TORCH_MODULE(ScalarGripperHead);

// Gaussian point weights w(x, y) = exp(-||x - y||^2 / (2 sigma)) for x [B, N, 3], y [B, E, 3]: [B, E, N].
torch::Tensor gaussian_weights(const torch::Tensor& x, const torch::Tensor& y, double sigma);
// Index of the point nearest to each of y [B, E, 3] in x [B, N, 3]: [B, E], the first on a tie. One pass
// over x per query, with no [B, E, N, 3] difference tensor, and the same indices as the LibTorch formula
// of nearest_point_reference (the same float operations in the same order), which tests and the
// benchmark compare it with.
torch::Tensor nearest_point(const torch::Tensor& x, const torch::Tensor& y);
torch::Tensor nearest_point_reference(const torch::Tensor& x, const torch::Tensor& y);

}  // namespace equivbench::nn
