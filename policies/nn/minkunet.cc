#include "minkunet.h"

#include <map>
#include <stdexcept>

namespace equivbench::nn {

UNetLayout unet_layout(const std::string& name, int64_t width_divisor) {
  // MinkowskiEngine's Res16UNet14A, 18A and 34C, blocks and widths as that library defines them
  static const std::map<std::string, UNetLayout> presets = {
      {"res16unet14a", {"res16unet14a", {1, 1, 1, 1, 1, 1, 1, 1}, {32, 64, 128, 256, 128, 128, 96, 96}}},
      {"res16unet18a", {"res16unet18a", {2, 2, 2, 2, 2, 2, 2, 2}, {32, 64, 128, 256, 128, 128, 96, 96}}},
      {"res16unet34c", {"res16unet34c", {2, 3, 4, 6, 2, 2, 2, 2}, {32, 64, 128, 256, 256, 128, 96, 96}}},
  };
  const auto it = presets.find(name);
  if (it == presets.end())
    throw std::invalid_argument("unet layout '" + name + "': expected res16unet14a, res16unet18a or res16unet34c");
  if (width_divisor < 1) throw std::invalid_argument("unet width divisor must be at least 1");
  UNetLayout l = it->second;
  for (auto& p : l.planes) p = std::max<int64_t>(1, p / width_divisor);
  l.init_dim = std::max<int64_t>(1, l.init_dim / width_divisor);
  if (width_divisor > 1) l.name += "/" + std::to_string(width_divisor);
  return l;
}

UNetMaps unet_maps(const SparseCoords& voxels, int64_t conv0_kernel) {
  if (voxels.stride != 1) throw std::invalid_argument("unet_maps: the voxels must be at stride 1");
  UNetMaps m;
  m.coords.push_back(voxels);
  for (int level = 0; level < 4; ++level) {
    m.down.push_back(strided_map(m.coords[level]));
    m.coords.push_back(m.down.back().coarse);
  }
  for (const auto& c : m.coords) {
    m.blocks.push_back(submanifold_map(c, 3));
    m.identities.push_back(submanifold_map(c, 1));
  }
  m.conv0 = conv0_kernel == 3 ? m.blocks[0] : submanifold_map(voxels, conv0_kernel);
  for (int level = 0; level < 4; ++level) m.up.push_back(transposed_map(m.down[level], m.coords[level].size()));
  return m;
}

ConvNormImpl::ConvNormImpl(int64_t in, int64_t out, int64_t offsets, bool relu) : relu_(relu) {
  conv = register_module("conv", SparseConv(in, out, offsets));
  norm = register_module("norm", torch::nn::BatchNorm1d(out));
}

torch::Tensor ConvNormImpl::forward(const torch::Tensor& x, const KernelMap& map) {
  auto y = conv->forward(x, map);
  // one voxel has no batch statistics (a small cloud at stride 16): normalise it with the running ones
  if (is_training() && y.size(0) < 2)
    y = torch::batch_norm(y, norm->weight, norm->bias, norm->running_mean, norm->running_var, false, 0.0,
                          norm->options.eps(), false);
  else
    y = norm->forward(y);
  return relu_ ? torch::relu(y) : y;
}

SparseBasicBlockImpl::SparseBasicBlockImpl(int64_t in, int64_t out) {
  first = register_module("first", ConvNorm(in, out, 27));
  second = register_module("second", ConvNorm(out, out, 27, false));
  if (in != out) shortcut = register_module("shortcut", ConvNorm(in, out, 1, false));
}

torch::Tensor SparseBasicBlockImpl::forward(const torch::Tensor& x, const KernelMap& map, const KernelMap& identity) {
  const auto y = second->forward(first->forward(x, map), map);
  return torch::relu(y + (shortcut ? shortcut->forward(x, identity) : x));
}

MinkUNetImpl::MinkUNetImpl(int64_t in_channels, int64_t out_channels, const UNetLayout& layout) : layout_(layout) {
  const auto& P = layout.planes;
  conv0 = register_module(
      "conv0", ConvNorm(in_channels, layout.init_dim, layout.conv0_kernel * layout.conv0_kernel * layout.conv0_kernel));
  int64_t inplanes = layout.init_dim;
  blocks.resize(8);
  auto make_stage = [&](int s) {
    for (int64_t b = 0; b < layout.blocks[s]; ++b) {
      blocks[s].push_back(
          register_module("block" + std::to_string(s + 1) + "_" + std::to_string(b), SparseBasicBlock(inplanes, P[s])));
      inplanes = P[s];
    }
  };
  for (int s = 0; s < 4; ++s) {
    down.push_back(register_module("down" + std::to_string(s + 1), ConvNorm(inplanes, inplanes, 8)));
    make_stage(s);
  }
  // each way up is concatenated with the encoder's output at its stride
  const int64_t skip[4] = {P[2], P[1], P[0], layout.init_dim};
  for (int s = 4; s < 8; ++s) {
    up.push_back(register_module("up" + std::to_string(s - 3), ConvNorm(inplanes, P[s], 8)));
    inplanes = P[s] + skip[s - 4];
    make_stage(s);
  }
  final_conv = register_module("final", SparseConv(inplanes, out_channels, 1));
  final_bias = register_parameter("final_bias", torch::zeros({out_channels}));
}

torch::Tensor MinkUNetImpl::run_blocks(int stage, torch::Tensor x, const UNetMaps& maps, int level) {
  for (auto& b : blocks[stage]) x = b->forward(x, maps.blocks[level], maps.identities[level]);
  return x;
}

torch::Tensor MinkUNetImpl::forward(const torch::Tensor& voxel_features, const UNetMaps& maps) {
  std::vector<torch::Tensor> skips = {conv0->forward(voxel_features, maps.conv0)};  // [level]
  torch::Tensor h = skips[0];
  for (int s = 0; s < 4; ++s) {
    h = run_blocks(s, down[s]->forward(h, maps.down[s].map), maps, s + 1);
    skips.push_back(h);
  }
  for (int s = 4; s < 8; ++s) {
    const int level = 7 - s;  // 3, 2, 1, 0
    h = torch::cat({up[s - 4]->forward(h, maps.up[level]), skips[level]}, 1);
    h = run_blocks(s, h, maps, level);
  }
  return final_conv->forward(h, maps.identities[0]) + final_bias;
}

VoxelUNetImpl::VoxelUNetImpl(const UNetLayout& layout, int64_t channels, double voxel, bool relative)
    : channels_(channels), voxel_(voxel), relative_(relative) {
  if (!(voxel > 0)) throw std::invalid_argument("voxel unet: the voxel size must be positive");
  unet = register_module("unet", MinkUNet(1, channels, layout));
}

torch::Tensor VoxelUNetImpl::forward(const torch::Tensor& points) {
  const auto v = voxelise(points, voxel_, relative_);
  const auto maps = unet_maps(v.voxels, unet->layout().conv0_kernel);
  const auto features = unet->forward(torch::ones({v.voxels.size(), 1}, points.options()), maps);
  return features.index_select(0, v.point_voxel).view({points.size(0), points.size(1), channels_});
}

int64_t MinkUNetImpl::parameter_count() const {
  int64_t n = 0;
  for (const auto& p : parameters()) n += p.numel();
  return n;
}

}  // namespace equivbench::nn
