// Benchmarks of the networks (docs/design/networks.md 11): a pre-training step, a policy training step and act
// latency, with the forward FLOP count and the achieved GFLOP/s beside the machine's matrix-multiply
// peak. Run: build/bin/equivbench_nn_bench (figures in docs/performance.md).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <string>
#include <vector>

#include "equivact_net.h"
#include "malloc_tunables.h"
#include "minkunet.h"

#include "pointnet.h"
#include "train.h"
#include "vn.h"
#include "vn_fused.h"

using namespace equivbench::nn;

namespace {

// Forward multiply-accumulates of the VN encoder per cloud: every VN-Linear is Cin x Cout x 3 x (points
// it touches); the edge layer runs on N x K edges; directions (k = U q) cost as much again.
double encoder_macs(const EncoderConfig& c, int64_t N) {
  const double H = c.hidden, C = c.out_channels, K = c.knn, L = c.blocks;
  double macs = (3 * H + H * H) * 3 * N * K;                    // edge VN-LLR(3 -> H) on every edge
  macs += L * ((H * H + H * H) + (2 * H * H + H * H)) * 3 * N;  // two VN-LLR per block
  macs += (L * H * C) * 3 * N + C * C * 3;                      // output VN-Linear, invariant layer
  return macs;
}
double decoder_macs(const DecoderConfig& d, int64_t C, int64_t M) {
  return M * ((2.0 * C + 1) * d.hidden + d.blocks * 2.0 * d.hidden * d.hidden + d.hidden * d.out_dim + 3.0 * C);
}

// The machine's float32 matrix-multiply rate (2 threads, 1024 x 1024), measured once per process, so that
// the network benchmarks can print the fraction of it they reach.
double gemm_peak_flops() {
  static const double peak = [] {
    torch::set_num_threads(2);
    const auto a = torch::randn({1024, 1024}), b = torch::randn({1024, 1024});
    for (int i = 0; i < 3; ++i) torch::matmul(a, b);  // warm-up
    const auto t0 = std::chrono::steady_clock::now();
    const int reps = 20;
    for (int i = 0; i < reps; ++i) benchmark::DoNotOptimize(torch::matmul(a, b).data_ptr());
    return reps * 2.0 * 1024 * 1024 * 1024 /
           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }();
  return peak;
}

void BM_MatmulPeak(benchmark::State& state) {
  torch::set_num_threads(2);
  const int64_t n = state.range(0);
  const auto a = torch::randn({n, n}), b = torch::randn({n, n});
  for (auto _ : state) benchmark::DoNotOptimize(torch::matmul(a, b).data_ptr());
  state.counters["GFLOP/s"] =
      benchmark::Counter(2.0 * n * n * n, benchmark::Counter::kIsIterationInvariantRate, benchmark::Counter::kIs1000);
}
BENCHMARK(BM_MatmulPeak)->Arg(1024)->Unit(benchmark::kMillisecond);

// One pre-training step: batch of pairs, both views through encoder and decoder, PointInfoNCE, Adam.
void BM_PretrainStep(benchmark::State& state) {
  torch::set_num_threads(2);
  set_vn_kernels(state.range(3) ? VNKernels::fused : VNKernels::reference);  // 0 reference, 1 fused
  const int64_t B = state.range(0), N = state.range(1), W = state.range(2), M = 441;
  EncoderConfig ec;
  ec.hidden = ec.out_channels = W;
  ec.blocks = W >= 32 ? 4 : 2;
  DecoderConfig dc;
  dc.hidden = W >= 32 ? 128 : 64;
  dc.out_dim = W >= 32 ? 32 : 16;
  dc.local_features = state.range(4) != 0;  // as equivact ships: the decoder reads the nearest point's features
  VNEncoder enc(ec);
  ImplicitDecoder dec(W, dc);
  std::vector<torch::Tensor> params = enc->parameters();
  for (auto& p : dec->parameters()) params.push_back(p);
  Trainer trainer(params, 1e-3, 1000);
  const auto x1 = torch::randn({B, N, 3}), x2 = torch::randn({B, N, 3}), q1 = torch::randn({B, M, 3}),
             q2 = torch::randn({B, M, 3});
  const double peak = gemm_peak_flops();
  auto step = [&] {
    const auto z1 = dec->forward(enc->forward(x1), q1), z2 = dec->forward(enc->forward(x2), q2);
    std::vector<torch::Tensor>
        losses;  // per pair, as the equivact plugin 1.0.0 does (BM_PointInfoNCE: the batched form)
    for (int64_t k = 0; k < B; ++k) losses.push_back(point_info_nce(z1[k], z2[k], 0.07, false));
    trainer.step(torch::stack(losses).mean());
  };
  // One untimed step first: the first one faults in every buffer (a pre-training cell pays that once in
  // thousands of steps), and with three timed iterations it weighed a third of the figure.
  step();
  const auto started = std::chrono::steady_clock::now();
  for (auto _ : state) step();
  const double fwd = 2.0 * B * (encoder_macs(ec, N) + decoder_macs(dc, W, M));  // two views
  state.counters["fwd_GMAC"] = fwd / 1e9;
  // forward + backward ~ 3x the forward FLOPs
  state.counters["GFLOP/s"] =
      benchmark::Counter(3 * 2 * fwd, benchmark::Counter::kIsIterationInvariantRate, benchmark::Counter::kIs1000);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  state.counters["of_GEMM_peak"] = 3 * 2 * fwd * static_cast<double>(state.iterations()) / seconds / peak;
  set_vn_kernels(VNKernels::reference);
}
// range: batch, points, width, kernels (0 reference, 1 fused), decoder.local_features
BENCHMARK(BM_PretrainStep)
    ->Args({32, 512, 32, 0, 0})
    ->Args({32, 512, 32, 1, 0})
    ->Args({32, 512, 32, 1, 1})
    ->Args({8, 256, 16, 0, 0})
    ->Args({8, 256, 16, 1, 0})
    ->Args({8, 256, 16, 1, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

// The equivact plugin's policy network with the shipped wiring (policies/methods.yaml: local features, the
// offsets of every end-effector, its position and Theta_R into the velocity head), a VN encoder of
// C channels and `blocks` blocks on `points` points, heads of H (velocity) and H / 2 (gripper) channels,
// two end-effectors.
equivact::PolicyNet shipped_policy_net(int64_t C, int64_t blocks, int64_t points, int64_t H) {
  const nlohmann::json enc = {{"variant", "vn"}, {"hidden", C},      {"out_channels", C}, {"blocks", blocks},
                              {"knn", 8},        {"points", points}, {"twin_width", 40}};
  equivact::HeadConfig head;
  head.velocity_hidden = H;
  head.gripper_hidden = H / 2;
  head.velocity_eef = true;
  head.velocity_global = true;
  return equivact::PolicyNet(ConfigBlock(enc), head);
}

// One policy step on cached features, as the equivact plugin trains its heads, through its own code
// (equivact_net.h): each end-effector's input assembled and its velocity map computed at every point, the
// gripper head at the nearest point, the Gaussian-weighted loss, Adam. range: batch, points, C, velocity
// width H_v (gripper H_v / 2), kernels (0 reference, 1 fused). {32, 1024, 32, 64}: the paper profile;
// {16, 256, 16, 64}: the quick profile at the paper's head widths.
void BM_PolicyStep(benchmark::State& state) {
  torch::set_num_threads(2);
  set_vn_kernels(state.range(4) ? VNKernels::fused : VNKernels::reference);
  const int64_t B = state.range(0), N = state.range(1), C = state.range(2), H = state.range(3), E = 2;
  auto net = shipped_policy_net(C, 2, N, H);  // the encoder does not run: its features are cached
  std::vector<torch::Tensor> params = net.vvel->parameters();
  for (auto& p : net.vgrip->parameters()) params.push_back(p);
  Trainer trainer(params, 1e-3, 1000);
  equivact::Features f;  // what the plugin caches per frame, here random
  f.local = torch::randn({B, C, 3, N});
  f.global = torch::randn({B, C, 3});
  f.x = torch::randn({B, N, 3});
  f.world = f.x;
  f.c = torch::zeros({B, 3});
  f.s = torch::ones({B});
  const auto ee = torch::randn({B, E, 3}), target = torch::randn({B, E, 3});
  const auto grip_target = (torch::rand({B, E}) > 0.5).to(torch::kFloat);
  auto step = [&] {
    const auto out = equivact::heads(net, f, ee, true);
    trainer.step(equivact::bc_loss(out, f, ee, target, grip_target, 0.05, 0.05));
  };
  step();  // untimed, as in BM_PretrainStep
  const auto started = std::chrono::steady_clock::now();
  for (auto _ : state) step();
  // forward multiply-adds per coordinate of each point of each map: the first VN-Linear (vel_in x H), the
  // direction products of both VN-LeakyReLUs and the second VN-Linear (H x H each), the output layer (H);
  // backward ~2x. (Until 22 December this counted 2 vel_in H + 4 H^2 + H, 1.5x too many at the paper size.)
  const int64_t vel_in = 2 * C + E + 1;
  const double fwd = 3.0 * B * E * N * (vel_in * H + 3 * H * H + H);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  state.counters["GFLOP/s"] =
      benchmark::Counter(3 * 2 * fwd, benchmark::Counter::kIsIterationInvariantRate, benchmark::Counter::kIs1000);
  state.counters["of_GEMM_peak"] = 3 * 2 * fwd * static_cast<double>(state.iterations()) / seconds / gemm_peak_flops();
  set_vn_kernels(VNKernels::reference);
}
// The VN-LeakyReLU alone (direction product, nonlinearity, forward and backward) on [B E, H, 3, N] as in
// the quick policy step at the paper's head widths: 0 the reference, 1 the fused kernel.
void BM_VNLeakyReLU(benchmark::State& state) {
  torch::set_num_threads(2);
  set_vn_kernels(state.range(0) ? VNKernels::fused : VNKernels::reference);
  VNLeakyReLU act(64, 0.2);
  const auto q = torch::randn({32, 64, 3, 256}).requires_grad_(true), upstream = torch::randn({32, 64, 3, 256});
  for (auto _ : state) {
    (act->forward(q) * upstream).sum().backward();
    q.mutable_grad() = torch::Tensor();
  }
  set_vn_kernels(VNKernels::reference);
}
BENCHMARK(BM_VNLeakyReLU)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// Where a paper-size pre-training step goes: forward and backward of one view (32 clouds of 512 points,
// H = C = 32, K = 8) through the edge layer alone (first arg 0), the whole encoder (1), and encoder and
// decoder with 441 queries (2); second arg 0 the LibTorch reference kernels, 1 the fused ones
// (vn_fused.h). A step runs two views plus the loss and Adam.
void BM_PretrainParts(benchmark::State& state) {
  torch::set_num_threads(2);
  set_vn_kernels(state.range(1) ? VNKernels::fused : VNKernels::reference);
  const int64_t B = 32, N = 512, M = 441;
  EncoderConfig ec;
  DecoderConfig dc;
  dc.local_features = true;
  VNEncoder enc(ec);
  ImplicitDecoder dec(ec.out_channels, dc);
  const auto x = torch::randn({B, N, 3}), q = torch::randn({B, M, 3});
  const auto idx = knn(x, ec.knn);
  for (auto _ : state) {
    torch::Tensor out;
    if (state.range(0) == 0)
      out = enc->edge->forward(x, idx);
    else if (state.range(0) == 1)
      out = enc->forward(x, idx).V;
    else
      out = dec->forward(enc->forward(x, idx), q);
    out.square().sum().backward();
  }
  set_vn_kernels(VNKernels::reference);
}
BENCHMARK(BM_PretrainParts)->ArgsProduct({{0, 1, 2}, {0, 1}})->Unit(benchmark::kMillisecond)->Iterations(3);

// The local decoder's read-out of the point nearest each query, at one thread as a quick cell runs it:
// the LibTorch formula ([B, M, N, 3] differences, arg 0) against the loop that gives the same indices
// (arg 1). range: implementation, clouds B, points N, queries M.
static void BM_NearestPoint(benchmark::State& state) {
  torch::set_num_threads(1);
  const int64_t B = state.range(1), N = state.range(2), M = state.range(3);
  const auto x = torch::randn({B, N, 3}), y = torch::randn({B, M, 3});
  for (auto _ : state)
    benchmark::DoNotOptimize(
        (state.range(0) ? nearest_point(x, y) : nearest_point_reference(x, y)).data_ptr<int64_t>());
  torch::set_num_threads(2);
}
// a quick pre-training step's two views (8 pairs, 256 points, 256 queries); 16 clouds of 1,024 points
// with the paper profile's 4,096 queries (nce.points, where a mesh has that many vertices)
BENCHMARK(BM_NearestPoint)
    ->Args({0, 16, 256, 256})
    ->Args({1, 16, 256, 256})
    ->Args({0, 16, 1024, 4096})
    ->Args({1, 16, 1024, 4096})
    ->Unit(benchmark::kMillisecond);

// The encoder's k = 8 nearest neighbours, at one thread as a quick cell runs them: LibTorch's topk (arg 0)
// against the one-pass selection that gives the same indices (arg 1), both on the same distance matrix.
// range: implementation, clouds B, points N. 16 clouds of 256 points: a quick pre-training step's two
// views; one cloud of 1,024: `act` at the paper profile.
static void BM_Knn(benchmark::State& state) {
  torch::set_num_threads(1);
  const auto x = torch::randn({state.range(1), state.range(2), 3});
  for (auto _ : state) benchmark::DoNotOptimize((state.range(0) ? knn(x, 8) : knn_reference(x, 8)).data_ptr<int64_t>());
  torch::set_num_threads(2);
}
BENCHMARK(BM_Knn)
    ->ArgsProduct({{0, 1}, {16}, {256}})
    ->ArgsProduct({{0, 1}, {1}, {1024}})
    ->Unit(benchmark::kMillisecond);

// PointInfoNCE forward and backward over B pairs of P points (D = 32): a loop over pairs (arg 0) or one
// batched product (arg 1).
static void BM_PointInfoNCE(benchmark::State& state) {
  const int64_t B = 32, P = 512, D = 32;
  const auto z1 = safe_normalize(torch::randn({B, P, D}), 2).requires_grad_(true);
  const auto z2 = safe_normalize(torch::randn({B, P, D}), 2);
  for (auto _ : state) {
    torch::Tensor loss;
    if (state.range(0) == 0) {
      std::vector<torch::Tensor> losses;
      for (int64_t k = 0; k < B; ++k) losses.push_back(point_info_nce(z1[k], z2[k], 0.07, false));
      loss = torch::stack(losses).mean();
    } else {
      loss = point_info_nce(z1, z2, 0.07, false);
    }
    loss.backward();
  }
}
BENCHMARK(BM_PointInfoNCE)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

BENCHMARK(BM_PolicyStep)
    ->ArgsProduct({{32}, {1024}, {32}, {64}, {0, 1}})
    ->Args({16, 256, 16, 32, 0})
    ->ArgsProduct({{16}, {256}, {16}, {64}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

// `act` as the equivact plugin runs it at the paper sizes, through its own code (equivact_net.h): the
// encoder on 1,024 points, then per end-effector the velocity head at its nearest point only, on the
// shipped inputs (C local features, the two offsets, its position and C global ones), and the gripper head.
// (Until 22 December the benchmark ran the velocity map at all 1,024 points on C channels, which deployment
// never does; until 25 December it assembled the heads' inputs itself.)
void BM_Act(benchmark::State& state) {
  torch::set_num_threads(2);
  set_vn_kernels(state.range(0) ? VNKernels::fused : VNKernels::reference);  // 0 reference, 1 fused
  const int64_t N = 1024, E = 2;
  auto net = shipped_policy_net(32, 4, N, 64);
  net.eval();
  torch::NoGradGuard no_grad;
  const auto x = torch::randn({1, N, 3});
  const auto ee = torch::randn({1, E, 3});
  // A controller cares about the slow calls, so each call is timed and the median and p99 reported.
  std::vector<double> call_ms;
  call_ms.reserve(state.max_iterations);
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const auto out = equivact::heads(net, equivact::encode(*net.encoder, x), ee, false);
    benchmark::DoNotOptimize(out.velocity.data_ptr());
    benchmark::DoNotOptimize(out.gripper.data_ptr());
    call_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(call_ms.begin(), call_ms.end());
  const auto quantile = [&](double q) { return call_ms[static_cast<size_t>(q * (call_ms.size() - 1))]; };
  state.counters["median_ms"] = quantile(0.5);
  state.counters["p99_ms"] = quantile(0.99);
  state.counters["fwd_GMAC"] = encoder_macs(net.encoder->vn->cfg, N) / 1e9;
  set_vn_kernels(VNKernels::reference);
}
BENCHMARK(BM_Act)->Arg(0)->Arg(1)->Iterations(1000)->Unit(benchmark::kMillisecond);

// The baselines: a PointNet+BC step (small widths, batch 32, 1024 points) and its act.
// range(0): 0 = small widths (quick), 1 = full widths with T-Nets (paper); range(1): points
PointNetConfig pointnet_size(int64_t full) {
  PointNetConfig pc;
  if (full) {
    pc.a = 64;
    pc.b = 128;
    pc.global = 1024;
    pc.tnets = true;
  }
  return pc;
}

void BM_PointNetStep(benchmark::State& state) {
  torch::set_num_threads(2);
  const PointNetConfig pc = pointnet_size(state.range(0));
  const int64_t N = state.range(1);
  PointNet net(pc);
  BcHead head(pc.global + 6, state.range(0) ? 512 : 128, state.range(0) ? 256 : 128, 2);
  std::vector<torch::Tensor> params = net->parameters();
  for (auto& p : head->parameters()) params.push_back(p);
  Trainer trainer(params, 1e-3, 1000);
  const auto x = torch::randn({32, N, 3}), ee = torch::randn({32, 6}), act = torch::randn({32, 2, 4});
  for (auto _ : state) trainer.step(bc_loss(head->forward(torch::cat({net->forward(x), ee}, 1)), act, 1.0, 0.05));
}
BENCHMARK(BM_PointNetStep)->Args({0, 256})->Args({1, 1024})->Unit(benchmark::kMillisecond);

void BM_PointNetAct(benchmark::State& state) {
  torch::set_num_threads(2);
  const PointNetConfig pc = pointnet_size(state.range(0));
  PointNet net(pc);
  BcHead head(pc.global + 6, state.range(0) ? 512 : 128, state.range(0) ? 256 : 128, 2);
  net->eval();
  head->eval();
  torch::NoGradGuard no_grad;
  const auto x = torch::randn({1, 1024, 3}), ee = torch::randn({1, 6});
  for (auto _ : state) benchmark::DoNotOptimize(head->forward(torch::cat({net->forward(x), ee}, 1)).data_ptr());
}
BENCHMARK(BM_PointNetAct)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The PointContrast baseline's backbone: the scalar twin, a pre-training forward + backward on a
// batch of 16 clouds, and its act latency.
void BM_TwinStep(benchmark::State& state) {
  torch::set_num_threads(2);
  const int64_t W = state.range(0), N = state.range(1);
  ScalarEncoder twin(W, W >= 40 ? 4 : 2, 8);
  torch::nn::Linear proj(W, W >= 40 ? 32 : 16);
  std::vector<torch::Tensor> params = twin->parameters();
  for (auto& p : proj->parameters()) params.push_back(p);
  Trainer trainer(params, 1e-3, 1000);
  const auto x1 = torch::randn({16, N, 3}), x2 = torch::randn({16, N, 3});
  for (auto _ : state) {
    const auto z1 = safe_normalize(proj->forward(twin->forward(x1).F.transpose(1, 2)), 2);
    const auto z2 = safe_normalize(proj->forward(twin->forward(x2).F.transpose(1, 2)), 2);
    std::vector<torch::Tensor> losses;
    trainer.step(point_info_nce(z1.slice(1, 0, 256), z2.slice(1, 0, 256), 0.07, false));
  }
}
BENCHMARK(BM_TwinStep)->Args({20, 256})->Args({40, 1024})->Unit(benchmark::kMillisecond)->Iterations(3);

// PointContrast's sparse-convolution U-Net (minkunet.h) on clouds of object size: points on a sphere of
// radius 0.25 m (a surface, as a partial view is), 2 cm voxels. range(0): 0 = Res16UNet14A at a quarter
// of its widths (a small member of the family), 1 = Res16UNet34C (PointContrast's).
UNetLayout bench_layout(int64_t which) { return which ? unet_layout("res16unet34c") : unet_layout("res16unet14a", 4); }
torch::Tensor sphere_clouds(int64_t batch, int64_t n) { return safe_normalize(torch::randn({batch, n, 3}), 2) * 0.25; }
constexpr double kBenchVoxel = 0.02;

// One contrastive step: 16 pairs, per-point features of both members, PointInfoNCE over 256 matched
// points, backward and Adam. `maps_ms`: the kernel maps of the 32 clouds, built once per step.
void BM_UNetStep(benchmark::State& state) {
  torch::set_num_threads(2);
  const int64_t N = state.range(1), pairs = 16;
  MinkUNet net(1, 32, bench_layout(state.range(0)));
  Trainer trainer(net->parameters(), 1e-3, 1000);
  const auto x1 = sphere_clouds(pairs, N), x2 = sphere_clouds(pairs, N);
  double maps_ms = 0;
  for (auto _ : state) {
    auto features = [&](const torch::Tensor& x) {
      const auto start = std::chrono::steady_clock::now();
      const auto v = voxelise(x, kBenchVoxel);
      const auto maps = unet_maps(v.voxels);
      maps_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
      const auto ones = voxel_mean(torch::ones({pairs * N, 1}), v.point_voxel, v.voxels.size());
      return safe_normalize(net->forward(ones, maps).index_select(0, v.point_voxel).view({pairs, N, 32}), 2);
    };
    trainer.step(point_info_nce(features(x1).slice(1, 0, 256), features(x2).slice(1, 0, 256), 0.07, false));
  }
  state.counters["maps_ms"] = maps_ms / state.iterations();
  state.counters["weights_M"] = net->parameter_count() / 1e6;
}
BENCHMARK(BM_UNetStep)->Args({0, 1024})->Args({1, 1024})->Unit(benchmark::kMillisecond)->Iterations(3);

// The backbone's share of `act`: one cloud of 1,024 points, kernel maps and forward (`maps_ms` apart).
void BM_UNetAct(benchmark::State& state) {
  torch::set_num_threads(2);
  MinkUNet net(1, 32, bench_layout(state.range(0)));
  net->eval();
  torch::NoGradGuard no_grad;
  const auto x = sphere_clouds(1, 1024);
  double maps_ms = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const auto v = voxelise(x, kBenchVoxel);
    const auto maps = unet_maps(v.voxels);
    maps_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    benchmark::DoNotOptimize(net->forward(torch::ones({v.voxels.size(), 1}), maps).data_ptr());
  }
  state.counters["maps_ms"] = maps_ms / state.iterations();
}
BENCHMARK(BM_UNetAct)->Arg(0)->Arg(1)->Iterations(50)->Unit(benchmark::kMillisecond);

}  // namespace

// Measured as the runner runs cells: with huge pages for glibc's large allocations (set before
// start-up, so the benchmark re-executes itself once with them).
int main(int argc, char** argv) {
  const std::string tunables = equivbench::glibc_tunables_with_huge_pages();
  const char* current = std::getenv("GLIBC_TUNABLES");
  if (!current || tunables != current) {
    setenv("GLIBC_TUNABLES", tunables.c_str(), 1);
    execv("/proc/self/exe", argv);  // on failure, measure without them
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
