// The policy network of the equivact plugin: the encoder of either variant, the heads' wiring, and the
// forward pass from a cloud's features to each end-effector's velocity and gripper command. The plugin
// trains and acts through these; the network benchmarks (bench/nn_bench.cc) time the same code.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "train.h"
#include "vn.h"

namespace equivbench::nn::equivact {

// The encoder of either variant behind one interface.
struct Encoder : torch::nn::Module {
  explicit Encoder(const ConfigBlock& cfg) : scalar(variant(cfg) == "scalar") {
    const int64_t blocks = config_size(cfg, "blocks", 1, kMaxBlocks), knn = config_size(cfg, "knn", 1, kMaxKnn);
    config_size(cfg, "points", kMinPoints, kMaxPoints);
    if (scalar) {
      twin = register_module("twin", ScalarEncoder(config_size(cfg, "twin_width", 1, kMaxWidth), blocks, knn));
    } else {
      EncoderConfig c;
      c.hidden = config_size(cfg, "hidden", 1, kMaxWidth);
      c.out_channels = config_size(cfg, "out_channels", 1, kMaxWidth);
      c.blocks = blocks;
      c.knn = knn;
      const std::string context = cfg.value<std::string>("block_context", "cloud");
      if (context != "cloud" && context != "neighbours")
        throw std::invalid_argument(cfg.name("block_context") + " is '" + context + "', not cloud or neighbours");
      c.neighbour_context = context == "neighbours";
      vn = register_module("vn", VNEncoder(c));
    }
  }
  static std::string variant(const ConfigBlock& cfg) {
    const nlohmann::json& v = cfg.at("variant");
    if (v != "vn" && v != "scalar")
      throw std::invalid_argument(cfg.name("variant") + " is " + v.dump() + ", not vn or scalar");
    return v;
  }
  int64_t channels() const { return scalar ? twin->width : vn->cfg.out_channels; }
  bool scalar;
  VNEncoder vn{nullptr};
  ScalarEncoder twin{nullptr};
};

// How the heads are wired (stored in the checkpoint; a checkpoint without a key has the paper's wiring).
struct HeadConfig {
  int64_t velocity_hidden = 64, gripper_hidden = 32, effectors = 2;
  bool velocity_eef = false;      // head.velocity_input == local_eef
  bool velocity_global = false;   // head.velocity_global
  bool velocity_local = true;     // head.velocity_local
  bool velocity_position = true;  // head.eef_position (with velocity_eef)
  bool grip_eef = true;           // grip.eef_channels

  nlohmann::json to_json() const {
    return {{"velocity_hidden", velocity_hidden},
            {"gripper_hidden", gripper_hidden},
            {"effectors", effectors},
            {"velocity_input", velocity_eef ? "local_eef" : "local"},
            {"velocity_global", velocity_global},
            {"velocity_local", velocity_local},
            {"velocity_eef_position", velocity_position},
            {"grip_eef_channels", grip_eef}};
  }
  static HeadConfig from_json(const ConfigBlock& j) {
    HeadConfig h;
    h.velocity_hidden = config_size(j, "velocity_hidden", 1, kMaxWidth);
    h.gripper_hidden = config_size(j, "gripper_hidden", 1, kMaxWidth);
    h.effectors = j.contains("effectors") ? config_size(j, "effectors", 1, kMaxEffectors) : 2;
    h.velocity_eef = j.value<std::string>("velocity_input", "local") == "local_eef";
    h.velocity_global = j.value("velocity_global", false);
    h.velocity_local = j.value("velocity_local", true);
    h.velocity_position = j.value("velocity_eef_position", true);
    h.grip_eef = j.value("grip_eef_channels", true);
    return h;
  }
};

struct PolicyNet : torch::nn::Module {
  PolicyNet(const ConfigBlock& enc, const HeadConfig& h) : head(h) {
    encoder = register_module("encoder", std::make_shared<Encoder>(enc));
    const int64_t C = encoder->channels(), E = h.effectors;
    // a vector channel of the VN heads is one 3-vector; the scalar twin's heads take its 3 coordinates
    const int64_t per_vector = encoder->scalar ? 3 : 1;
    const int64_t eef_vectors = h.velocity_eef ? E + (h.velocity_position ? 1 : 0) : 0;
    const int64_t vel_in = (h.velocity_local ? C : 0) + per_vector * eef_vectors + (h.velocity_global ? C : 0);
    const int64_t grip_in = 2 * C + (h.grip_eef ? 2 * per_vector : 0);
    if (encoder->scalar) {
      svel = register_module("svel", ScalarVelocityHead(vel_in, h.velocity_hidden));
      sgrip = register_module("sgrip", ScalarGripperHead(grip_in, h.gripper_hidden));
    } else {
      vvel = register_module("vvel", VNVelocityHead(vel_in, h.velocity_hidden, 0.2));
      vgrip = register_module("vgrip", VNGripperHead(grip_in, h.gripper_hidden, 0.2));
    }
  }
  HeadConfig head;
  std::shared_ptr<Encoder> encoder;
  VNVelocityHead vvel{nullptr};
  VNGripperHead vgrip{nullptr};
  ScalarVelocityHead svel{nullptr};
  ScalarGripperHead sgrip{nullptr};
};

// What the heads need of a cloud, for either variant: per-point features, normalised points and the
// frame (c, s) of the normalisation.
struct Features {
  torch::Tensor local;   // VN [B, C, 3, N] or scalar [B, C, N]
  torch::Tensor global;  // VN Theta_R [B, C, 3] or scalar [B, C]
  torch::Tensor x;       // points in the normalised frame [B, N, 3]
  torch::Tensor world;   // points in the world [B, N, 3] (scalar variant)
  torch::Tensor c, s;    // [B, 3], [B]
};

Features encode(Encoder& enc, const torch::Tensor& cloud);

// Per end-effector: velocity in the head's units [B, E, 3] at the nearest point, gripper [B, E], and,
// when asked for, the whole velocity map [B, E, 3, N] (one map per end-effector; with the paper's
// local-only input the E maps are the same map).
struct HeadOutput {
  torch::Tensor map, velocity, gripper, nearest;
};

// The velocity branch's input for end-effector e at the points `pts` ([B, P] indices, or all points
// when undefined): the local features (head.velocity_local), then (local_eef) the offsets y^e' - x_n of every
// end-effector, own first, and y^e itself, then (velocity_global) the global feature. VN heads take these as vector
// channels [B, Cin, 3, P] in the normalised frame; the twin's as scalars [B, Cin, P] in the world.
torch::Tensor velocity_input(const PolicyNet& net, const Features& f, const torch::Tensor& y, int64_t e,
                             const torch::Tensor& pts);

// full_map: compute the velocity map at every point (training, for the weighted loss); otherwise only
// at each end-effector's nearest point (deployment).
HeadOutput heads(PolicyNet& net, const Features& f, const torch::Tensor& ee_world, bool full_map);

// The behaviour-cloning loss of a batch (docs/design/networks.md 6.4): each point's squared velocity error
// against the end-effector's target (in the head's units, [B, E, 3]) weighted by a Gaussian of its distance
// to that end-effector (variance sigma, normalised frame), plus grip_weight times the gripper's squared error
// against grip_target [B, E]. `out` needs the full map.
torch::Tensor bc_loss(const HeadOutput& out, const Features& f, const torch::Tensor& ee_world,
                      const torch::Tensor& target, const torch::Tensor& grip_target, double sigma, double grip_weight);

}  // namespace equivbench::nn::equivact
