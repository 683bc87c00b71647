#include "vn.h"

#include "vn_fused.h"

#include <ATen/AccumulateType.h>
#include <ATen/CPUGeneratorImpl.h>
#include <ATen/Parallel.h>

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>
#include <vector>

namespace equivbench::nn {

namespace F = torch::nn::functional;

torch::Tensor safe_norm(const torch::Tensor& x, int64_t dim, bool keepdim) {
  return torch::sqrt(torch::clamp_min((x * x).sum(dim, keepdim), kEps * kEps));
}

torch::Tensor safe_normalize(const torch::Tensor& x, int64_t dim) { return x / safe_norm(x, dim, true); }

__attribute__((target("avx2,fma"))) void mm_k3_fma(const float* __restrict__ a, const float* __restrict__ b,
                                                   float* __restrict__ c, int64_t m, int64_t n) {
  for (int64_t i = 0; i < m; ++i) {
    const float a0 = a[3 * i], a1 = a[3 * i + 1], a2 = a[3 * i + 2];
    float* ci = c + i * n;
    for (int64_t j = 0; j < n; ++j)
      ci[j] = __builtin_fmaf(a2, b[2 * n + j], __builtin_fmaf(a1, b[n + j], __builtin_fmaf(a0, b[j], 0.0f)));
  }
}

namespace {

// Squared distances [B, N, N] from one batched product; d_ii = -1 makes each point its own first neighbour.
torch::Tensor knn_distances(const torch::Tensor& x) {
  torch::NoGradGuard no_grad;  // only indices leave knn
  const auto sq = (x * x).sum(-1);
  auto d = sq.unsqueeze(2) + sq.unsqueeze(1) - 2 * torch::bmm(x, x.transpose(1, 2));
  d.diagonal(0, 1, 2).fill_(-1);
  return d;
}

// LibTorch's CPU topk of one row (smallest first, NaN as the largest value, values compared in the
// accumulate type), step for step as LibTorch's topk_impl_loop does it: where values tie, which
// index comes first is what its std::nth_element or std::partial_sort makes of the row, so only the same
// calls on the same sequence reproduce it.
template <typename T>
void topk_row_as_libtorch(const T* row, int64_t n, int64_t k,
                          std::vector<std::pair<at::acc_type<T, false>, int64_t>>& queue, int64_t* out) {
  using Elem = std::pair<at::acc_type<T, false>, int64_t>;
  queue.resize(n);
  for (int64_t j = 0; j < n; ++j) queue[j] = {row[j], j};
  const auto smaller = [](const Elem& a, const Elem& b) {
    return (!std::isnan(a.first) && std::isnan(b.first)) || (a.first < b.first);
  };
  if (k * 64 <= n) {
    std::partial_sort(queue.begin(), queue.begin() + k, queue.end(), smaller);
  } else {
    std::nth_element(queue.begin(), queue.begin() + k - 1, queue.end(), smaller);
    std::sort(queue.begin(), queue.begin() + k - 1, smaller);  // k - 1, as LibTorch sorts
  }
  for (int64_t j = 0; j < k; ++j) out[j] = queue[j].second;
}

// The k smallest of a row in one pass: the first k sorted, then each later value below the k-th inserted
// (a block of 16 is skipped at once when none is below it, which is most blocks once the buffer holds
// near neighbours). When the k values are distinct and no other value equals the k-th, the sorted answer
// is unique, so it is topk's; otherwise (ties, NaN among the first k, fewer than k values) it returns
// false and the row goes through topk_row_as_libtorch. A NaN after the first k is never below the k-th,
// as topk ranks NaN last.
template <typename T>
bool smallest_k_if_unique(const T* __restrict__ row, int64_t n, int64_t k, T* __restrict__ vals,
                          int64_t* __restrict__ out) {
  if (n < k) return false;
  const auto insert = [&](int64_t p, T v, int64_t j) {
    for (; p > 0 && vals[p - 1] > v; --p) {
      vals[p] = vals[p - 1];
      out[p] = out[p - 1];
    }
    vals[p] = v;
    out[p] = j;
  };
  for (int64_t j = 0; j < k; ++j) {
    if (std::isnan(row[j])) return false;
    insert(j, row[j], j);
  }
  constexpr int64_t kBlock = 16;
  int64_t j = k;
  for (; j + kBlock <= n; j += kBlock) {
    const T kth = vals[k - 1];
    int below = 0;
    for (int64_t i = 0; i < kBlock; ++i) below += row[j + i] < kth;
    if (!below) continue;
    for (int64_t i = j; i < j + kBlock; ++i)
      if (row[i] < vals[k - 1]) insert(k - 1, row[i], i);
  }
  for (; j < n; ++j)
    if (row[j] < vals[k - 1]) insert(k - 1, row[j], j);
  for (int64_t i = 1; i < k; ++i)
    if (!(vals[i - 1] < vals[i])) return false;
  int64_t at_most_kth = 0;
  for (int64_t i = 0; i < n; ++i) at_most_kth += row[i] <= vals[k - 1];
  return at_most_kth == k;
}

// One row of knn_distances without the [B, N, N] tensor: d_j = (|x_i|^2 + |x_j|^2) - 2 <x_i, x_j> in the
// operations LibTorch and OpenBLAS use for it (the squared norms as LibTorch sums them, passed in; the
// inner product by mm_k3_fma; doubling is exact), so the distances are the same floats and the neighbours
// the same indices. soa is one cloud's coordinates [3, n], sq its squared norms.
__attribute__((target("avx2"))) void knn_distance_row(const float* soa, const float* sq, int64_t n, int64_t i,
                                                      float* d) {
  const float xi[3] = {soa[i], soa[n + i], soa[2 * n + i]};
  mm_k3_fma(xi, soa, d, 1, n);
  for (int64_t j = 0; j < n; ++j) d[j] = (sq[i] + sq[j]) - 2.0f * d[j];
  d[i] = -1;
}

// The k smallest of a row of floats (n >= k), as smallest_k_if_unique answers (false where the answer is
// not unique or a value is NaN), by a bound instead of a running insertion. The row is split into groups
// (32 strided ones, j mod 32, whose minima are four eight-wide vertical minimums, and one group per
// element of the tail); the k-th smallest of the groups' minima is at least the k-th smallest value (k
// values are at or below it), so the k smallest are among the values at or below it, a dozen or so of
// hundreds, gathered from comparison masks and sorted by insertion. Every value equal to the k-th is
// among them, so the k-th is unique exactly when the next gathered value is larger.
__attribute__((target("avx2,fma"))) bool smallest_k_by_bound(const float* __restrict__ d, int64_t n, int64_t k,
                                                             std::vector<std::pair<float, int64_t>>& cand,
                                                             std::vector<float>& minima, int64_t* __restrict__ out) {
  constexpr int64_t kLanes = 8, kVectors = 4, kStride = kLanes * kVectors;
  const int64_t strided = n / kStride * kStride;
  __m256 lo[kVectors], unordered = _mm256_setzero_ps();
  for (int64_t v = 0; v < kVectors; ++v) lo[v] = _mm256_set1_ps(std::numeric_limits<float>::infinity());
  for (int64_t j = 0; j < strided; j += kStride)
    for (int64_t v = 0; v < kVectors; ++v) {
      const __m256 x = _mm256_loadu_ps(d + j + v * kLanes);
      lo[v] = _mm256_min_ps(lo[v], x);
      unordered = _mm256_or_ps(unordered, _mm256_cmp_ps(x, x, _CMP_UNORD_Q));
    }
  bool nan = _mm256_movemask_ps(unordered) != 0;
  float bound;
  if (strided == n && k <= kStride) {
    // the k-th smallest of the 32 minima without branches: the largest minimum with fewer than k below it
    __m256i below[kVectors];
    for (int64_t v = 0; v < kVectors; ++v) below[v] = _mm256_setzero_si256();
    alignas(32) float m[kStride];
    for (int64_t v = 0; v < kVectors; ++v) _mm256_store_ps(m + v * kLanes, lo[v]);
    for (int64_t j = 0; j < kStride; ++j) {
      const __m256 mj = _mm256_set1_ps(m[j]);
      for (int64_t v = 0; v < kVectors; ++v)  // a true comparison is -1 as an integer
        below[v] = _mm256_sub_epi32(below[v], _mm256_castps_si256(_mm256_cmp_ps(mj, lo[v], _CMP_LT_OQ)));
    }
    const __m256i kk = _mm256_set1_epi32(static_cast<int>(k));
    __m256 best = _mm256_set1_ps(-std::numeric_limits<float>::infinity());
    for (int64_t v = 0; v < kVectors; ++v)
      best = _mm256_max_ps(best, _mm256_blendv_ps(best, lo[v], _mm256_castsi256_ps(_mm256_cmpgt_epi32(kk, below[v]))));
    alignas(32) float b8[kLanes];
    _mm256_store_ps(b8, best);
    bound = *std::max_element(b8, b8 + kLanes);
  } else {
    minima.resize(strided ? kStride : 0);
    for (int64_t v = 0; v < (strided ? kVectors : 0); ++v) _mm256_storeu_ps(minima.data() + v * kLanes, lo[v]);
    for (int64_t j = strided; j < n; ++j) {
      nan |= d[j] != d[j];
      minima.push_back(d[j]);
    }
    if (nan || static_cast<int64_t>(minima.size()) < k) return false;  // fewer groups than k: no bound
    std::nth_element(minima.begin(), minima.begin() + (k - 1), minima.end());
    bound = minima[k - 1];
  }
  if (nan) return false;
  cand.clear();
  const __m256 vb = _mm256_set1_ps(bound);
  int64_t j = 0;
  for (; j + 8 <= n; j += 8) {
    unsigned mask = static_cast<unsigned>(_mm256_movemask_ps(_mm256_cmp_ps(_mm256_loadu_ps(d + j), vb, _CMP_LE_OQ)));
    for (; mask; mask &= mask - 1) {
      const int64_t at = j + __builtin_ctz(mask);
      cand.emplace_back(d[at], at);
    }
  }
  for (; j < n; ++j)
    if (d[j] <= bound) cand.emplace_back(d[j], j);
  if (static_cast<int64_t>(cand.size()) < k) return false;
  for (size_t a = 1; a < cand.size(); ++a)  // by value; gathered in index order, so stable in index
    for (size_t b = a; b > 0 && cand[b - 1].first > cand[b].first; --b) std::swap(cand[b - 1], cand[b]);
  for (int64_t i = 1; i < k; ++i)
    if (!(cand[i - 1].first < cand[i].first)) return false;
  if (static_cast<int64_t>(cand.size()) > k && !(cand[k - 1].first < cand[k].first)) return false;
  for (int64_t i = 0; i < k; ++i) out[i] = cand[i].second;
  return true;
}

// Whether knn_distance_row gives knn_distances' floats on this machine: the CPU has FMA and OpenBLAS's
// product agrees bit for bit on a probe cloud of varied magnitudes (a BLAS without an FMA kernel, or one
// that sums in another order, fails it), checked once per process.
bool fma_distances_match_blas() {
  static const bool match = [] {
    if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) return false;
    const int64_t n = 96;
    auto gen = at::make_generator<at::CPUGeneratorImpl>(20261222);  // not the global generator
    const auto x = (torch::randn({2, n, 3}, gen) * torch::exp(2 * torch::randn({2, n, 1}, gen))).contiguous();
    const auto expected = knn_distances(x);
    const auto sq = (x * x).sum(-1).contiguous();
    const auto soa = x.permute({0, 2, 1}).contiguous();  // [B, 3, N]
    std::vector<float> row(n);
    for (int64_t b = 0; b < 2; ++b) {
      const float* c = soa.data_ptr<float>() + b * 3 * n;
      for (int64_t i = 0; i < n; ++i) {
        knn_distance_row(c, sq.data_ptr<float>() + b * n, n, i, row.data());
        if (std::memcmp(row.data(), expected[b][i].data_ptr<float>(), n * sizeof(float)) != 0) return false;
      }
    }
    return true;
  }();
  return match;
}

}  // namespace

torch::Tensor knn_reference(const torch::Tensor& x, int64_t k) {
  return std::get<1>(knn_distances(x).topk(std::min(k, x.size(1)), -1, /*largest=*/false, /*sorted=*/true));
}

torch::Tensor knn(const torch::Tensor& x, int64_t k) {
  // each insertion shifts up to k entries: for a large k topk's nth_element is the better selection
  const bool supported = x.dim() == 3 && x.size(1) > 0 && k > 0 && k <= 64 && x.device().is_cpu() &&
                         (x.scalar_type() == torch::kFloat || x.scalar_type() == torch::kDouble);
  if (!supported) return knn_reference(x, k);
  const int64_t B = x.size(0), N = x.size(1), K = std::min(k, N);
  auto idx = torch::empty({B, N, K}, torch::kLong);
  if (x.scalar_type() == torch::kFloat && fma_distances_match_blas()) {
    // each row's distances computed where they are selected: no [B, N, N] tensor, no thin GEMM
    torch::NoGradGuard no_grad;
    const auto xc = x.contiguous();
    const auto sq = (xc * xc).sum(-1).contiguous();
    const auto soa = xc.permute({0, 2, 1}).contiguous();  // [B, 3, N]
    const float *c = soa.data_ptr<float>(), *s = sq.data_ptr<float>();
    auto* out = idx.data_ptr<int64_t>();
    at::parallel_for(0, B * N, 64, [&](int64_t begin, int64_t end) {
      std::vector<float> row(N), minima;
      std::vector<std::pair<float, int64_t>> cand;
      std::vector<std::pair<at::acc_type<float, false>, int64_t>> queue;
      for (int64_t r = begin; r < end; ++r) {
        const int64_t b = r / N;
        knn_distance_row(c + b * 3 * N, s + b * N, N, r % N, row.data());
        if (!smallest_k_by_bound(row.data(), N, K, cand, minima, out + r * K))
          topk_row_as_libtorch(row.data(), N, K, queue, out + r * K);
      }
    });
    return idx;
  }
  const auto d = knn_distances(x).contiguous();
  AT_DISPATCH_FLOATING_TYPES(d.scalar_type(), "knn", [&] {
    const auto* dp = d.data_ptr<scalar_t>();
    auto* out = idx.data_ptr<int64_t>();
    // rows of 256 distances take about a microsecond each: blocks of 64 rows per task
    at::parallel_for(0, B * N, 64, [&](int64_t begin, int64_t end) {
      std::vector<scalar_t> vals(K);
      std::vector<std::pair<at::acc_type<scalar_t, false>, int64_t>> queue;
      for (int64_t r = begin; r < end; ++r) {
        const scalar_t* row = dp + r * N;
        if (!smallest_k_if_unique(row, N, K, vals.data(), out + r * K))
          topk_row_as_libtorch(row, N, K, queue, out + r * K);
      }
    });
  });
  return idx;
}

torch::Tensor gather_neighbours(const torch::Tensor& points, const torch::Tensor& idx) {
  const int64_t B = points.size(0), N = idx.size(1), K = idx.size(2), D = points.size(2);
  auto flat = idx.reshape({B, N * K, 1}).expand({B, N * K, D});
  return points.gather(1, flat).reshape({B, N, K, D});
}

torch::Tensor vn_weight(int64_t out, int64_t in) {
  const double bound = 1.0 / std::sqrt(static_cast<double>(in));
  return torch::empty({out, in}).uniform_(-bound, bound);
}

namespace {
// W [Cout, Cin] times every column of x [B, Cin, ...]: channels mix, xyz and points never do. One bmm
// against W broadcast over the batch; torch::matmul(W, x) folds a 2-D by 3-D product as (x^T W^T)^T,
// which copies the activations into and out of the transposed layout in the forward and backward passes.
torch::Tensor mix_channels(const torch::Tensor& w, const torch::Tensor& x) {
  auto sizes = x.sizes().vec();
  const auto flat = x.reshape({sizes[0], sizes[1], -1});
  const auto wb = w.to(x.dtype()).expand({sizes[0], w.size(0), w.size(1)});
  sizes[1] = w.size(0);
  return torch::bmm(wb, flat).view(sizes);
}
}  // namespace

VNLinearImpl::VNLinearImpl(int64_t in, int64_t out) { weight = register_parameter("weight", vn_weight(out, in)); }

torch::Tensor VNLinearImpl::forward(const torch::Tensor& x) { return mix_channels(weight, x); }

VNLeakyReLUImpl::VNLeakyReLUImpl(int64_t channels, double a, bool share) : alpha(a) {
  direction = register_parameter("direction", vn_weight(share ? 1 : channels, channels));
}

torch::Tensor VNLeakyReLUImpl::forward(const torch::Tensor& q) {
  const auto k = mix_channels(direction, q);
  // a shared direction (one row of U) broadcasts over the channels, which the fused kernel does not
  if (vn_kernels() == VNKernels::fused && k.size(1) == q.size(1)) return fused_vn_leaky_relu(q, k, alpha);
  const auto k_hat = safe_normalize(k, 2);
  const auto a = (q * k_hat).sum(2, true);
  return q + (F::leaky_relu(a, F::LeakyReLUFuncOptions().negative_slope(alpha)) - a) * k_hat;
}

VNLinearLeakyReLUImpl::VNLinearLeakyReLUImpl(int64_t in, int64_t out, double alpha) {
  linear = register_module("linear", VNLinear(in, out));
  act = register_module("act", VNLeakyReLU(out, alpha));
}

VNInvariantImpl::VNInvariantImpl(int64_t channels) { linear = register_module("linear", VNLinear(channels, channels)); }

torch::Tensor VNInvariantImpl::forward(const torch::Tensor& h) {
  return (h * safe_normalize(linear->forward(h), 2)).sum(2);
}

VNEdgeInputImpl::VNEdgeInputImpl(int64_t hidden, double alpha) {
  layer = register_module("layer", VNLinearLeakyReLU(3, hidden, alpha));
}

torch::Tensor VNEdgeInputImpl::forward(const torch::Tensor& x, const torch::Tensor& idx) {
  const auto& U = layer->act->direction;
  if (vn_kernels() == VNKernels::fused && U.size(0) == U.size(1) && !x.requires_grad())
    return fused_edge_layer(x, idx, layer->linear->weight.to(x.dtype()), U.to(x.dtype()), layer->act->alpha);
  const int64_t K = idx.size(2);
  const auto xj = gather_neighbours(x, idx);     // [B, N, K, 3]
  const auto xi = x.unsqueeze(2).expand_as(xj);  // [B, N, K, 3]
  const auto xi_hat = safe_normalize(xi, 3);
  const auto cross = torch::linalg_cross(xi_hat, xj, 3);
  auto edge = torch::stack({cross, xj - xi, xi}, 1);  // [B, 3, N, K, 3]
  edge = edge.permute({0, 1, 4, 2, 3});               // [B, 3, 3, N, K]
  (void)K;
  return layer->forward(edge).mean(4);
}

VNEncoderImpl::VNEncoderImpl(const EncoderConfig& c) : cfg(c) {
  edge = register_module("edge", VNEdgeInput(c.hidden, c.alpha));
  blocks_a = register_module("blocks_a", torch::nn::ModuleList());
  blocks_b = register_module("blocks_b", torch::nn::ModuleList());
  for (int64_t l = 0; l < c.blocks; ++l) {
    blocks_a->push_back(VNLinearLeakyReLU(c.hidden, c.hidden, c.alpha));
    blocks_b->push_back(VNLinearLeakyReLU(2 * c.hidden, c.hidden, c.alpha));
  }
  out = register_module("out", VNLinear(c.blocks * c.hidden, c.out_channels));
  invariant = register_module("invariant", VNInvariant(c.out_channels));
}

namespace {
// The mean of y [B, C, 3, N] over each point's neighbours idx [B, N, K]: [B, C, 3, N], equivariant as a mean
// of equivariant vectors.
torch::Tensor neighbour_mean(const torch::Tensor& y, const torch::Tensor& idx) {
  const int64_t B = y.size(0), C = y.size(1), N = y.size(3), K = idx.size(2);
  const auto flat = y.reshape({B, C * 3, N});
  const auto at = idx.reshape({B, 1, N * K}).expand({B, C * 3, N * K});
  return flat.gather(2, at).view({B, C, 3, N, K}).mean(4);
}
}  // namespace

Latent VNEncoderImpl::forward(const torch::Tensor& points, const torch::Tensor& idx_in,
                              const torch::Tensor& center_offset) {
  Latent z;
  // centroid and mean radius factored out: only rotation remains below
  z.c = points.mean(1);  // [B, 3]
  auto centred = points - z.c.unsqueeze(1);
  z.s = torch::clamp_min(safe_norm(centred, 2, false).mean(1), 1e-8);  // [B]
  if (center_offset.defined()) {
    const auto shift = center_offset * z.s.unsqueeze(1);  // [B, 3], in radii of this cloud
    z.c = z.c + shift;
    centred = centred - shift.unsqueeze(1);
  }
  z.x_norm = centred / z.s.view({-1, 1, 1});
  z.idx = idx_in.defined() ? idx_in : knn(z.x_norm, cfg.knn);
  auto y = edge->forward(z.x_norm, z.idx);  // [B, H, 3, N]
  std::vector<torch::Tensor> kept;
  for (int64_t l = 0; l < cfg.blocks; ++l) {
    y = blocks_a[l]->as<VNLinearLeakyReLU>()->forward(y);
    const auto g = cfg.neighbour_context ? neighbour_mean(y, z.idx) : y.mean(3, true).expand_as(y);
    y = blocks_b[l]->as<VNLinearLeakyReLU>()->forward(torch::cat({y, g}, 1));
    kept.push_back(y);
  }
  auto V = out->forward(torch::cat(kept, 1));  // [B, C, 3, N]
  if (cfg.out_rms_norm) {
    // one SIM(3)-invariant scalar per cloud: counters shrinking magnitudes, keeps equivariance
    const auto rho = torch::sqrt(torch::clamp_min((V * V).sum(2).mean({1, 2}), kEps * kEps));
    V = V / rho.view({-1, 1, 1, 1});
  }
  z.V = V;
  z.R = V.mean(3);
  z.inv = invariant->forward(z.R);
  return z;
}

namespace {

// Linear -> n pre-activation residual blocks (last Linear zero-initialised) -> ReLU -> Linear.
void build_mlp(torch::nn::Module& m, int64_t in_dim, const DecoderConfig& cfg, torch::nn::Linear* in,
               torch::nn::ModuleList* residual, torch::nn::Linear* out) {
  *in = m.register_module("first", torch::nn::Linear(in_dim, cfg.hidden));
  *residual = m.register_module("residual", torch::nn::ModuleList());
  for (int64_t b = 0; b < cfg.blocks; ++b) {
    auto first = torch::nn::Linear(cfg.hidden, cfg.hidden);
    auto second = torch::nn::Linear(cfg.hidden, cfg.hidden);
    torch::NoGradGuard no_grad;
    second->weight.zero_();
    second->bias.zero_();
    (*residual)->push_back(first);
    (*residual)->push_back(second);
  }
  *out = m.register_module(
      "last", torch::nn::Linear(cfg.hidden, cfg.out_dim));  // not "in": a Python keyword breaks the archive
}

torch::Tensor run_mlp(torch::nn::Linear& in, torch::nn::ModuleList& residual, torch::nn::Linear& out,
                      const torch::Tensor& x) {
  auto h = in->forward(x);
  for (size_t b = 0; b + 1 < residual->size(); b += 2) {
    auto r = residual[b]->as<torch::nn::Linear>()->forward(torch::relu(h));
    r = residual[b + 1]->as<torch::nn::Linear>()->forward(torch::relu(r));
    h = h + r;
  }
  return safe_normalize(out->forward(torch::relu(h)), -1);
}

}  // namespace

ImplicitDecoderImpl::ImplicitDecoderImpl(int64_t C, const DecoderConfig& cfg) : local_features(cfg.local_features) {
  build_mlp(*this, 2 * C + 1 + (local_features ? 2 * C : 0), cfg, &in, &residual, &out);
}

namespace {

// Rows of per-point features [B, N, ...] at the point of `points` [B, N, 3] nearest each query [B, M, 3].
torch::Tensor at_nearest_point(const torch::Tensor& features, const torch::Tensor& points,
                               const torch::Tensor& queries) {
  const auto idx = nearest_point(points, queries);  // [B, M]
  auto shape = features.sizes().vec();
  shape[1] = idx.size(1);
  auto view = idx.sizes().vec();
  view.resize(features.dim(), 1);
  return features.gather(1, idx.view(view).expand(shape));
}

}  // namespace

torch::Tensor ImplicitDecoderImpl::forward(const Latent& z, const torch::Tensor& queries) {
  const auto q = (queries - z.c.unsqueeze(1)) / z.s.view({-1, 1, 1});  // [B, M, 3]
  const auto u = torch::bmm(q, z.R.transpose(1, 2));                   // <Theta_R,c, q>: [B, M, C]
  const auto len = safe_norm(q, 2, true);                              // [B, M, 1]
  const auto inv = z.inv.unsqueeze(1).expand({-1, q.size(1), -1});     // [B, M, C]
  if (!local_features) return run_mlp(in, residual, out, torch::cat({u, len, inv}, 2));
  const auto V = at_nearest_point(z.V.permute({0, 3, 1, 2}), z.x_norm, q);  // [B, M, C, 3]
  const auto with_global = (V * z.R.unsqueeze(1)).sum(3);                   // <V_c, Theta_R,c>: [B, M, C]
  const auto with_query = (V * q.unsqueeze(2)).sum(3);                      // <V_c, q>: [B, M, C]
  return run_mlp(in, residual, out, torch::cat({u, len, inv, with_global, with_query}, 2));
}

ScalarEncoderImpl::ScalarEncoderImpl(int64_t w, int64_t blocks, int64_t knn_k) : width(w), k(knn_k) {
  edge = register_module("edge", torch::nn::Linear(6, w));
  edge_bn = register_module("edge_bn", torch::nn::BatchNorm2d(w));
  lin_a = register_module("lin_a", torch::nn::ModuleList());
  lin_b = register_module("lin_b", torch::nn::ModuleList());
  bn_a = register_module("bn_a", torch::nn::ModuleList());
  bn_b = register_module("bn_b", torch::nn::ModuleList());
  for (int64_t l = 0; l < blocks; ++l) {
    lin_a->push_back(torch::nn::Linear(w, w));
    bn_a->push_back(torch::nn::BatchNorm1d(w));
    lin_b->push_back(torch::nn::Linear(2 * w, w));
    bn_b->push_back(torch::nn::BatchNorm1d(w));
  }
  out = register_module("out", torch::nn::Linear(blocks * w, w));
}

ScalarLatent ScalarEncoderImpl::forward(const torch::Tensor& points, const torch::Tensor& idx_in) {
  ScalarLatent z;
  z.points = points;
  z.idx = idx_in.defined() ? idx_in : knn(points, k);
  const auto xj = gather_neighbours(points, z.idx);
  const auto xi = points.unsqueeze(2).expand_as(xj);
  auto e = edge->forward(torch::cat({xj - xi, xi}, 3));        // [B, N, K, W]
  e = torch::relu(edge_bn->forward(e.permute({0, 3, 1, 2})));  // [B, W, N, K]
  auto y = e.mean(3);                                          // [B, W, N]
  std::vector<torch::Tensor> kept;
  for (size_t l = 0; l < lin_a->size(); ++l) {
    y = lin_a[l]->as<torch::nn::Linear>()->forward(y.transpose(1, 2)).transpose(1, 2);
    y = torch::relu(bn_a[l]->as<torch::nn::BatchNorm1d>()->forward(y));
    const auto g = y.mean(2, true).expand_as(y);
    y = lin_b[l]->as<torch::nn::Linear>()->forward(torch::cat({y, g}, 1).transpose(1, 2)).transpose(1, 2);
    y = torch::relu(bn_b[l]->as<torch::nn::BatchNorm1d>()->forward(y));
    kept.push_back(y);
  }
  z.F = out->forward(torch::cat(kept, 1).transpose(1, 2)).transpose(1, 2);  // [B, Cs, N]
  z.global = z.F.mean(2);
  return z;
}

ScalarDecoderImpl::ScalarDecoderImpl(int64_t C, const DecoderConfig& cfg) : local_features(cfg.local_features) {
  build_mlp(*this, C + 3 + (local_features ? C : 0), cfg, &in, &residual, &out);
}

torch::Tensor ScalarDecoderImpl::forward(const ScalarLatent& z, const torch::Tensor& queries) {
  const auto g = z.global.unsqueeze(1).expand({-1, queries.size(1), -1});
  if (!local_features) return run_mlp(in, residual, out, torch::cat({g, queries}, 2));
  const auto F = at_nearest_point(z.F.permute({0, 2, 1}), z.points, queries);  // [B, M, C]
  return run_mlp(in, residual, out, torch::cat({g, queries, F}, 2));
}

namespace {

// The loss from logits whose last two dimensions are [anchor, candidate]: the positive is the diagonal.
torch::Tensor nce_from_logits(const torch::Tensor& logits, bool include_positive) {
  const auto positive = logits.diagonal(0, -2, -1);
  torch::Tensor denom;
  if (include_positive) {
    denom = torch::logsumexp(logits, -1);
  } else {
    const auto mask = torch::eye(logits.size(-1), torch::TensorOptions().dtype(torch::kBool).device(logits.device()));
    denom = torch::logsumexp(logits.masked_fill(mask, -std::numeric_limits<double>::infinity()), -1);
  }
  return (denom - positive).mean();  // over points (and pairs: every pair has P points)
}

}  // namespace

torch::Tensor point_info_nce(const torch::Tensor& z1, const torch::Tensor& z2, double tau, bool include_positive) {
  // One pair: the plain matrix product the plugins' cached results were computed with. Routing it
  // through the batched product rounds differently (bmm is another GEMM path), and pre-training is
  // chaotic enough that every result downstream would move while the cells keep their keys.
  if (z1.dim() == 2) return nce_from_logits(torch::matmul(z1, z2.t()) / tau, include_positive);  // [P, P]
  // every pair of the batch in one batched product: [B, P, P]
  return nce_from_logits(torch::bmm(z1, z2.transpose(1, 2)) / tau, include_positive);
}

double correspondence_accuracy(const torch::Tensor& z1, const torch::Tensor& z2) {
  torch::NoGradGuard no_grad;
  const auto best = torch::matmul(z1, z2.t()).argmax(1);
  const auto truth = torch::arange(z1.size(0), best.options());
  return (best == truth).to(torch::kDouble).mean().item<double>();
}

}  // namespace equivbench::nn

namespace equivbench::nn {

VNVelocityHeadImpl::VNVelocityHeadImpl(int64_t C, int64_t H, double alpha) {
  a = register_module("a", VNLinearLeakyReLU(C, H, alpha));
  b = register_module("b", VNLinearLeakyReLU(H, H, alpha));
  out = register_module("out", VNLinear(H, 1));
}

torch::Tensor VNVelocityHeadImpl::forward(const torch::Tensor& V) {
  return out->forward(b->forward(a->forward(V))).squeeze(1);
}

VNGripperHeadImpl::VNGripperHeadImpl(int64_t in_channels, int64_t H, double alpha) {
  a = register_module("a", VNLinearLeakyReLU(in_channels, H, alpha));
  b = register_module("b", VNLinearLeakyReLU(H, H, alpha));
  invariant = register_module("invariant", VNInvariant(H));
  out = register_module("out", torch::nn::Linear(H, 1));
}

torch::Tensor VNGripperHeadImpl::forward(const torch::Tensor& x) {
  return out->forward(invariant->forward(b->forward(a->forward(x)))).squeeze(1);
}

ScalarVelocityHeadImpl::ScalarVelocityHeadImpl(int64_t C, int64_t H) {
  a = register_module("a", torch::nn::Linear(C, H));
  b = register_module("b", torch::nn::Linear(H, H));
  out = register_module("out", torch::nn::Linear(H, 3));
}

torch::Tensor ScalarVelocityHeadImpl::forward(const torch::Tensor& F) {
  const auto x = F.transpose(1, 2);
  return out->forward(torch::relu(b->forward(torch::relu(a->forward(x))))).transpose(1, 2);
}

ScalarGripperHeadImpl::ScalarGripperHeadImpl(int64_t in, int64_t H) {
  a = register_module("a", torch::nn::Linear(in, H));
  b = register_module("b", torch::nn::Linear(H, H));
  out = register_module("out", torch::nn::Linear(H, 1));
}

torch::Tensor ScalarGripperHeadImpl::forward(const torch::Tensor& x) {
  return out->forward(torch::relu(b->forward(torch::relu(a->forward(x))))).squeeze(1);
}

namespace {

// ||y_e - x_n||^2 for x [B, N, 3], y [B, E, 3]: [B, E, N], through a [B, E, N, 3] difference tensor
torch::Tensor squared_distances(const torch::Tensor& x, const torch::Tensor& y) {
  return ((y.unsqueeze(2) - x.unsqueeze(1)) * (y.unsqueeze(2) - x.unsqueeze(1))).sum(-1);
}

}  // namespace

torch::Tensor gaussian_weights(const torch::Tensor& x, const torch::Tensor& y, double sigma) {
  return torch::exp(-squared_distances(x, y) / (2 * sigma));
}

torch::Tensor nearest_point_reference(const torch::Tensor& x, const torch::Tensor& y) {
  return squared_distances(x, y).argmin(2);
}

namespace {

// Scans points [begin, n) of x (xyz triples) for query q, from the best distance and index so far.
// d = (q - p)_x^2, then + (q - p)_y^2, then + (q - p)_z^2: LibTorch's order for a sum over three
// contiguous elements, so each distance is bitwise the reference's (vn.cc is built without FMA
// contraction for this); the strict < keeps argmin's first index on a tie.
template <typename T>
void scan_nearest(const T* __restrict__ x, const T* q, int64_t begin, int64_t n, T& best, int64_t& arg) {
  for (int64_t i = begin; i < n; ++i) {
    const T dx = q[0] - x[3 * i], dy = q[1] - x[3 * i + 1], dz = q[2] - x[3 * i + 2];
    T d = dx * dx;
    d = d + dy * dy;
    d = d + dz * dz;
    if (std::isnan(d)) {  // argmin takes the first NaN as the minimum
      arg = i;
      return;
    }
    if (d < best) {
      best = d;
      arg = i;
    }
  }
}

template <typename T>
void nearest_rows(const T* __restrict__ x, const T* __restrict__ y, int64_t n, int64_t rows,
                  int64_t* __restrict__ out) {
  for (int64_t m = 0; m < rows; ++m) {
    T best = std::numeric_limits<T>::infinity();
    out[m] = 0;
    scan_nearest(x, y + 3 * m, 0, n, best, out[m]);
  }
}

// nearest_rows in float32, eight points at a time: the cloud as three arrays, each lane keeping its own
// smallest distance and first index (strict <), then the smallest distance over the lanes and, among the
// lanes at it, the smallest index, which is argmin's first. The same multiply and adds as nearest_rows
// (intrinsics, compiled without FMA, so nothing is contracted); a query whose distances hold a NaN goes
// through nearest_rows for argmin's first-NaN rule.
__attribute__((target("avx2"))) void nearest_rows_avx2(const float* __restrict__ soa, const float* __restrict__ aos,
                                                       const float* __restrict__ y, int64_t n, int64_t rows,
                                                       int64_t* __restrict__ out) {
  const float *xs = soa, *ys = soa + n, *zs = soa + 2 * n;
  const int64_t vectors = n / 8 * 8;
  for (int64_t m = 0; m < rows; ++m) {
    const float qx = y[3 * m], qy = y[3 * m + 1], qz = y[3 * m + 2];
    const __m256 vx = _mm256_set1_ps(qx), vy = _mm256_set1_ps(qy), vz = _mm256_set1_ps(qz);
    __m256 best = _mm256_set1_ps(std::numeric_limits<float>::infinity()), unordered = _mm256_setzero_ps();
    __m256i arg = _mm256_setzero_si256(), at = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    const __m256i eight = _mm256_set1_epi32(8);
    for (int64_t i = 0; i < vectors; i += 8, at = _mm256_add_epi32(at, eight)) {
      const __m256 dx = _mm256_sub_ps(vx, _mm256_loadu_ps(xs + i)), dy = _mm256_sub_ps(vy, _mm256_loadu_ps(ys + i)),
                   dz = _mm256_sub_ps(vz, _mm256_loadu_ps(zs + i));
      __m256 d = _mm256_mul_ps(dx, dx);
      d = _mm256_add_ps(d, _mm256_mul_ps(dy, dy));
      d = _mm256_add_ps(d, _mm256_mul_ps(dz, dz));
      unordered = _mm256_or_ps(unordered, _mm256_cmp_ps(d, d, _CMP_UNORD_Q));
      const __m256 lt = _mm256_cmp_ps(d, best, _CMP_LT_OQ);
      best = _mm256_blendv_ps(best, d, lt);
      arg = _mm256_castps_si256(_mm256_blendv_ps(_mm256_castsi256_ps(arg), _mm256_castsi256_ps(at), lt));
    }
    if (_mm256_movemask_ps(unordered)) {
      nearest_rows(aos, y + 3 * m, n, 1, out + m);
      continue;
    }
    alignas(32) float lane_best[8];
    alignas(32) int32_t lane_arg[8];
    _mm256_store_ps(lane_best, best);
    _mm256_store_si256(reinterpret_cast<__m256i*>(lane_arg), arg);
    float low = std::numeric_limits<float>::infinity();
    int64_t first = 0;
    for (int l = 0; l < 8; ++l)
      if (lane_best[l] < low || (lane_best[l] == low && lane_arg[l] < first)) {
        low = lane_best[l];
        first = lane_arg[l];
      }
    scan_nearest(aos, y + 3 * m, vectors, n, low, first);  // the tail comes after every lane's points
    out[m] = first;
  }
}

}  // namespace

torch::Tensor nearest_point(const torch::Tensor& x, const torch::Tensor& y) {
  const bool supported = x.dim() == 3 && y.dim() == 3 && x.size(2) == 3 && y.size(2) == 3 && x.size(0) == y.size(0) &&
                         x.size(1) > 0 && x.scalar_type() == y.scalar_type() &&
                         (x.scalar_type() == torch::kFloat || x.scalar_type() == torch::kDouble) && x.device().is_cpu();
  if (!supported) return nearest_point_reference(x, y);  // other shapes and types: LibTorch's own rules
  const auto xc = x.detach().contiguous(), yc = y.detach().contiguous();
  const int64_t B = x.size(0), N = x.size(1), M = y.size(1);
  auto idx = torch::empty({B, M}, torch::kLong);
  // one task per (cloud, block of queries); a block of 64 queries over 1,024 points is about 0.2 ms
  const int64_t block = 64, blocks = (M + block - 1) / block;
  if (x.scalar_type() == torch::kFloat && __builtin_cpu_supports("avx2")) {
    const auto soa = xc.permute({0, 2, 1}).contiguous();  // [B, 3, N]
    const float *sp = soa.data_ptr<float>(), *xp = xc.data_ptr<float>(), *yp = yc.data_ptr<float>();
    auto* out = idx.data_ptr<int64_t>();
    at::parallel_for(0, B * blocks, 1, [&](int64_t begin, int64_t end) {
      for (int64_t t = begin; t < end; ++t) {
        const int64_t b = t / blocks, m0 = (t % blocks) * block, rows = std::min(block, M - m0);
        nearest_rows_avx2(sp + b * 3 * N, xp + b * N * 3, yp + (b * M + m0) * 3, N, rows, out + b * M + m0);
      }
    });
    return idx;
  }
  AT_DISPATCH_FLOATING_TYPES(x.scalar_type(), "nearest_point", [&] {
    const auto* xp = xc.data_ptr<scalar_t>();
    const auto* yp = yc.data_ptr<scalar_t>();
    auto* out = idx.data_ptr<int64_t>();
    at::parallel_for(0, B * blocks, 1, [&](int64_t begin, int64_t end) {
      for (int64_t t = begin; t < end; ++t) {
        const int64_t b = t / blocks, m0 = (t % blocks) * block, rows = std::min(block, M - m0);
        nearest_rows(xp + b * N * 3, yp + (b * M + m0) * 3, N, rows, out + b * M + m0);
      }
    });
  });
  return idx;
}

}  // namespace equivbench::nn
