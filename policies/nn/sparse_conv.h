// Sparse 3D convolution on LibTorch, the method of MinkowskiEngine and TorchSparse: a cloud is
// voxelised, occupied voxels are hashed by their integer coordinates, and each convolution is, per
// kernel offset, a gather of the input voxels that have a neighbour at that offset, one GEMM with that
// offset's weights, and a scatter-add into the output voxels. The pairs (input, output) per offset, the
// kernel map, depend only on the coordinates: they are computed once per cloud and stride and reused by
// every layer at that stride. Autograd runs through index_select, mm and index_add, so every layer is
// differentiable in its weights and input features without a hand-written backward.
//
// Coordinates are in units of the finest voxel: a tensor at stride s has every coordinate a multiple of
// s. Three kinds of convolution, as a U-Net needs them:
//  - submanifold (kernel 1, 3 or 5, any stride): outputs exactly at the input voxels, so sparsity does not
//    dilate;
//  - strided (kernel 2, stride 2): outputs at the voxels of the coarser grid that hold an input voxel;
//  - transposed (kernel 2, stride 2): back from a strided conv's outputs to its inputs' voxels.
// A translation of the cloud by a whole multiple of the coarsest stride (in voxels) translates every
// coordinate and leaves every feature unchanged.
#pragma once

#include <cstdint>
#include <vector>

#include <torch/torch.h>

namespace equivbench::nn {

// A batch of sparse voxels: coords [V, 4] int64 (batch index, x, y, z), all multiples of `stride`.
struct SparseCoords {
  torch::Tensor coords;
  int64_t stride = 1;
  int64_t size() const { return coords.size(0); }
};

// Points to voxels. `points` [B, N, 3]; the voxel edge is `voxel_size` in the points' units, or, with
// `relative_to_scale`, that many times each cloud's scale (its RMS distance from its centroid), so that
// a cloud and the same cloud scaled land on the same voxels. Voxels are listed in the order their first
// point appears; `point_voxel` [B * N] is each point's voxel (row-major over batch and point).
struct Voxelised {
  SparseCoords voxels;
  torch::Tensor point_voxel;
};
Voxelised voxelise(const torch::Tensor& points, double voxel_size, bool relative_to_scale = false);

// The mean over each voxel of the features of its points: point_features [B * N, C] -> [V, C].
torch::Tensor voxel_mean(const torch::Tensor& point_features, const torch::Tensor& point_voxel, int64_t voxels);

// Per kernel offset k: the input rows `in[k]` that feed the output rows `out[k]` (int64, equal length).
struct KernelMap {
  int64_t offsets = 0;  // kernel volume: 27 or 8
  std::vector<torch::Tensor> in, out;
  int64_t outputs = 0;  // rows of the output
  int64_t pairs() const;
};

// Submanifold kernel map of a k x k x k kernel (k odd) at the coordinates' stride. Offset (a, b, c) in
// {0, .., k-1}^3, index (a k + b) k + c, pairs an output voxel p with the input voxel
// p + (a - k/2, b - k/2, c - k/2) stride; k = 1 is the identity map of a 1 x 1 x 1 convolution.
KernelMap submanifold_map(const SparseCoords& coords, int64_t kernel = 3);

// Strided 2 x 2 x 2 kernel, stride 2: the coarse voxels (stride 2s) that hold an input voxel, and the map
// from inputs to them; offset k = 4 a + 2 b + c pairs the input p with the coarse voxel p - (a, b, c) s.
struct Downsample {
  SparseCoords coarse;
  KernelMap map;
};
Downsample strided_map(const SparseCoords& fine);

// The transposed convolution's map from a Downsample's coarse voxels back to its fine ones: the same
// pairs with input and output exchanged.
KernelMap transposed_map(const Downsample& down, int64_t fine_voxels);

// One sparse convolution: features [V_in, C_in], weight [offsets, C_in, C_out] -> [map.outputs, C_out].
torch::Tensor sparse_conv(const torch::Tensor& features, const torch::Tensor& weight, const KernelMap& map);

// A sparse convolution layer with its weights (no bias: batch norm follows it in a U-Net).
class SparseConvImpl : public torch::nn::Module {
 public:
  SparseConvImpl(int64_t in_channels, int64_t out_channels, int64_t offsets);
  torch::Tensor forward(const torch::Tensor& features, const KernelMap& map) {
    return sparse_conv(features, weight, map);
  }
  torch::Tensor weight;
};
TORCH_MODULE(SparseConv);

}  // namespace equivbench::nn
