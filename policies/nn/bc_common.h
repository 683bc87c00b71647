// Pieces the behaviour-cloning baselines share on top of train.h: proprioception, batch sampling,
// counting the pre-training data, and the Policy half that loads a checkpoint and acts (BcPolicy).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "train.h"

namespace equivbench::nn {

// End-effector world positions of frames [B, E, 3] -> proprioception [B, 3E].
inline torch::Tensor proprio(const torch::Tensor& ee) { return ee.reshape({ee.size(0), -1}); }

// Number of pre-training point clouds (frames over all members) in some datasets.
Status count_pretrain_clouds(const std::vector<std::string>& paths, int64_t* count);

// Observation tensors for act(): the cloud sampled to n points [1, n, 3] and ee [1, E, 3].
void observation_tensors(const Observation& obs, int64_t n, Rng& rng, torch::Tensor* cloud, torch::Tensor* ee);

// Predictions [1, E, 4] (velocity / v_ref, gripper) -> an Action in world units.
void write_bc_action(const torch::Tensor& prediction, double v_ref, Action* action);

// What a behaviour-cloning baseline's Policy shares (pointnet_bc, pointcontrast_bc): its network, the
// checkpoint's configuration and velocity scale, the point-draw stream of act(), load() and act(). A
// baseline says how its network is built from a checkpoint's configuration and how it predicts.
template <typename Net>
class BcPolicy : public Policy {
 public:
  Status load(const std::string& checkpoint, const ParamMap&, int threads) override {
    auto configure = [this](const nlohmann::json& cfg) {
      v_ref_ = config_scale(cfg, "v_ref");
      config_size(cfg, "points", kMinPoints, kMaxPoints);
      return make_net(cfg);
    };
    if (Status s = load_policy_checkpoint<Net>(checkpoint, kind_, configure, &net_, &config_); !s) return s;
    net_->eval();
    set_threads(threads);
    return Status::success();
  }

  void reset(uint64_t seed) override { rng_ = Rng(seed); }

  Status act(const Observation& obs, Action* action) override try {
    if (!net_) return Status::error(kind_ + ": act before load or train");
    if (obs.num_points() == 0) return Status::error(kind_ + ": empty observation cloud");
    torch::NoGradGuard no_grad;
    torch::Tensor cloud, ee;
    observation_tensors(obs, config_.at("points").get<int64_t>(), rng_, &cloud, &ee);
    write_bc_action(predict(cloud, ee), v_ref_, action);
    return Status::success();
  } catch (const std::exception& e) {
    return Status::error(kind_ + " act: " + e.what());
  }

 protected:
  explicit BcPolicy(std::string kind) : kind_(std::move(kind)) {}
  // The network a checkpoint's configuration describes (throws on a missing field).
  virtual std::shared_ptr<Net> make_net(const nlohmann::json& cfg) const = 0;
  // Predictions [1, E, 4] for one observation (cloud [1, n, 3], end effectors [1, E, 3]).
  virtual torch::Tensor predict(const torch::Tensor& cloud, const torch::Tensor& ee) = 0;

  std::string kind_;  // the checkpoint kind and the prefix of messages
  std::shared_ptr<Net> net_;
  nlohmann::json config_;
  double v_ref_ = 1.0;
  Rng rng_{0};
};

}  // namespace equivbench::nn
