// PointNet and the behaviour-cloning head of the baselines (docs/design/networks.md 7.3), and the BC loss they
// share: MSE on world velocity / v_ref plus 0.05 MSE on the gripper command.
#pragma once

#include <torch/torch.h>

namespace equivbench::nn {

struct PointNetConfig {
  int64_t a = 32, b = 64, global = 256;  // trunk widths; "small" (CPU) by default
  bool tnets = false;
};

// A T-Net: shared MLP d -> 64 -> 128 -> 1024 (BN, ReLU), max over N, FC 512 -> 256 -> d*d, + identity.
struct TNetImpl : torch::nn::Module {
  explicit TNetImpl(int64_t d);
  torch::Tensor forward(const torch::Tensor& x);  // [B, d, N] -> [B, d, d]
  int64_t d;
  torch::nn::Conv1d c1{nullptr}, c2{nullptr}, c3{nullptr};
  torch::nn::BatchNorm1d b1{nullptr}, b2{nullptr}, b3{nullptr}, b4{nullptr}, b5{nullptr};
  torch::nn::Linear f1{nullptr}, f2{nullptr}, f3{nullptr};
};
TORCH_MODULE(TNet);

// World xyz [B, N, 3] -> global feature [B, G]; `regulariser` gets 0.001 ||A A^T - I||^2 of the
// feature T-Net (0 without T-Nets).
struct PointNetImpl : torch::nn::Module {
  explicit PointNetImpl(const PointNetConfig& cfg);
  torch::Tensor forward(const torch::Tensor& points, torch::Tensor* regulariser = nullptr);
  PointNetConfig cfg;
  TNet input_tnet{nullptr}, feature_tnet{nullptr};
  torch::nn::Conv1d c1{nullptr}, c2{nullptr}, c3{nullptr};
  torch::nn::BatchNorm1d b1{nullptr}, b2{nullptr}, b3{nullptr};
};
TORCH_MODULE(PointNet);

// concat(feature, proprio) -> FC h1 (BN, ReLU) -> FC h2 (BN, ReLU) -> E x (3 + 1).
struct BcHeadImpl : torch::nn::Module {
  BcHeadImpl(int64_t in, int64_t h1, int64_t h2, int64_t effectors);
  torch::Tensor forward(const torch::Tensor& x);  // [B, in] -> [B, E, 4]
  int64_t effectors;
  torch::nn::Linear f1{nullptr}, f2{nullptr}, f3{nullptr};
  torch::nn::BatchNorm1d b1{nullptr}, b2{nullptr};
};
TORCH_MODULE(BcHead);

// The BC loss on predictions [B, E, 4] against demo actions [B, E, 4]: velocities divided by v_ref,
// gripper targets thresholded at 0.5.
torch::Tensor bc_loss(const torch::Tensor& prediction, const torch::Tensor& actions, double v_ref, double grip_weight);
// RMS speed of the demonstrated velocities (m/s).
double world_v_ref(const torch::Tensor& actions);

}  // namespace equivbench::nn
