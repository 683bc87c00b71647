#include "pointnet.h"

namespace equivbench::nn {

TNetImpl::TNetImpl(int64_t dim) : d(dim) {
  c1 = register_module("c1", torch::nn::Conv1d(torch::nn::Conv1dOptions(d, 64, 1)));
  c2 = register_module("c2", torch::nn::Conv1d(torch::nn::Conv1dOptions(64, 128, 1)));
  c3 = register_module("c3", torch::nn::Conv1d(torch::nn::Conv1dOptions(128, 1024, 1)));
  b1 = register_module("b1", torch::nn::BatchNorm1d(64));
  b2 = register_module("b2", torch::nn::BatchNorm1d(128));
  b3 = register_module("b3", torch::nn::BatchNorm1d(1024));
  f1 = register_module("f1", torch::nn::Linear(1024, 512));
  f2 = register_module("f2", torch::nn::Linear(512, 256));
  f3 = register_module("f3", torch::nn::Linear(256, d * d));
  b4 = register_module("b4", torch::nn::BatchNorm1d(512));
  b5 = register_module("b5", torch::nn::BatchNorm1d(256));
  torch::NoGradGuard no_grad;
  f3->weight.zero_();  // starts at the identity
  f3->bias.zero_();
}

torch::Tensor TNetImpl::forward(const torch::Tensor& x) {
  auto h = torch::relu(b1->forward(c1->forward(x)));
  h = torch::relu(b2->forward(c2->forward(h)));
  h = torch::relu(b3->forward(c3->forward(h)));
  h = std::get<0>(h.max(2));
  h = torch::relu(b4->forward(f1->forward(h)));
  h = torch::relu(b5->forward(f2->forward(h)));
  return f3->forward(h).view({-1, d, d}) + torch::eye(d, h.options());
}

PointNetImpl::PointNetImpl(const PointNetConfig& c) : cfg(c) {
  if (c.tnets) {
    input_tnet = register_module("input_tnet", TNet(3));
    feature_tnet = register_module("feature_tnet", TNet(c.a));
  }
  c1 = register_module("c1", torch::nn::Conv1d(torch::nn::Conv1dOptions(3, c.a, 1)));
  c2 = register_module("c2", torch::nn::Conv1d(torch::nn::Conv1dOptions(c.a, c.b, 1)));
  c3 = register_module("c3", torch::nn::Conv1d(torch::nn::Conv1dOptions(c.b, c.global, 1)));
  b1 = register_module("b1", torch::nn::BatchNorm1d(c.a));
  b2 = register_module("b2", torch::nn::BatchNorm1d(c.b));
  b3 = register_module("b3", torch::nn::BatchNorm1d(c.global));
}

torch::Tensor PointNetImpl::forward(const torch::Tensor& points, torch::Tensor* regulariser) {
  auto x = points.transpose(1, 2);  // [B, 3, N]
  if (cfg.tnets) x = torch::bmm(input_tnet->forward(x), x);
  x = torch::relu(b1->forward(c1->forward(x)));
  torch::Tensor reg = torch::zeros({}, x.options());
  if (cfg.tnets) {
    const auto A = feature_tnet->forward(x);
    x = torch::bmm(A, x);
    const auto I = torch::eye(cfg.a, x.options());
    reg = 0.001 * (torch::bmm(A, A.transpose(1, 2)) - I).pow(2).sum({1, 2}).mean();
  }
  x = torch::relu(b2->forward(c2->forward(x)));
  x = b3->forward(c3->forward(x));  // no ReLU before the max
  if (regulariser) *regulariser = reg;
  return std::get<0>(x.max(2));
}

BcHeadImpl::BcHeadImpl(int64_t in, int64_t h1, int64_t h2, int64_t e) : effectors(e) {
  f1 = register_module("f1", torch::nn::Linear(in, h1));
  f2 = register_module("f2", torch::nn::Linear(h1, h2));
  f3 = register_module("f3", torch::nn::Linear(h2, 4 * e));
  b1 = register_module("b1", torch::nn::BatchNorm1d(h1));
  b2 = register_module("b2", torch::nn::BatchNorm1d(h2));
}

torch::Tensor BcHeadImpl::forward(const torch::Tensor& x) {
  auto h = torch::relu(b1->forward(f1->forward(x)));
  h = torch::relu(b2->forward(f2->forward(h)));
  return f3->forward(h).view({-1, effectors, 4});
}

torch::Tensor bc_loss(const torch::Tensor& prediction, const torch::Tensor& actions, double v_ref, double grip_weight) {
  using torch::indexing::Slice;
  const auto v = actions.index({Slice(), Slice(), Slice(0, 3)}) / v_ref;
  const auto g = (actions.index({Slice(), Slice(), 3}) >= 0.5).to(prediction.dtype());
  const auto lv = (prediction.index({Slice(), Slice(), Slice(0, 3)}) - v).pow(2).sum(2).mean();
  const auto lg = (prediction.index({Slice(), Slice(), 3}) - g).pow(2).mean();
  return lv + grip_weight * lg;
}

double world_v_ref(const torch::Tensor& actions) {
  using torch::indexing::Slice;
  const auto v = actions.index({Slice(), Slice(), Slice(0, 3)});
  return std::max(1e-6, std::sqrt(v.pow(2).sum(2).mean().item<double>()));
}

}  // namespace equivbench::nn
