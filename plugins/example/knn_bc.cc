// Example policy plugin: k-nearest-neighbour behaviour cloning.
//
// The smallest complete policy a plugin author can copy. It shows the whole path:
//   1. a descriptor (kind, name, version, declared parameters) returned by EQUIVBENCH_PLUGIN;
//   2. train(): read the demonstrations through EquivBench::dataset, write a checkpoint atomically;
//   3. load(): refuse a truncated or foreign checkpoint with a message naming the file;
//   4. act(): map one observation to one action.
//
// The method itself is a real (if weak) non-parametric baseline: for each end-effector it finds the
// k demonstration samples whose end-effector position relative to the cloud centroid, and whose
// normalised time, are nearest, and averages their actions. It is not rotation- or scale-aware.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numeric>

#include "equivbench/dataset.h"
#include "equivbench/interfaces.h"
#include "equivbench/params.h"
#include "equivbench/random.h"

namespace {

using namespace equivbench;

constexpr char kMagic[8] = {'E', 'B', 'K', 'N', 'N', 'B', 'C', '1'};
constexpr int kFeature = 4;  // relative position (3) + weighted time (1)
constexpr int kTarget = 4;   // velocity (3) + gripper (1)

const std::vector<ParamSpec>& param_specs() {
  static const std::vector<ParamSpec> specs = {
      {"k", ParamType::integer, "5", "neighbours averaged per action"},
      {"time_weight", ParamType::number, "0.1", "metres of feature distance per unit of normalised time"},
      {"horizon", ParamType::integer, "100", "control steps that normalise time"},
  };
  return specs;
}

std::array<float, 3> centroid(const float* pts, int n) {
  std::array<double, 3> c{0, 0, 0};
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) c[d] += pts[3 * i + d];
  std::array<float, 3> out{};
  for (int d = 0; d < 3; ++d) out[d] = n > 0 ? static_cast<float>(c[d] / n) : 0.f;
  return out;
}

class KnnBc final : public Policy {
 public:
  Status train(const TrainContext& ctx, std::string* checkpoint) override {
    Params p(ctx.params, param_specs());
    const double time_weight = p.number("time_weight");
    const double horizon = static_cast<double>(p.integer("horizon"));
    features_.clear();
    targets_.clear();
    for (const auto& path : ctx.demo_datasets) {
      DatasetReader reader;
      if (Status s = reader.open(path); !s) return s;
      for (int i = 0; i < reader.num_demos(); ++i) {
        DemoRecord demo;
        if (Status s = reader.read_demo(i, &demo); !s) return s;
        for (int t = 0; t < demo.steps; ++t) {
          const float* pts = &demo.obs_points[static_cast<size_t>(t) * demo.points * 3];
          auto c = centroid(pts, demo.points);
          for (int e = 0; e < demo.effectors; ++e) {
            const float* y = &demo.obs_ee_pos[(static_cast<size_t>(t) * demo.effectors + e) * 3];
            for (int d = 0; d < 3; ++d) features_.push_back(y[d] - c[d]);
            features_.push_back(static_cast<float>(time_weight * t / horizon));
            const float* a = &demo.actions[(static_cast<size_t>(t) * demo.effectors + e) * 4];
            targets_.insert(targets_.end(), a, a + 4);
          }
        }
        if (ctx.progress) ctx.progress({0.9 * (i + 1) / std::max(1, reader.num_demos()), -1.0, "reading demos"});
      }
    }
    if (features_.empty()) return Status::error("knn_bc: the demonstration datasets hold no frames");
    *checkpoint = (std::filesystem::path(ctx.out_dir) / "knn_bc.ckpt").string();
    return save(*checkpoint, p.integer("k"), time_weight, horizon);
  }

  Status load(const std::string& checkpoint, const ParamMap& params, int threads) override {
    std::ifstream in(checkpoint, std::ios::binary);
    if (!in) return Status::error(checkpoint + ": cannot open checkpoint");
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const size_t header = sizeof(kMagic) + sizeof(int64_t) * 2 + sizeof(double) * 2;
    if (bytes.size() < header + sizeof(uint64_t) || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0)
      return Status::error(checkpoint + ": not a knn_bc checkpoint (bad magic or too short)");
    uint64_t stored_sum = 0;
    std::memcpy(&stored_sum, bytes.data() + bytes.size() - sizeof(uint64_t), sizeof(uint64_t));
    if (fnv1a64(std::string_view(bytes.data(), bytes.size() - sizeof(uint64_t))) != stored_sum)
      return Status::error(checkpoint + ": checksum mismatch (truncated or corrupted checkpoint)");
    const char* at = bytes.data() + sizeof(kMagic);
    int64_t k = 0, count = 0;
    std::memcpy(&k, at, sizeof(k));
    std::memcpy(&count, at + 8, sizeof(count));
    double time_weight = 0, horizon = 0;  // members change only once the whole file is accepted
    std::memcpy(&time_weight, at + 16, sizeof(double));
    std::memcpy(&horizon, at + 24, sizeof(double));
    // count is checked against the size before it is multiplied: a damaged count must not wrap around
    const size_t per_sample = (kFeature + kTarget) * sizeof(float);
    const size_t room = bytes.size() - header - sizeof(uint64_t);
    if (count <= 0 || static_cast<uint64_t>(count) != room / per_sample || room % per_sample != 0)
      return Status::error(checkpoint + ": sample count does not match the file size");
    if (k < 1 || !std::isfinite(time_weight) || time_weight < 0 || !std::isfinite(horizon) || horizon <= 0)
      return Status::error(checkpoint +
                           ": k, time_weight or horizon out of range (k >= 1, time_weight >= 0, horizon > 0)");
    k_ = static_cast<int>(std::min<int64_t>(k, count));
    time_weight_ = time_weight;
    horizon_ = horizon;
    features_.resize(static_cast<size_t>(count) * kFeature);
    targets_.resize(static_cast<size_t>(count) * kTarget);
    std::memcpy(features_.data(), bytes.data() + header, features_.size() * sizeof(float));
    std::memcpy(targets_.data(), bytes.data() + header + features_.size() * sizeof(float),
                targets_.size() * sizeof(float));
    return Status::success();
  }

  void reset(uint64_t) override {}

  Status act(const Observation& obs, Action* action) override {
    const int E = obs.num_effectors();
    const size_t count = features_.size() / kFeature;
    auto c = centroid(obs.points.data(), obs.num_points());
    action->values.assign(static_cast<size_t>(4) * E, 0.f);
    const int k = std::max(1, std::min<int>(k_, static_cast<int>(count)));
    std::vector<std::pair<float, size_t>> dist(count);
    for (int e = 0; e < E; ++e) {
      float q[kFeature] = {obs.ee_pos[3 * e] - c[0], obs.ee_pos[3 * e + 1] - c[1], obs.ee_pos[3 * e + 2] - c[2],
                           static_cast<float>(time_weight_ * obs.t / horizon_)};
      for (size_t s = 0; s < count; ++s) {
        float d2 = 0;
        for (int j = 0; j < kFeature; ++j)
          d2 += (features_[s * kFeature + j] - q[j]) * (features_[s * kFeature + j] - q[j]);
        dist[s] = {d2, s};
      }
      std::partial_sort(dist.begin(), dist.begin() + k, dist.end());
      for (int n = 0; n < k; ++n)
        for (int j = 0; j < kTarget; ++j) action->values[4 * e + j] += targets_[dist[n].second * kTarget + j] / k;
    }
    return Status::success();
  }

 private:
  Status save(const std::string& path, long long k, double time_weight, double horizon) const {
    std::string bytes(kMagic, sizeof(kMagic));
    auto put = [&bytes](const void* p, size_t n) { bytes.append(static_cast<const char*>(p), n); };
    int64_t k64 = k, count = static_cast<int64_t>(features_.size() / kFeature);
    put(&k64, 8);
    put(&count, 8);
    put(&time_weight, 8);
    put(&horizon, 8);
    put(features_.data(), features_.size() * sizeof(float));
    put(targets_.data(), targets_.size() * sizeof(float));
    uint64_t sum = fnv1a64(bytes);
    put(&sum, 8);
    // temporary name, then rename: a killed run never leaves a complete-looking checkpoint
    const std::string tmp = path + ".tmp";
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
      if (!out) return Status::error(tmp + ": cannot write checkpoint");
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) return Status::error(path + ": cannot rename checkpoint into place: " + ec.message());
    return Status::success();
  }

  int k_ = 5;
  double time_weight_ = 0.1, horizon_ = 100;
  std::vector<float> features_, targets_;
};

PluginDescriptor describe() {
  PluginDescriptor d;
  d.kind = PluginKind::policy;
  d.name = "knn_bc";
  d.version = "1.0.0";
  d.doc = "example: k-nearest-neighbour behaviour cloning on end-effector position relative to the cloud";
  d.capabilities = {"bc"};
  d.params = param_specs();
  d.create_policy = [] { return std::make_unique<KnnBc>(); };
  return d;
}

}  // namespace

EQUIVBENCH_PLUGIN(describe())
