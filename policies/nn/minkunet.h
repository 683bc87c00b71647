// The Res16UNet family of MinkowskiEngine (Choy et al., CVPR 2019), PointContrast's backbone, on the sparse
// convolutions of sparse_conv.h. Four strided convolutions take the voxels from stride 1 to 16, residual
// blocks of submanifold 3 x 3 x 3 convolutions work at each stride, and four transposed convolutions come
// back up, each concatenated with the encoder's output at its stride; a final 1 x 1 x 1 convolution gives
// the per-voxel features. Each convolution but the last is followed by batch norm, and by ReLU except
// where a residual sum comes first, as in MinkowskiEngine.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "sparse_conv.h"

namespace equivbench::nn {

// Blocks and widths of the eight stages (four down, four up), as MinkowskiEngine names them.
struct UNetLayout {
  std::string name;
  std::array<int64_t, 8> blocks{}, planes{};
  int64_t init_dim = 32;
  int64_t conv0_kernel = 3;  // the first convolution's kernel (PointContrast: conv1_kernel_size 3)
};

// "res16unet14a", "res16unet18a", "res16unet34c" (PointContrast's), each width divided by `width_divisor`
// (the quick and smoke profiles' smaller members of the family); throws std::invalid_argument otherwise.
UNetLayout unet_layout(const std::string& name, int64_t width_divisor = 1);

// Every kernel map one batch of voxels needs, built once and read by every layer: the coordinates at
// strides 1, 2, 4, 8 and 16, the submanifold map at each, the first convolution's, and the strided and
// transposed maps between neighbouring strides.
struct UNetMaps {
  std::vector<SparseCoords> coords;   // [level] at stride 2^level, level 0..4
  std::vector<KernelMap> blocks;      // [level] submanifold 3 x 3 x 3
  std::vector<KernelMap> identities;  // [level] 1 x 1 x 1 (shortcuts, the final convolution)
  KernelMap conv0;                    // the first convolution's, at stride 1
  std::vector<Downsample> down;       // [level]: level -> level + 1
  std::vector<KernelMap> up;          // [level]: level + 1 -> level
};
UNetMaps unet_maps(const SparseCoords& voxels, int64_t conv0_kernel = 3);

// A sparse convolution, its batch norm and (unless `relu` is false) ReLU.
class ConvNormImpl : public torch::nn::Module {
 public:
  ConvNormImpl(int64_t in, int64_t out, int64_t offsets, bool relu = true);
  torch::Tensor forward(const torch::Tensor& x, const KernelMap& map);

 private:
  SparseConv conv{nullptr};
  torch::nn::BatchNorm1d norm{nullptr};
  bool relu_;
};
TORCH_MODULE(ConvNorm);

// MinkowskiEngine's BasicBlock: two 3 x 3 x 3 convolutions with batch norm, and a shortcut (a 1 x 1 x 1
// convolution and batch norm when the width changes), added before the last ReLU.
class SparseBasicBlockImpl : public torch::nn::Module {
 public:
  SparseBasicBlockImpl(int64_t in, int64_t out);
  torch::Tensor forward(const torch::Tensor& x, const KernelMap& map, const KernelMap& identity);

 private:
  ConvNorm first{nullptr}, second{nullptr}, shortcut{nullptr};
};
TORCH_MODULE(SparseBasicBlock);

class MinkUNetImpl : public torch::nn::Module {
 public:
  MinkUNetImpl(int64_t in_channels, int64_t out_channels, const UNetLayout& layout);
  // voxel features [V, in_channels] at maps.coords[0] -> [V, out_channels]
  torch::Tensor forward(const torch::Tensor& voxel_features, const UNetMaps& maps);
  const UNetLayout& layout() const { return layout_; }
  int64_t parameter_count() const;

 private:
  torch::Tensor run_blocks(int stage, torch::Tensor x, const UNetMaps& maps, int level);
  UNetLayout layout_;
  ConvNorm conv0{nullptr};
  std::vector<ConvNorm> down, up;                     // [4]
  std::vector<std::vector<SparseBasicBlock>> blocks;  // [8][blocks]
  SparseConv final_conv{nullptr};
  torch::Tensor final_bias;
};
TORCH_MODULE(MinkUNet);

// A U-Net on point clouds, as PointContrast uses one: the points are voxelised (`voxel` metres, or that
// many times each cloud's RMS radius with `relative`), every occupied voxel gets the input feature 1 (the
// clouds carry no colour, so the network sees occupancy alone), and each point gets its voxel's output
// features. Translation by whole coarsest voxels leaves the features unchanged; rotation and scale do not.
class VoxelUNetImpl : public torch::nn::Module {
 public:
  VoxelUNetImpl(const UNetLayout& layout, int64_t channels, double voxel, bool relative);
  // points [B, N, 3] -> per-point features [B, N, channels]
  torch::Tensor forward(const torch::Tensor& points);

 private:
  MinkUNet unet{nullptr};
  int64_t channels_;
  double voxel_;
  bool relative_;
};
TORCH_MODULE(VoxelUNet);

}  // namespace equivbench::nn
