#include "vn_fused.h"

#include <ATen/Parallel.h>

#include <atomic>
#include <cmath>
#include <mutex>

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

// One tile's VN-LeakyReLU quantities at (h, e): k_hat, <q, k_hat>, and |k| (clamped at eps).
template <typename T>
struct Direction {
  T khat[3], a, norm;
  bool clamped;
  Direction(const T* Q, const T* D, int64_t stride) {
    const T sq = D[0] * D[0] + D[stride] * D[stride] + D[2 * stride] * D[2 * stride];
    clamped = !(sq > static_cast<T>(kEps * kEps));
    norm = clamped ? static_cast<T>(kEps) : std::sqrt(sq);
    a = 0;
    for (int d = 0; d < 3; ++d) {
      khat[d] = D[d * stride] / norm;
      a += Q[d * stride] * khat[d];
    }
  }
};

template <typename T>
void edge_forward(const torch::Tensor& x, const torch::Tensor& idx, const torch::Tensor& W, const torch::Tensor& U,
                  double alpha, torch::Tensor& y) {
  const EdgeTiles<T> g(x, idx, W.size(0));
  const int64_t H = g.H, N = g.N, K = g.K;
  T* out = y.data_ptr<T>();
  const T inv_k = static_cast<T>(1.0 / K), slope = static_cast<T>(alpha - 1);
  at::parallel_for(0, g.tiles, 1, [&](int64_t begin, int64_t end) {
    for (int64_t t = begin; t < end; ++t) {
      const int64_t TE = g.count(t) * K;
      auto E = torch::empty({3, 3 * TE}, x.options());
      g.channels(t, E.data_ptr<T>());
      const auto Q = torch::mm(W, E), D = torch::mm(U, Q);  // [H, 3 TE]
      const T *q = Q.data_ptr<T>(), *dk = D.data_ptr<T>();
      for (int64_t h = 0; h < H; ++h)
        for (int64_t e = 0; e < TE; ++e) {
          const int64_t at = h * 3 * TE + e;
          const Direction<T> dir(q + at, dk + at, TE);
          const T G = dir.a > 0 ? T(0) : slope * dir.a;  // LeakyReLU(a) - a
          const int64_t gp = g.first(t) + e / K, b = gp / N, n = gp % N;
          for (int d = 0; d < 3; ++d) out[((b * H + h) * 3 + d) * N + n] += (q[at + d * TE] + G * dir.khat[d]) * inv_k;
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
    for (int64_t t = begin; t < end; ++t) {
      const int64_t TE = g.count(t) * K;
      auto E = torch::empty({3, 3 * TE}, x.options());
      g.channels(t, E.data_ptr<T>());
      const auto Q = torch::mm(W, E), D = torch::mm(U, Q);
      auto dQ = torch::empty_like(Q), dD = torch::empty_like(Q);
      const T *q = Q.data_ptr<T>(), *dk = D.data_ptr<T>();
      T *dq = dQ.data_ptr<T>(), *dd = dD.data_ptr<T>();
      for (int64_t h = 0; h < H; ++h)
        for (int64_t e = 0; e < TE; ++e) {
          const int64_t at = h * 3 * TE + e;
          const Direction<T> dir(q + at, dk + at, TE);
          const bool negative = !(dir.a > 0);
          const T G = negative ? slope * dir.a : T(0), Gp = negative ? slope : T(0);
          const int64_t gp = g.first(t) + e / K, b = gp / N, n = gp % N;
          T go[3], s = 0;
          for (int d = 0; d < 3; ++d) {
            go[d] = grad[((b * H + h) * 3 + d) * N + n] * inv_k;
            s += go[d] * dir.khat[d];
          }
          // out = q + G(a) k_hat, a = <q, k_hat>: through q directly, and through k_hat = k / |k|
          T dkhat[3], dot = 0;
          for (int d = 0; d < 3; ++d) {
            dq[at + d * TE] = go[d] + Gp * s * dir.khat[d];
            dkhat[d] = G * go[d] + Gp * s * q[at + d * TE];
            dot += dkhat[d] * dir.khat[d];
          }
          for (int d = 0; d < 3; ++d)
            dd[at + d * TE] = dir.clamped ? dkhat[d] / dir.norm : (dkhat[d] - dir.khat[d] * dot) / dir.norm;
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
    auto y = torch::zeros({x.size(0), W.size(0), 3, x.size(1)}, x.options());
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

}  // namespace equivbench::nn
