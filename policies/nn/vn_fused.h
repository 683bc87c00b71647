// Fused Vector-Neuron kernels: the same functions as the LibTorch layers of vn.h, computed tile by tile
// so that no per-edge tensor is ever materialised, with hand-written backward passes that recompute
// what they need. Selected process-wide by the equivact parameter `nn.kernels`: its default is the
// reference path, and policies/methods.yaml chooses the fused one for the paper profile (the rounding
// differs, so the choice is part of every cell's key).
#pragma once

#include <torch/torch.h>

namespace equivbench::nn {

enum class VNKernels { reference, fused };
void set_vn_kernels(VNKernels kernels);
VNKernels vn_kernels();

// VNEdgeInput's forward: mean over the K neighbours of VN-LeakyReLU(U, alpha)(W e_ij), with the edge
// channels e_ij = (x_hat_i x x_j, x_j - x_i, x_i). x [B, N, 3], idx [B, N, K], W [H, 3], U [H, H] ->
// [B, H, 3, N]. Differentiable in W and U (x is data: no gradient flows to it).
torch::Tensor fused_edge_layer(const torch::Tensor& x, const torch::Tensor& idx, const torch::Tensor& W,
                               const torch::Tensor& U, double alpha);

// VNLeakyReLU's nonlinearity after its direction product: q + (LeakyReLU(a) - a) k_hat with k_hat = k / |k|
// and a = <q, k_hat>, for q and k [B, C, 3, M] (M any trailing size). One pass over memory forward and one
// backward (the reference takes about ten); differentiable in q and k, so the products around it stay
// LibTorch's.
torch::Tensor fused_vn_leaky_relu(const torch::Tensor& q, const torch::Tensor& k, double alpha);

}  // namespace equivbench::nn
