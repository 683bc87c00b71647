// What every learned policy shares (docs/design/networks.md 5, 8, 9): reading datasets into tensors, the
// SIM(3) augmentations, the optimiser with warm-up and cosine decay, gradient clipping and
// non-finite-step skipping, thread setup, and checkpoints that carry their configuration.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <torch/torch.h>
#include <nlohmann/json.hpp>

#include "equivbench/interfaces.h"
#include "equivbench/random.h"

namespace equivbench::nn {

// Sets LibTorch's intra-op threads (it starts with one) and one inter-op thread.
void set_threads(int threads);

// All demonstration frames of some datasets, as tensors (float32, CPU).
struct DemoFrames {
  torch::Tensor points;   // [F, N, 3]
  torch::Tensor ee;       // [F, E, 3]
  torch::Tensor actions;  // [F, E, 4]: velocity, gripper command
  torch::Tensor gripper;  // [F, E]: observed gripper state
  std::vector<int> demo;  // demo index of each frame
  int64_t frames() const { return points.defined() ? points.size(0) : 0; }
};
Status load_demo_frames(const std::vector<std::string>& paths, DemoFrames* out);

// Pre-training pairs: two members of one group at the same frame.
struct PretrainData {
  std::vector<std::vector<torch::Tensor>> points;  // [group][member] -> [F, N, 3]
  std::vector<std::vector<torch::Tensor>> mesh;    // [group][member] -> [F, V, 3]
  struct Pair {
    int group, frame;
  };
  std::vector<Pair> pairs;
};
Status load_pretrain(const std::vector<std::string>& paths, PretrainData* out);

// x -> R_z S (x - p) + p + t on points; v -> R_z S v on vectors (docs/design/networks.md 8).
struct SimTransform {
  torch::Tensor linear;                                // [3, 3] = R_z S
  torch::Tensor pivot, shift;                          // [3]
  torch::Tensor points(const torch::Tensor& x) const;  // [..., 3]
  torch::Tensor vectors(const torch::Tensor& v) const;
};
SimTransform random_transform(Rng& rng, bool yaw, bool scale, bool translate,
                              const std::array<double, 3>& pivot = {0, 0, 0});

// n rows of x [N, 3] drawn uniformly without replacement (all of them when n >= N).
torch::Tensor sample_rows(const torch::Tensor& x, int64_t n, Rng& rng);
torch::Tensor sample_indices(int64_t total, int64_t n, Rng& rng);

// Adam with 2% linear warm-up then cosine decay to 1% of lr, global gradient-norm clip, and
// non-finite losses skipped (10 in a row abort with a message).
// Parameters trained at a fraction of the schedule's learning rate (a pre-trained encoder fine-tuned
// gently beside heads trained from scratch).
struct ParamGroup {
  std::vector<torch::Tensor> params;
  double lr_scale = 1.0;
};

class Trainer {
 public:
  Trainer(std::vector<torch::Tensor> params, double lr, int64_t steps, double clip = 4.0);
  // Adam over several groups, each at lr_scale times the schedule; the gradient is clipped over all.
  Trainer(std::vector<ParamGroup> groups, double lr, int64_t steps, double clip = 4.0);
  // One step on `loss`; returns false (and counts) when the loss is not finite.
  bool step(const torch::Tensor& loss);
  double lr_at(int64_t step) const;
  int64_t skipped() const { return skipped_; }
  Status status() const;

 private:
  std::vector<torch::Tensor> params_;
  std::vector<double> lr_scales_;  // per Adam parameter group
  torch::optim::Adam adam_;
  double lr_;
  int64_t steps_, step_ = 0, skipped_ = 0, skipped_in_row_ = 0;
  double clip_;
};

// A checkpoint: the module's tensors and the JSON configuration that made it, in one LibTorch
// archive, written under a temporary name and renamed into place.
Status save_checkpoint(const std::string& path, torch::nn::Module& module, const nlohmann::json& config);
// Reads the configuration only (to build the right module), refusing truncated or foreign files.
Status read_checkpoint_config(const std::string& path, nlohmann::json* config);
Status load_checkpoint(const std::string& path, torch::nn::Module& module);
// read_checkpoint_config, refusing a checkpoint whose "kind" is not `kind` (another plugin's).
Status read_checkpoint_of_kind(const std::string& path, const std::string& kind, nlohmann::json* config);

// A block of a checkpoint's configuration and its place in it, so that an error names the whole key
// ("head.h1", not "h1"): the top level converts implicitly, block("head") descends. Reading a key
// that is missing, or descending into one that is not an object, throws std::invalid_argument naming it.
class ConfigBlock {
 public:
  ConfigBlock(const nlohmann::json& top) : json_(&top) {}  // NOLINT(google-explicit-constructor): the top level
  ConfigBlock block(const std::string& key) const;
  const nlohmann::json& at(const std::string& key) const;
  bool contains(const std::string& key) const { return json_->is_object() && json_->contains(key); }
  // a key that checkpoints of earlier plugin versions do not have, with the value those behaved as
  template <typename T>
  T value(const std::string& key, const T& absent) const {
    return contains(key) ? json_->at(key).get<T>() : absent;
  }
  std::string name(const std::string& key) const { return prefix_ + key; }

 private:
  ConfigBlock(const nlohmann::json& j, std::string prefix) : json_(&j), prefix_(std::move(prefix)) {}
  const nlohmann::json* json_;
  std::string prefix_;
};

// Sizes and scales read from a checkpoint's configuration: outside [lo, hi] (or, for config_scale, not a
// positive finite number) they throw std::invalid_argument naming the key. A damaged or hand-edited
// configuration must not build a network of absurd size, nor one that computes garbage (no neighbours,
// no points, a zero velocity scale).
int64_t config_size(const ConfigBlock& cfg, const std::string& key, int64_t lo, int64_t hi);
double config_scale(const ConfigBlock& cfg, const std::string& key);
// The bounds the networks of this tree use for their configurations.
inline constexpr int64_t kMaxWidth = 4096, kMaxBlocks = 64, kMaxKnn = 64, kMinPoints = 16, kMaxPoints = 1 << 16,
                         kMaxEffectors = 8;

// The name and shape of every parameter and buffer of a module.
using TensorShapes = std::vector<std::pair<std::string, std::vector<int64_t>>>;
TensorShapes tensor_shapes(torch::nn::Module& module);
// Every parameter and buffer of `loaded` has the shape it was built with (`built`) and finite values; else
// an error naming the first that does not. LibTorch's module load replaces tensors whole, whatever their
// shape, so a configuration that does not describe the stored weights would otherwise go unnoticed.
Status check_loaded_weights(const std::string& path, const TensorShapes& built, torch::nn::Module& loaded);

// A policy's checkpoint of `kind`, loaded: `configure` builds the network from the configuration (and
// reads whatever else the policy keeps from it; a missing or out-of-range field throws, reported as an
// invalid configuration naming the file), then the weights are loaded into it and checked against the
// shapes it was built with. *net and *config are set only on success.
template <typename Module>
Status load_policy_checkpoint(const std::string& path, const std::string& kind,
                              const std::function<std::shared_ptr<Module>(const nlohmann::json&)>& configure,
                              std::shared_ptr<Module>* net, nlohmann::json* config) {
  nlohmann::json cfg;
  if (Status s = read_checkpoint_of_kind(path, kind, &cfg); !s) return s;
  std::shared_ptr<Module> built;
  try {
    built = configure(cfg);
  } catch (const std::exception& e) {
    std::string what = e.what();
    return Status::error(path + ": invalid configuration: " + what.substr(0, what.find('\n')));
  }
  const TensorShapes built_shapes = tensor_shapes(*built);
  if (Status s = load_checkpoint(path, *built); !s) return s;
  if (Status s = check_loaded_weights(path, built_shapes, *built); !s) return s;
  *net = std::move(built);
  *config = std::move(cfg);
  return Status::success();
}

// Copies parameters and buffers (BN statistics) of one module into another of the same shape.
void copy_module_state(torch::nn::Module& from, torch::nn::Module& to);

// Progress every `every` steps through ctx.progress, with the loss.
void report_progress(const TrainContext& ctx, int64_t step, int64_t steps, double loss, const std::string& what,
                     double base = 0.0, double span = 1.0);

}  // namespace equivbench::nn
