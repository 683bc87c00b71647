#include "vn_fused.h"

#include <ATen/CPUGeneratorImpl.h>
#include <ATen/Parallel.h>

#include <atomic>
#include <cmath>
#include <mutex>
#include <type_traits>
#include <vector>

#include "vn.h"

namespace equivbench::nn {
namespace {

std::atomic<VNKernels> g_kernels{VNKernels::reference};

// Points per tile: T * K edges, so that a tile's [H, 3 T K] matrices stay in the core's cache.
constexpr int64_t kTilePoints = 32;

// The geometry of one call, and the edge channels of one tile as a [3, 3 TE] matrix (channel; xyz-major
// columns, TE = edges of the tile), the layout VN-Linear multiplies.
template <typename T>
struct EdgeTiles {
  const T* x;
  const int64_t* idx;
  int64_t B, N, K, H, tiles;
  EdgeTiles(const torch::Tensor& xs, const torch::Tensor& is, int64_t h)
      : x(xs.data_ptr<T>()), idx(is.data_ptr<int64_t>()), B(xs.size(0)), N(xs.size(1)), K(is.size(2)), H(h) {
    tiles = (B * N + kTilePoints - 1) / kTilePoints;
  }
  int64_t first(int64_t tile) const { return tile * kTilePoints; }
  int64_t count(int64_t tile) const { return std::min(kTilePoints, B * N - first(tile)); }
  void channels(int64_t tile, T* E) const {
    const int64_t g0 = first(tile), TE = count(tile) * K;
    for (int64_t p = 0; p < count(tile); ++p) {
      const int64_t g = g0 + p, b = g / N;
      const T* xi = x + 3 * g;
      const T len = std::sqrt(std::max(xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2], static_cast<T>(kEps * kEps)));
      const T h[3] = {xi[0] / len, xi[1] / len, xi[2] / len};
      for (int64_t k = 0; k < K; ++k) {
        const T* xj = x + 3 * (b * N + idx[g * K + k]);
        const T c[3] = {h[1] * xj[2] - h[2] * xj[1], h[2] * xj[0] - h[0] * xj[2], h[0] * xj[1] - h[1] * xj[0]};
        const int64_t e = p * K + k;
        for (int d = 0; d < 3; ++d) {
          E[d * TE + e] = c[d];
          E[3 * TE + d * TE + e] = xj[d] - xi[d];
          E[6 * TE + d * TE + e] = xi[d];
        }
      }
    }
  }
};

// The edge layer's VN-LeakyReLU and mean over K on one output channel of one tile: rows of TE edges, xyz a
// stride TE apart. Written as the VN-LeakyReLU rows below are (restrict pointers, selects instead of
// branches, so that GCC vectorises the loop), with the same float operations in the same order as the
// per-edge code they replaced (k_hat = k / |k| by division, a and s summed from 0 over xyz), so the layer's
// values and gradients did not change. Out: o = (q + G(a) k_hat) / K per edge.
template <typename T>
void edge_forward_row(const T* __restrict__ q0, const T* __restrict__ k0, T* __restrict__ o0, int64_t TE, T slope,
                      T inv_k) {
  const T eps = static_cast<T>(kEps), eps2 = static_cast<T>(kEps * kEps);
  const T *q1 = q0 + TE, *q2 = q0 + 2 * TE, *k1 = k0 + TE, *k2 = k0 + 2 * TE;
  T *o1 = o0 + TE, *o2 = o0 + 2 * TE;
  for (int64_t e = 0; e < TE; ++e) {
    const T sq = k0[e] * k0[e] + k1[e] * k1[e] + k2[e] * k2[e];
    const T norm = sq > eps2 ? std::sqrt(sq) : eps;  // |k| clamped at eps (also for a NaN)
    const T h0 = k0[e] / norm, h1 = k1[e] / norm, h2 = k2[e] / norm;
    T a = T(0) + q0[e] * h0;
    a += q1[e] * h1;
    a += q2[e] * h2;
    const T G = a > 0 ? T(0) : slope * a;  // LeakyReLU(a) - a
    o0[e] = (q0[e] + G * h0) * inv_k;
    o1[e] = (q1[e] + G * h1) * inv_k;
    o2[e] = (q2[e] + G * h2) * inv_k;
  }
}

// Its backward on one row: g is the upstream gradient already divided by K and spread over each point's K
// edges; writes dq and dk (the gradient at the direction map's output).
template <typename T>
void edge_backward_row(const T* __restrict__ q0, const T* __restrict__ k0, const T* __restrict__ g0,
                       T* __restrict__ dq0, T* __restrict__ dk0, int64_t TE, T slope) {
  const T eps = static_cast<T>(kEps), eps2 = static_cast<T>(kEps * kEps);
  const T *q1 = q0 + TE, *q2 = q0 + 2 * TE, *k1 = k0 + TE, *k2 = k0 + 2 * TE, *g1 = g0 + TE, *g2 = g0 + 2 * TE;
  T *dq1 = dq0 + TE, *dq2 = dq0 + 2 * TE, *dk1 = dk0 + TE, *dk2 = dk0 + 2 * TE;
  for (int64_t e = 0; e < TE; ++e) {
    const T sq = k0[e] * k0[e] + k1[e] * k1[e] + k2[e] * k2[e];
    const bool clamped = !(sq > eps2);
    const T norm = clamped ? eps : std::sqrt(sq);
    const T h0 = k0[e] / norm, h1 = k1[e] / norm, h2 = k2[e] / norm;
    T a = T(0) + q0[e] * h0;
    a += q1[e] * h1;
    a += q2[e] * h2;
    const bool negative = !(a > 0);
    const T G = negative ? slope * a : T(0), Gp = negative ? slope : T(0);
    T s = T(0) + g0[e] * h0;
    s += g1[e] * h1;
    s += g2[e] * h2;
    // out = q + G(a) k_hat, a = <q, k_hat>: through q directly, and through k_hat = k / |k|
    dq0[e] = g0[e] + Gp * s * h0;
    dq1[e] = g1[e] + Gp * s * h1;
    dq2[e] = g2[e] + Gp * s * h2;
    const T d0 = G * g0[e] + Gp * s * q0[e], d1 = G * g1[e] + Gp * s * q1[e], d2 = G * g2[e] + Gp * s * q2[e];
    T dot = T(0) + d0 * h0;
    dot += d1 * h1;
    dot += d2 * h2;
    // no projection where |k| is clamped
    dk0[e] = clamped ? d0 / norm : (d0 - h0 * dot) / norm;
    dk1[e] = clamped ? d1 / norm : (d1 - h1 * dot) / norm;
    dk2[e] = clamped ? d2 / norm : (d2 - h2 * dot) / norm;
  }
}

// Whether mm_k3_fma gives torch::mm's floats in this process (a CPU with FMA, and a BLAS that agrees bit
// for bit on a probe product of varied magnitudes), checked once; otherwise torch::mm is used.
bool mm_k3_matches_blas() {
  static const bool match = [] {
    if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) return false;
    auto gen = at::make_generator<at::CPUGeneratorImpl>(20261222);  // not the global generator
    const auto a = (torch::randn({16, 3}, gen) * torch::exp(2 * torch::randn({16, 1}, gen))).contiguous();
    const auto b = (torch::randn({3, 200}, gen) * torch::exp(2 * torch::randn({1, 200}, gen))).contiguous();
    auto c = torch::empty({16, 200});
    mm_k3_fma(a.data_ptr<float>(), b.data_ptr<float>(), c.data_ptr<float>(), 16, 200);
    return torch::equal(c, torch::mm(a, b));
  }();
  return match;
}

// W [H, 3] times a tile's edge channels E [3, 3 TE]: torch::mm's floats, by mm_k3_fma where it gives them.
template <typename T>
torch::Tensor edge_channels_product(const torch::Tensor& W, const torch::Tensor& E) {
  if constexpr (std::is_same_v<T, float>) {
    if (mm_k3_matches_blas()) {
      auto Q = torch::empty({W.size(0), E.size(1)}, E.options());
      mm_k3_fma(W.data_ptr<float>(), E.data_ptr<float>(), Q.data_ptr<float>(), W.size(0), E.size(1));
      return Q;
    }
  }
  return torch::mm(W, E);
}

template <typename T>
void edge_forward(const torch::Tensor& x, const torch::Tensor& idx, const torch::Tensor& W, const torch::Tensor& U,
                  double alpha, torch::Tensor& y) {
  const EdgeTiles<T> g(x, idx, W.size(0));
  const int64_t H = g.H, N = g.N, K = g.K;
  T* out = y.data_ptr<T>();
  const T inv_k = static_cast<T>(1.0 / K), slope = static_cast<T>(alpha - 1);
  at::parallel_for(0, g.tiles, 1, [&](int64_t begin, int64_t end) {
    std::vector<T> o(3 * kTilePoints * K);
    for (int64_t t = begin; t < end; ++t) {
      const int64_t TE = g.count(t) * K;
      auto E = torch::empty({3, 3 * TE}, x.options());
      g.channels(t, E.data_ptr<T>());
      const torch::Tensor Q = edge_channels_product<T>(W, E), D = torch::mm(U, Q);  // [H, 3 TE]
      const T *q = Q.data_ptr<T>(), *dk = D.data_ptr<T>();
      for (int64_t h = 0; h < H; ++h) {
        edge_forward_row(q + h * 3 * TE, dk + h * 3 * TE, o.data(), TE, slope, inv_k);
        for (int64_t p = 0; p < g.count(t); ++p) {  // the mean over the point's K edges, in edge order
          const int64_t gp = g.first(t) + p, b = gp / N, n = gp % N;
          for (int d = 0; d < 3; ++d) {
            T sum = T(0);
            for (int64_t k = 0; k < K; ++k) sum += o[d * TE + p * K + k];
            out[((b * H + h) * 3 + d) * N + n] = sum;
          }
        }
      }
    }
  });
}

template <typename T>
void edge_backward(const torch::Tensor& x, const torch::Tensor& idx, const torch::Tensor& W, const torch::Tensor& U,
                   double alpha, const torch::Tensor& gy, torch::Tensor& dW, torch::Tensor& dU) {
  const EdgeTiles<T> g(x, idx, W.size(0));
  const int64_t H = g.H, N = g.N, K = g.K;
  const T* grad = gy.data_ptr<T>();
  const T inv_k = static_cast<T>(1.0 / K), slope = static_cast<T>(alpha - 1);
  const auto Ut = U.t().contiguous();
  std::mutex sum;
  at::parallel_for(0, g.tiles, 1, [&](int64_t begin, int64_t end) {
    auto dW_local = torch::zeros_like(W), dU_local = torch::zeros_like(U);
    std::vector<T> go(3 * kTilePoints * K);
    for (int64_t t = begin; t < end; ++t) {
      const int64_t TE = g.count(t) * K;
      auto E = torch::empty({3, 3 * TE}, x.options());
      g.channels(t, E.data_ptr<T>());
      const torch::Tensor Q = edge_channels_product<T>(W, E), D = torch::mm(U, Q);
      auto dQ = torch::empty_like(Q), dD = torch::empty_like(Q);
      const T *q = Q.data_ptr<T>(), *dk = D.data_ptr<T>();
      T *dq = dQ.data_ptr<T>(), *dd = dD.data_ptr<T>();
      for (int64_t h = 0; h < H; ++h) {
        for (int64_t p = 0; p < g.count(t); ++p) {  // each point's gradient of the mean, on its K edges
          const int64_t gp = g.first(t) + p, b = gp / N, n = gp % N;
          for (int d = 0; d < 3; ++d) {
            const T v = grad[((b * H + h) * 3 + d) * N + n] * inv_k;
            for (int64_t k = 0; k < K; ++k) go[d * TE + p * K + k] = v;
          }
        }
        const int64_t at = h * 3 * TE;
        edge_backward_row(q + at, dk + at, go.data(), dq + at, dd + at, TE, slope);
      }
      dQ.addmm_(Ut, dD);  // k = U q
      dU_local.addmm_(dD, Q.t());
      dW_local.addmm_(dQ, E.t());  // q = W e
    }
    std::lock_guard lock(sum);
    dW += dW_local;
    dU += dU_local;
  });
}

struct EdgeLayerFunction : torch::autograd::Function<EdgeLayerFunction> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x, const torch::Tensor& idx,
                               const torch::Tensor& W, const torch::Tensor& U, double alpha) {
    const auto xc = x.contiguous(), ic = idx.to(torch::kLong).contiguous(), Wc = W.contiguous(), Uc = U.contiguous();
    ctx->save_for_backward({xc, ic, Wc, Uc});
    ctx->saved_data["alpha"] = alpha;
    auto y = torch::empty({x.size(0), W.size(0), 3, x.size(1)}, x.options());  // every entry written once
    AT_DISPATCH_FLOATING_TYPES(x.scalar_type(), "fused_edge_layer",
                               [&] { edge_forward<scalar_t>(xc, ic, Wc, Uc, alpha, y); });
    return y;
  }
  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const double alpha = ctx->saved_data["alpha"].toDouble();
    const auto gy = grads[0].contiguous();
    auto dW = torch::zeros_like(saved[2]), dU = torch::zeros_like(saved[3]);
    AT_DISPATCH_FLOATING_TYPES(gy.scalar_type(), "fused_edge_layer_backward", [&] {
      edge_backward<scalar_t>(saved[0], saved[1], saved[2], saved[3], alpha, gy, dW, dU);
    });
    return {torch::Tensor(), torch::Tensor(), dW, dU, torch::Tensor()};
  }
};

// VN-LeakyReLU on rows of [3, M] (one channel of one cloud; xyz a stride M apart). Rows are independent,
// so threads split them; a row is a function of its own on restrict pointers, written branch-free (min,
// max, selects) and compiled without errno and FP traps (policies/CMakeLists.txt) so that its loop
// vectorises: the Direction struct's branches run scalar and mispredict on the sign of a, which made
// a first version slower than LibTorch's ten separate passes.
constexpr int64_t kRowsPerTask = 8;

template <typename T>
void leaky_relu_forward_row(const T* __restrict__ q0, const T* __restrict__ k0, T* __restrict__ o0, int64_t M,
                            T slope) {
  const T eps2 = static_cast<T>(kEps * kEps);
  const T *q1 = q0 + M, *q2 = q0 + 2 * M, *k1 = k0 + M, *k2 = k0 + 2 * M;
  T *o1 = o0 + M, *o2 = o0 + 2 * M;
  for (int64_t m = 0; m < M; ++m) {
    const T sq = k0[m] * k0[m] + k1[m] * k1[m] + k2[m] * k2[m];
    const T inv = T(1) / std::sqrt(std::max(sq, eps2));  // |k| clamped at eps, as safe_norm
    const T h0 = k0[m] * inv, h1 = k1[m] * inv, h2 = k2[m] * inv;
    const T a = q0[m] * h0 + q1[m] * h1 + q2[m] * h2;
    const T G = slope * std::min(a, T(0));  // LeakyReLU(a) - a
    o0[m] = q0[m] + G * h0;
    o1[m] = q1[m] + G * h1;
    o2[m] = q2[m] + G * h2;
  }
}

template <typename T>
void leaky_relu_backward_row(const T* __restrict__ q0, const T* __restrict__ k0, const T* __restrict__ g0,
                             T* __restrict__ dq0, T* __restrict__ dk0, int64_t M, T slope) {
  const T eps2 = static_cast<T>(kEps * kEps);
  const T *q1 = q0 + M, *q2 = q0 + 2 * M, *k1 = k0 + M, *k2 = k0 + 2 * M, *g1 = g0 + M, *g2 = g0 + 2 * M;
  T *dq1 = dq0 + M, *dq2 = dq0 + 2 * M, *dk1 = dk0 + M, *dk2 = dk0 + 2 * M;
  for (int64_t m = 0; m < M; ++m) {
    const T sq = k0[m] * k0[m] + k1[m] * k1[m] + k2[m] * k2[m];
    const T unclamped = sq > eps2 ? T(1) : T(0);
    const T inv = T(1) / std::sqrt(std::max(sq, eps2));
    const T h0 = k0[m] * inv, h1 = k1[m] * inv, h2 = k2[m] * inv;
    const T a = q0[m] * h0 + q1[m] * h1 + q2[m] * h2;
    // LeakyReLU(a) - a and its slope, which at a = 0 is the negative side's (as LibTorch's)
    const T G = slope * std::min(a, T(0)), Gp = a > 0 ? T(0) : slope;
    const T s = g0[m] * h0 + g1[m] * h1 + g2[m] * h2;
    // out = q + G(a) k_hat, a = <q, k_hat>: through q directly, and through k_hat = k / |k|
    dq0[m] = g0[m] + Gp * s * h0;
    dq1[m] = g1[m] + Gp * s * h1;
    dq2[m] = g2[m] + Gp * s * h2;
    const T d0 = G * g0[m] + Gp * s * q0[m], d1 = G * g1[m] + Gp * s * q1[m], d2 = G * g2[m] + Gp * s * q2[m];
    const T dot = unclamped * (d0 * h0 + d1 * h1 + d2 * h2);  // no projection where |k| is clamped
    dk0[m] = (d0 - h0 * dot) * inv;
    dk1[m] = (d1 - h1 * dot) * inv;
    dk2[m] = (d2 - h2 * dot) * inv;
  }
}

template <typename T>
void leaky_relu_forward(const T* q, const T* k, T* out, int64_t rows, int64_t M, double alpha) {
  const T slope = static_cast<T>(alpha - 1);
  at::parallel_for(0, rows, kRowsPerTask, [=](int64_t begin, int64_t end) {
    for (int64_t r = begin; r < end; ++r)
      leaky_relu_forward_row(q + r * 3 * M, k + r * 3 * M, out + r * 3 * M, M, slope);
  });
}

template <typename T>
void leaky_relu_backward(const T* q, const T* k, const T* grad, T* dq, T* dk, int64_t rows, int64_t M, double alpha) {
  const T slope = static_cast<T>(alpha - 1);
  at::parallel_for(0, rows, kRowsPerTask, [=](int64_t begin, int64_t end) {
    for (int64_t r = begin; r < end; ++r) {
      const int64_t at = r * 3 * M;
      leaky_relu_backward_row(q + at, k + at, grad + at, dq + at, dk + at, M, slope);
    }
  });
}

struct LeakyReLUFunction : torch::autograd::Function<LeakyReLUFunction> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& q, const torch::Tensor& k,
                               double alpha) {
    const auto qc = q.contiguous(), kc = k.contiguous();
    ctx->save_for_backward({qc, kc});
    ctx->saved_data["alpha"] = alpha;
    auto y = torch::empty_like(qc);
    const int64_t M = qc.numel() / (qc.size(0) * qc.size(1) * 3);
    AT_DISPATCH_FLOATING_TYPES(qc.scalar_type(), "fused_vn_leaky_relu", [&] {
      leaky_relu_forward<scalar_t>(qc.data_ptr<scalar_t>(), kc.data_ptr<scalar_t>(), y.data_ptr<scalar_t>(),
                                   qc.size(0) * qc.size(1), M, alpha);
    });
    return y;
  }
  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const auto &q = saved[0], &k = saved[1];
    const auto gy = grads[0].contiguous();
    auto dq = torch::empty_like(q), dk = torch::empty_like(k);
    const int64_t M = q.numel() / (q.size(0) * q.size(1) * 3);
    AT_DISPATCH_FLOATING_TYPES(q.scalar_type(), "fused_vn_leaky_relu_backward", [&] {
      leaky_relu_backward<scalar_t>(q.data_ptr<scalar_t>(), k.data_ptr<scalar_t>(), gy.data_ptr<scalar_t>(),
                                    dq.data_ptr<scalar_t>(), dk.data_ptr<scalar_t>(), q.size(0) * q.size(1), M,
                                    ctx->saved_data["alpha"].toDouble());
    });
    return {dq, dk, torch::Tensor()};
  }
};

}  // namespace

void set_vn_kernels(VNKernels kernels) { g_kernels = kernels; }
VNKernels vn_kernels() { return g_kernels; }

torch::Tensor fused_edge_layer(const torch::Tensor& x, const torch::Tensor& idx, const torch::Tensor& W,
                               const torch::Tensor& U, double alpha) {
  TORCH_CHECK(x.dim() == 3 && x.size(2) == 3 && idx.dim() == 3 && W.size(1) == 3 && U.size(0) == W.size(0) &&
                  U.size(1) == W.size(0),
              "fused_edge_layer: expected x [B, N, 3], idx [B, N, K], W [H, 3], U [H, H]");
  return EdgeLayerFunction::apply(x.detach(), idx, W, U, alpha);
}

torch::Tensor fused_vn_leaky_relu(const torch::Tensor& q, const torch::Tensor& k, double alpha) {
  TORCH_CHECK(q.dim() >= 3 && q.size(2) == 3 && q.sizes() == k.sizes() && q.scalar_type() == k.scalar_type(),
              "fused_vn_leaky_relu: expected q and k of one shape [B, C, 3, ...]");
  return LeakyReLUFunction::apply(q, k, alpha);
}

}  // namespace equivbench::nn
