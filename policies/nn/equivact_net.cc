#include "equivact_net.h"

#include <vector>

namespace equivbench::nn::equivact {

namespace {

// The order of the end-effector offsets in end-effector e's velocity input: its own first, then the others.
std::vector<int64_t> offset_order(int64_t e, int64_t E) {
  std::vector<int64_t> order{e};
  for (int64_t o = 0; o < E; ++o)
    if (o != e) order.push_back(o);
  return order;
}

}  // namespace

Features encode(Encoder& enc, const torch::Tensor& cloud) {
  Features f;
  f.world = cloud;
  f.c = cloud.mean(1);
  const auto centred = cloud - f.c.unsqueeze(1);
  f.s = torch::clamp_min(safe_norm(centred, 2, false).mean(1), 1e-8);
  if (enc.scalar) {
    auto z = enc.twin->forward(cloud);
    f.local = z.F;
    f.global = z.global;
    f.x = centred / f.s.view({-1, 1, 1});  // for the Gaussian weights and nearest points only
  } else {
    auto z = enc.vn->forward(cloud);
    f.local = z.V;
    f.global = z.R;
    f.x = z.x_norm;
  }
  return f;
}

torch::Tensor velocity_input(const PolicyNet& net, const Features& f, const torch::Tensor& y, int64_t e,
                             const torch::Tensor& pts) {
  const bool scalar = net.encoder->scalar;
  const auto& frame_x = scalar ? f.world : f.x;  // [B, N, 3]
  const int64_t B = frame_x.size(0), E = y.size(1);
  torch::Tensor local = f.local, x = frame_x;
  if (pts.defined()) {
    const auto batch = torch::arange(B).unsqueeze(1).expand_as(pts);
    x = frame_x.index({batch, pts});  // [B, P, 3]
    if (net.head.velocity_local)
      local = scalar ? f.local.permute({0, 2, 1}).index({batch, pts}).permute({0, 2, 1})         // [B, C, P]
                     : f.local.permute({0, 3, 1, 2}).index({batch, pts}).permute({0, 2, 3, 1});  // [B, C, 3, P]
  }
  const int64_t P = x.size(1);
  std::vector<torch::Tensor> parts;
  if (net.head.velocity_local) parts.push_back(local);
  // a [B, 3, P] field as one vector channel (VN) or three scalar channels (twin)
  auto channel = [&](const torch::Tensor& v) { return scalar ? v : v.unsqueeze(1); };
  if (net.head.velocity_eef) {
    for (int64_t o : offset_order(e, E)) parts.push_back(channel((y.select(1, o).unsqueeze(1) - x).permute({0, 2, 1})));
    if (net.head.velocity_position) parts.push_back(channel(y.select(1, e).unsqueeze(2).expand({B, 3, P})));
  }
  if (net.head.velocity_global) {
    parts.push_back(scalar ? f.global.unsqueeze(2).expand({B, f.global.size(1), P})
                           : f.global.unsqueeze(3).expand({B, f.global.size(1), 3, P}));
  }
  return torch::cat(parts, 1);
}

HeadOutput heads(PolicyNet& net, const Features& f, const torch::Tensor& ee_world, bool full_map) {
  HeadOutput out;
  const int64_t B = ee_world.size(0), E = ee_world.size(1);
  const bool scalar = net.encoder->scalar;
  const auto y = (ee_world - f.c.unsqueeze(1)) / f.s.view({-1, 1, 1});  // normalised [B, E, 3]
  out.nearest = nearest_point(f.x, y);                                  // [B, E], SIM(3)-invariant
  const auto batch = torch::arange(B).unsqueeze(1).expand({B, E});
  const auto y_head = scalar ? ee_world : y;  // end-effectors in the frame of the head
  auto run_velocity = [&](const torch::Tensor& in) { return scalar ? net.svel->forward(in) : net.vvel->forward(in); };
  if (full_map) {
    std::vector<torch::Tensor> maps;
    if (net.head.velocity_eef) {
      for (int64_t e = 0; e < E; ++e) maps.push_back(run_velocity(velocity_input(net, f, y_head, e, {})));
      out.map = torch::stack(maps, 1);  // [B, E, 3, N]
    } else {
      const auto map = run_velocity(velocity_input(net, f, y_head, 0, {}));
      out.map = map.unsqueeze(1).expand({B, E, 3, map.size(2)});
    }
    const auto k = out.nearest.unsqueeze(2).unsqueeze(3).expand({B, E, 3, 1});
    out.velocity = out.map.gather(3, k).squeeze(3);  // [B, E, 3]
  } else {
    std::vector<torch::Tensor> v;
    for (int64_t e = 0; e < E; ++e)
      v.push_back(run_velocity(velocity_input(net, f, y_head, e, out.nearest.select(1, e).unsqueeze(1))).squeeze(2));
    out.velocity = torch::stack(v, 1);  // [B, E, 3]
  }
  if (scalar) {
    const auto Fk = f.local.permute({0, 2, 1}).index({batch, out.nearest});  // [B, E, C]
    const auto xk = f.world.index({batch, out.nearest});                     // [B, E, 3]
    const auto g = f.global.unsqueeze(1).expand({B, E, f.global.size(1)});
    std::vector<torch::Tensor> parts{Fk, g};
    if (net.head.grip_eef) parts.insert(parts.end(), {ee_world, ee_world - xk});
    out.gripper = net.sgrip->forward(torch::cat(parts, 2).reshape({B * E, -1})).reshape({B, E});
  } else {
    const auto Vk = f.local.permute({0, 3, 1, 2}).index({batch, out.nearest});  // [B, E, C, 3]
    const auto R = f.global.unsqueeze(1).expand({B, E, f.global.size(1), 3});
    const auto xk = f.x.index({batch, out.nearest});
    std::vector<torch::Tensor> parts{Vk, R};
    if (net.head.grip_eef) parts.insert(parts.end(), {y.unsqueeze(2), (y - xk).unsqueeze(2)});
    out.gripper = net.vgrip->forward(torch::cat(parts, 2).reshape({B * E, -1, 3})).reshape({B, E});
  }
  return out;
}

torch::Tensor bc_loss(const HeadOutput& out, const Features& f, const torch::Tensor& ee_world,
                      const torch::Tensor& target, const torch::Tensor& grip_target, double sigma, double grip_weight) {
  const auto y = (ee_world - f.c.unsqueeze(1)) / f.s.view({-1, 1, 1});
  const auto w = gaussian_weights(f.x, y, sigma);   // [B, E, N]
  const auto diff = out.map - target.unsqueeze(3);  // [B, E, 3, N]
  const auto l_vel = (w * (diff * diff).sum(2)).sum(1).mean(1).mean();
  const auto l_grip = ((out.gripper - grip_target).pow(2)).mean();
  return l_vel + grip_weight * l_grip;
}

}  // namespace equivbench::nn::equivact
