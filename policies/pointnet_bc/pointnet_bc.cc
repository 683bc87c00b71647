// PointNet+BC and PointNet+BC_aug (paper V.A (1)-(2); docs/design/networks.md 7.3, 8): a PointNet encoder and an
// MLP head on the global feature and the end-effector positions, trained by behaviour cloning on
// the demonstrations; _aug adds yaw, non-uniform scale and translation copies of each demo so that
// the amount of data equals EquivAct's (pre-training clouds plus demonstration frames).
#include <cmath>
#include <filesystem>

#include "bc_common.h"
#include "equivbench/interfaces.h"
#include "equivbench/params.h"
#include "pointnet.h"
#include "train.h"

namespace {

using namespace equivbench;
using namespace equivbench::nn;
using nlohmann::json;
namespace fs = std::filesystem;

std::vector<ParamSpec> specs() {
  return {
      {"pointnet.a", ParamType::integer, "32", "first shared layer width"},
      {"pointnet.b", ParamType::integer, "64", "second shared layer width"},
      {"pointnet.global", ParamType::integer, "256", "global feature width G"},
      {"pointnet.tnets", ParamType::boolean, "false", "input and feature T-Nets"},
      {"head.h1", ParamType::integer, "128", "first head layer width"},
      {"head.h2", ParamType::integer, "128", "second head layer width"},
      {"policy.points", ParamType::integer, "1024", "points drawn from each observation"},
      {"policy.steps", ParamType::integer, "20000", "training steps"},
      {"policy.batch", ParamType::integer, "32", "frames per step"},
      {"policy.lr", ParamType::number, "0.001", "learning rate"},
      {"augment", ParamType::boolean, "false", "pose + scale augmented copies of the demos (PointNet+BC_aug)"},
      {"augment.copies", ParamType::text, "auto", "copies per demo; auto = round(pre-training clouds / demo frames)"},
      {"loss.grip_weight", ParamType::number, "0.05", "weight of the gripper loss"},
  };
}

struct Net : torch::nn::Module {
  Net(const PointNetConfig& pc, int64_t h1, int64_t h2, int64_t E) {
    encoder = register_module("encoder", PointNet(pc));
    head = register_module("head", BcHead(pc.global + 3 * E, h1, h2, E));
  }
  torch::Tensor forward(const torch::Tensor& cloud, const torch::Tensor& ee, torch::Tensor* reg) {
    return head->forward(torch::cat({encoder->forward(cloud, reg), proprio(ee)}, 1));
  }
  PointNet encoder{nullptr};
  BcHead head{nullptr};
};

PointNetConfig pointnet_config(const ConfigBlock& j) {
  PointNetConfig c;
  c.a = config_size(j, "a", 1, kMaxWidth);
  c.b = config_size(j, "b", 1, kMaxWidth);
  c.global = config_size(j, "global", 1, kMaxWidth);
  c.tnets = j.at("tnets").get<bool>();
  return c;
}

class PointNetBc final : public BcPolicy<Net> {
 public:
  PointNetBc() : BcPolicy("pointnet_bc") {}

  Status train(const TrainContext& ctx, std::string* checkpoint) override try {
    Params p(ctx.params, specs());
    set_threads(ctx.threads);
    torch::manual_seed(ctx.seed);
    DemoFrames demos;
    if (Status s = load_demo_frames(ctx.demo_datasets, &demos); !s) return s;
    const int64_t F = demos.frames(), E = demos.ee.size(1), npts = p.integer("policy.points");
    int64_t copies = 0;
    if (p.boolean("augment")) {
      if (p.text("augment.copies") == "auto") {
        int64_t clouds = 0;
        if (Status s = count_pretrain_clouds(ctx.pretrain_datasets, &clouds); !s) return s;
        copies = std::llround(static_cast<double>(clouds) / F);  // total ~ |D_sim| + |D_demo|
      } else {
        copies = std::stoll(p.text("augment.copies"));
      }
    }
    const json pc = {{"a", p.integer("pointnet.a")},
                     {"b", p.integer("pointnet.b")},
                     {"global", p.integer("pointnet.global")},
                     {"tnets", p.boolean("pointnet.tnets")}};
    net_ = std::make_shared<Net>(pointnet_config(pc), p.integer("head.h1"), p.integer("head.h2"), E);
    net_->train();
    v_ref_ = world_v_ref(demos.actions);
    const double grip_weight = p.number("loss.grip_weight");
    const int64_t steps = p.integer("policy.steps"), batch = p.integer("policy.batch");
    Trainer trainer(net_->parameters(), p.number("policy.lr"), steps);
    Rng rng(ctx.seed, "pointnet_bc");
    double first = -1, last = 0;
    for (int64_t step = 0; step < steps; ++step) {
      std::vector<torch::Tensor> clouds, ees, acts;
      for (int64_t k = 0; k < batch; ++k) {
        const int64_t f = static_cast<int64_t>(rng.below(F));
        auto cloud = sample_rows(demos.points[f], npts, rng);
        auto ee = demos.ee[f];
        auto act = demos.actions[f].clone();
        const int64_t copy = copies > 0 ? static_cast<int64_t>(rng.below(copies + 1)) : 0;
        if (copy > 0) {  // one transform per (demo, copy), shared by all its frames, regenerated from the seed
          Rng t_rng(ctx.seed, "augment_" + std::to_string(demos.demo[f]) + "_" + std::to_string(copy));
          const SimTransform t = random_transform(t_rng, true, true, true);
          cloud = t.points(cloud);
          ee = t.points(ee);
          using torch::indexing::Slice;
          act.index_put_({Slice(), Slice(0, 3)}, t.vectors(act.index({Slice(), Slice(0, 3)})));
        }
        clouds.push_back(cloud);
        ees.push_back(ee);
        acts.push_back(act);
      }
      torch::Tensor reg;
      const auto pred = net_->forward(torch::stack(clouds), torch::stack(ees), &reg);
      const auto loss = bc_loss(pred, torch::stack(acts), v_ref_, grip_weight) + reg;
      const double value = loss.item<double>();
      trainer.step(loss);
      if (Status s = trainer.status(); !s) return s;
      if (first < 0) first = value;
      last = value;
      report_progress(ctx, step, steps, value, copies ? "training (augmented)" : "training");
    }
    net_->eval();
    if (ctx.log)
      ctx.log("pointnet_bc training: loss " + std::to_string(first) + " -> " + std::to_string(last) + ", " +
              std::to_string(copies) + " augmented copies per demo");
    config_ = {{"kind", "pointnet_bc"},
               {"pointnet", pc},
               {"head", {{"h1", p.integer("head.h1")}, {"h2", p.integer("head.h2")}}},
               {"effectors", E},
               {"points", npts},
               {"v_ref", v_ref_},
               {"copies", copies},
               {"first_loss", first},
               {"last_loss", last}};
    *checkpoint = (fs::path(ctx.out_dir) / "policy.pt").string();
    return save_checkpoint(*checkpoint, *net_, config_);
  } catch (const std::exception& e) {
    return Status::error(std::string("pointnet_bc training: ") + e.what());
  }

 private:
  std::shared_ptr<Net> make_net(const json& cfg) const override {
    const ConfigBlock top(cfg), head = top.block("head");
    return std::make_shared<Net>(pointnet_config(top.block("pointnet")), config_size(head, "h1", 1, kMaxWidth),
                                 config_size(head, "h2", 1, kMaxWidth),
                                 config_size(cfg, "effectors", 1, kMaxEffectors));
  }
  torch::Tensor predict(const torch::Tensor& cloud, const torch::Tensor& ee) override {
    return net_->forward(cloud, ee, nullptr);
  }
};

PluginDescriptor describe() {
  PluginDescriptor d;
  d.kind = PluginKind::policy;
  d.name = "pointnet_bc";
  d.version = "1.0.0";
  d.doc = "PointNet+BC (and PointNet+BC_aug with augment: true): PointNet encoder and MLP head, behaviour cloning";
  d.capabilities = {"bc"};
  d.params = specs();
  d.libraries = {std::string("libtorch ") + TORCH_VERSION};
  d.create_policy = [] { return std::make_unique<PointNetBc>(); };
  return d;
}

}  // namespace

EQUIVBENCH_PLUGIN(describe())
