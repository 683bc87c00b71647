// PointContrast+BC and PointContrast_aug+BC (paper V.A (3)-(4); docs/design/networks.md 5, 7.1, 8): a
// non-equivariant point backbone pre-trained with point-level PointInfoNCE on the pre-training pairs,
// frozen, then an MLP head on its pooled features and the end-effector positions.
//
// Two backbones, chosen by the recipe: PointContrast's own kind of network, a sparse-convolution U-Net of
// the Res16UNet family on voxelised clouds (recipes unet_point, unet_point_aug; the paper profile uses
// PointContrast's Res16UNet34C), and the scalar twin of our VN encoder (twin_point, twin_point_aug), the
// substitution earlier reports made, kept so that the report shows what the backbone changes.
#include <cmath>
#include <filesystem>

#include "bc_common.h"
#include "equivbench/interfaces.h"
#include "equivbench/params.h"
#include "minkunet.h"
#include "pointnet.h"
#include "train.h"
#include "vn.h"

namespace {

using namespace equivbench;
using namespace equivbench::nn;
using nlohmann::json;
namespace fs = std::filesystem;

std::vector<ParamSpec> twin_specs() {
  return {
      {"twin.width", ParamType::integer, "40", "backbone width H_s = C_s"},
      {"encoder.blocks", ParamType::integer, "4", "backbone blocks"},
      {"encoder.knn", ParamType::integer, "8", "neighbours K of the edge layer"},
      {"encoder.points", ParamType::integer, "1024", "points drawn from each cloud"},
  };
}

std::vector<ParamSpec> unet_specs() {
  return {
      {"unet.layout", ParamType::text, "res16unet34c", "res16unet14a, res16unet18a or res16unet34c"},
      {"unet.width_divisor", ParamType::integer, "1", "every width of the layout divided by this"},
      {"unet.channels", ParamType::integer, "32", "per-point output features (PointContrast's 32)"},
      {"unet.voxel", ParamType::number, "0.01", "voxel edge in metres (or in cloud radii, with unet.voxel_relative)"},
      {"unet.voxel_relative", ParamType::boolean, "false", "voxel edge relative to each cloud's RMS radius"},
      {"encoder.points", ParamType::integer, "1024", "points drawn from each cloud"},
  };
}

std::vector<ParamSpec> contrast_specs() {
  return {
      {"nce.tau", ParamType::number, "0.07", "PointInfoNCE temperature"},
      {"nce.include_positive", ParamType::boolean, "false", "include the positive in the denominator"},
      {"nce.points", ParamType::integer, "4096", "matched vertices P per pair"},
      {"match.radius", ParamType::number, "0.1", "r_match in units of each cloud's mean radius"},
      {"pretrain.steps", ParamType::integer, "20000", "pre-training steps"},
      {"pretrain.batch", ParamType::integer, "16", "pairs per step"},
      {"pretrain.lr", ParamType::number, "0.0003", "pre-training learning rate"},
      {"pretrain.holdout", ParamType::number, "0.1", "share of pairs held out for the correspondence accuracy"},
  };
}

std::vector<ParamSpec> with(std::vector<ParamSpec> a, const std::vector<ParamSpec>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

std::vector<ParamSpec> twin_recipe_specs() {
  return with(with(twin_specs(), {{"proj.dim", ParamType::integer, "32", "contrastive projection width D"}}),
              contrast_specs());
}
std::vector<ParamSpec> unet_recipe_specs() { return with(unet_specs(), contrast_specs()); }

std::vector<ParamSpec> policy_specs() {
  return {
      {"head.h1", ParamType::integer, "128", "first head layer width"},
      {"head.h2", ParamType::integer, "128", "second head layer width"},
      {"policy.steps", ParamType::integer, "20000", "training steps"},
      {"policy.batch", ParamType::integer, "32", "frames per step"},
      {"policy.lr", ParamType::number, "0.001", "learning rate"},
      {"loss.grip_weight", ParamType::number, "0.05", "weight of the gripper loss"},
  };
}

// What a backbone is, as a recipe's parameters set it and a checkpoint's configuration records it.
struct BackboneConfig {
  bool unet = false;
  int64_t points = 1024;
  // twin
  int64_t width = 40, blocks = 4, knn = 8;
  // U-Net
  std::string layout = "res16unet34c";
  int64_t width_divisor = 1, channels = 32;
  double voxel = 0.01;
  bool voxel_relative = false;

  int64_t features() const { return unet ? channels : width; }

  static BackboneConfig from_params(const Params& p, bool unet) {
    BackboneConfig b;
    b.unet = unet;
    b.points = p.integer("encoder.points");
    if (unet) {
      b.layout = p.text("unet.layout");
      b.width_divisor = p.integer("unet.width_divisor");
      b.channels = p.integer("unet.channels");
      b.voxel = p.number("unet.voxel");
      b.voxel_relative = p.boolean("unet.voxel_relative");
    } else {
      b.width = p.integer("twin.width");
      b.blocks = p.integer("encoder.blocks");
      b.knn = p.integer("encoder.knn");
    }
    return b;
  }
  // A checkpoint's "backbone" block; the twin when it has none (checkpoints of plugin version 1).
  static BackboneConfig from_json(const ConfigBlock& cfg) {
    BackboneConfig b;
    b.unet = cfg.value<std::string>("backbone", "twin") == "unet";
    b.points = config_size(cfg, "points", kMinPoints, kMaxPoints);
    if (b.unet) {
      b.layout = cfg.at("layout").get<std::string>();
      b.width_divisor = config_size(cfg, "width_divisor", 1, 256);
      b.channels = config_size(cfg, "channels", 1, kMaxWidth);
      b.voxel = config_scale(cfg, "voxel");
      b.voxel_relative = cfg.at("voxel_relative").get<bool>();
    } else {
      b.width = config_size(cfg, "width", 1, kMaxWidth);
      b.blocks = config_size(cfg, "blocks", 1, kMaxBlocks);
      b.knn = config_size(cfg, "knn", 1, kMaxKnn);
    }
    return b;
  }
  json to_json() const {
    json j = {{"backbone", unet ? "unet" : "twin"}, {"points", points}};
    if (unet) {
      j.update({{"layout", layout},
                {"width_divisor", width_divisor},
                {"channels", channels},
                {"voxel", voxel},
                {"voxel_relative", voxel_relative}});
    } else {
      j.update({{"width", width}, {"blocks", blocks}, {"knn", knn}});
    }
    return j;
  }
};

// The backbone, registered in the module that owns it: per-point features [B, N, C] of clouds [B, N, 3].
// The twin keeps the name plugin version 1 gave it ("backbone"), so that version's checkpoints still load.
struct Backbone {
  Backbone(torch::nn::Module& owner, const BackboneConfig& b) {
    if (b.unet)
      unet = owner.register_module(
          "unet", VoxelUNet(unet_layout(b.layout, b.width_divisor), b.channels, b.voxel, b.voxel_relative));
    else
      twin = owner.register_module("backbone", ScalarEncoder(b.width, b.blocks, b.knn));
  }
  torch::Tensor point_features(const torch::Tensor& clouds) {
    return unet ? unet->forward(clouds) : twin->forward(clouds).F.transpose(1, 2);
  }
  // concat(max_N F, mean_N F) [B, 2C]. The twin pools its own [B, C, N] layout rather than
  // point_features' transposed view, whose mean may sum in another order and redraw version 1's cells.
  torch::Tensor pooled(const torch::Tensor& clouds) {
    if (unet) {
      const auto f = unet->forward(clouds);
      return torch::cat({std::get<0>(f.max(1)), f.mean(1)}, 1);
    }
    const auto f = twin->forward(clouds).F;  // [B, C, N]
    return torch::cat({std::get<0>(f.max(2)), f.mean(2)}, 1);
  }
  torch::nn::Module& module() { return unet ? static_cast<torch::nn::Module&>(*unet) : *twin; }
  ScalarEncoder twin{nullptr};
  VoxelUNet unet{nullptr};
};

// Pre-training: the backbone and, for the twin, a linear projection (PointContrast's U-Net has none: its
// normalised outputs are the contrastive features).
struct PretrainNet : torch::nn::Module {
  PretrainNet(const BackboneConfig& b, int64_t proj_dim) : backbone(*this, b) {
    if (!b.unet) proj = register_module("proj", torch::nn::Linear(b.width, proj_dim));
  }
  // unit-length contrastive features [P, D] of some points' backbone features [P, C]
  torch::Tensor contrastive(const torch::Tensor& point_features) {
    return safe_normalize(proj ? proj->forward(point_features) : point_features, 1);
  }
  Backbone backbone;
  torch::nn::Linear proj{nullptr};
};

struct PolicyNet : torch::nn::Module {
  PolicyNet(const BackboneConfig& b, int64_t h1, int64_t h2, int64_t E) : backbone(*this, b) {
    head = register_module("head", BcHead(2 * b.features() + 3 * E, h1, h2, E));
  }
  torch::Tensor pooled(const torch::Tensor& clouds) { return backbone.pooled(clouds); }
  Backbone backbone;
  BcHead head{nullptr};
};

// For each vertex, the nearest point of the cloud and its distance over the cloud's mean radius.
void nearest_points(const torch::Tensor& cloud, const torch::Tensor& verts, torch::Tensor* idx, torch::Tensor* dist) {
  const auto d = torch::cdist(verts, cloud);  // [V, N]
  auto [value, index] = d.min(1);
  const auto radius = torch::clamp_min(safe_norm(cloud - cloud.mean(0, true), 1, false).mean(), 1e-8);
  *idx = index;
  *dist = value / radius;
}

bool is_unet_recipe(const std::string& recipe) { return recipe == "unet_point" || recipe == "unet_point_aug"; }

class PointContrastBc final : public BcPolicy<PolicyNet> {
 public:
  PointContrastBc() : BcPolicy("pointcontrast_bc") {}

  Status pretrain(const TrainContext& ctx, std::string* checkpoint) override try {
    const bool unet = is_unet_recipe(ctx.recipe);
    if (!unet && ctx.recipe != "twin_point" && ctx.recipe != "twin_point_aug")
      return Status::error("pointcontrast_bc has no recipe '" + ctx.recipe + "'");
    Params p(ctx.params, unet ? unet_recipe_specs() : twin_recipe_specs());
    const bool augment = ctx.recipe == "twin_point_aug" || ctx.recipe == "unet_point_aug";
    set_threads(ctx.threads);
    torch::manual_seed(ctx.seed);
    PretrainData data;
    if (Status s = load_pretrain(ctx.pretrain_datasets, &data); !s) return s;
    const BackboneConfig bb = BackboneConfig::from_params(p, unet);
    const int64_t proj_dim = unet ? bb.channels : p.integer("proj.dim");
    PretrainNet net(bb, proj_dim);
    net.train();
    Rng rng(ctx.seed, "pointcontrast");
    std::vector<size_t> order(data.pairs.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    for (size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
    const size_t held =
        std::min(order.size() - 1, static_cast<size_t>(std::ceil(p.number("pretrain.holdout") * order.size())));
    const std::vector<size_t> holdout(order.begin(), order.begin() + held), train(order.begin() + held, order.end());
    const int64_t npts = bb.points, nverts = p.integer("nce.points"), batch = p.integer("pretrain.batch");
    const double tau = p.number("nce.tau"), radius = p.number("match.radius");
    const bool with_positive = p.boolean("nce.include_positive");
    // One batch of pairs: both members' clouds [b, N, 3] and, per pair, the rows of the matched observed
    // points in each; pairs with fewer than 16 matched vertices are left out and counted.
    struct PairBatch {
      std::vector<torch::Tensor> c1, c2, rows1, rows2;
    };
    auto draw_pair = [&](const PretrainData::Pair& pair, Rng& r, PairBatch* out) {
      const int first = static_cast<int>(r.below(2));
      auto c1 = sample_rows(data.points[pair.group][first][pair.frame], npts, r);
      auto c2 = sample_rows(data.points[pair.group][1 - first][pair.frame], npts, r);
      auto m1 = data.mesh[pair.group][first][pair.frame], m2 = data.mesh[pair.group][1 - first][pair.frame];
      if (augment) {  // Siamese pose augmentation, independent per member
        const SimTransform t1 = random_transform(r, true, false, true), t2 = random_transform(r, true, false, true);
        c1 = t1.points(c1);
        m1 = t1.points(m1);
        c2 = t2.points(c2);
        m2 = t2.points(m2);
      }
      torch::Tensor i1, d1, i2, d2;
      nearest_points(c1, m1, &i1, &d1);
      nearest_points(c2, m2, &i2, &d2);
      const auto matched = torch::nonzero((d1 < radius) & (d2 < radius)).squeeze(1);
      if (matched.size(0) < 16) return false;
      const auto pick = matched.index_select(0, sample_indices(matched.size(0), nverts, r));
      out->c1.push_back(c1);
      out->c2.push_back(c2);
      out->rows1.push_back(i1.index_select(0, pick));
      out->rows2.push_back(i2.index_select(0, pick));
      return true;
    };
    // The matched features of every pair of a batch. The U-Net runs both members of every pair in one
    // forward pass (one set of kernel maps, batch norm over the batch, as PointContrast trains); the twin
    // runs one cloud at a time, as plugin version 1 did, so that its results stand.
    auto matched_features = [&](const PairBatch& b, std::vector<torch::Tensor>* z1, std::vector<torch::Tensor>* z2) {
      const int64_t n = static_cast<int64_t>(b.c1.size());
      torch::Tensor f;  // [2n, N, C]
      if (unet) {
        std::vector<torch::Tensor> clouds(b.c1);
        clouds.insert(clouds.end(), b.c2.begin(), b.c2.end());
        f = net.backbone.point_features(torch::stack(clouds));
      }
      auto features = [&](int64_t row, const torch::Tensor& cloud) {
        return unet ? f[row] : net.backbone.point_features(cloud.unsqueeze(0))[0];
      };
      for (int64_t k = 0; k < n; ++k) {
        z1->push_back(net.contrastive(features(k, b.c1[k]).index_select(0, b.rows1[k])));
        z2->push_back(net.contrastive(features(n + k, b.c2[k]).index_select(0, b.rows2[k])));
      }
    };
    const int64_t steps = p.integer("pretrain.steps");
    Trainer trainer(net.parameters(), p.number("pretrain.lr"), steps);
    double first_loss = -1, last_loss = 0;
    int64_t skipped_pairs = 0;
    for (int64_t step = 0; step < steps; ++step) {
      PairBatch pb;
      for (int64_t k = 0; k < batch; ++k)
        if (!draw_pair(data.pairs[train[rng.below(train.size())]], rng, &pb)) ++skipped_pairs;
      if (pb.c1.empty()) continue;
      std::vector<torch::Tensor> z1, z2, losses;
      matched_features(pb, &z1, &z2);
      for (size_t k = 0; k < z1.size(); ++k) losses.push_back(point_info_nce(z1[k], z2[k], tau, with_positive));
      const auto loss = torch::stack(losses).mean();
      const double value = loss.item<double>();
      trainer.step(loss);
      if (Status s = trainer.status(); !s) return s;
      if (first_loss < 0) first_loss = value;
      last_loss = value;
      report_progress(ctx, step, steps, value, "pre-training " + ctx.recipe);
    }
    net.eval();
    double accuracy = 0, chance = 0;
    int counted = 0;
    {
      torch::NoGradGuard no_grad;
      Rng eval_rng(ctx.seed, "pointcontrast_eval");
      const auto& pool = holdout.empty() ? train : holdout;
      PairBatch pb;
      for (int64_t k = 0; k < batch; ++k) draw_pair(data.pairs[pool[eval_rng.below(pool.size())]], eval_rng, &pb);
      if (!pb.c1.empty()) {
        std::vector<torch::Tensor> z1, z2;
        matched_features(pb, &z1, &z2);
        for (size_t k = 0; k < z1.size(); ++k) {
          accuracy += correspondence_accuracy(z1[k], z2[k]);
          chance += 1.0 / z1[k].size(0);
          ++counted;
        }
      }
    }
    if (counted) {
      accuracy /= counted;
      chance /= counted;
    }
    if (ctx.log)
      ctx.log("pre-training " + ctx.recipe + ": loss " + std::to_string(first_loss) + " -> " +
              std::to_string(last_loss) + ", held-out correspondence accuracy " + std::to_string(accuracy) +
              " (chance " + std::to_string(chance) + "), " + std::to_string(skipped_pairs) +
              " pairs skipped with fewer than 16 matches");
    json config = bb.to_json();
    config.update({{"kind", "pointcontrast_pretrain"},
                   {"recipe", ctx.recipe},
                   {"proj_dim", proj_dim},
                   {"first_loss", first_loss},
                   {"last_loss", last_loss},
                   {"holdout_accuracy", accuracy},
                   {"skipped_pairs", skipped_pairs}});
    *checkpoint = (fs::path(ctx.out_dir) / "backbone.pt").string();
    return save_checkpoint(*checkpoint, net, config);
  } catch (const std::exception& e) {
    return Status::error(std::string("pointcontrast_bc pre-training: ") + e.what());
  }

  Status train(const TrainContext& ctx, std::string* checkpoint) override try {
    Params p(ctx.params, policy_specs());
    set_threads(ctx.threads);
    torch::manual_seed(ctx.seed);
    if (ctx.pretrained.empty())
      return Status::error("pointcontrast_bc: the frozen backbone needs a pre-training recipe");
    json pcfg;
    if (Status s = read_checkpoint_config(ctx.pretrained, &pcfg); !s) return s;
    BackboneConfig bb;
    try {
      bb = BackboneConfig::from_json(pcfg);
    } catch (const std::exception& e) {
      return Status::error(ctx.pretrained + ": invalid configuration: " + e.what());
    }
    PretrainNet pre(bb, pcfg.at("proj_dim"));
    if (Status s = load_checkpoint(ctx.pretrained, pre); !s) return s;
    DemoFrames demos;
    if (Status s = load_demo_frames(ctx.demo_datasets, &demos); !s) return s;
    const int64_t F = demos.frames(), E = demos.ee.size(1);
    net_ = std::make_shared<PolicyNet>(bb, p.integer("head.h1"), p.integer("head.h2"), E);
    copy_module_state(pre.backbone.module(), net_->backbone.module());  // frozen, with its BN statistics
    net_->backbone.module().eval();
    // frozen features: computed once per frame (fixed point draws per frame); the U-Net in chunks of
    // frames, the twin one frame at a time as plugin version 1 did
    torch::Tensor pooled;
    {
      torch::NoGradGuard no_grad;
      const int64_t kChunk = bb.unet ? 64 : 1;
      std::vector<torch::Tensor> clouds, rows;
      for (int64_t f = 0; f < F; ++f) {
        Rng frame_rng(ctx.seed, "frame_" + std::to_string(f));
        clouds.push_back(sample_rows(demos.points[f], bb.points, frame_rng));
        if (static_cast<int64_t>(clouds.size()) == kChunk || f + 1 == F) {
          rows.push_back(net_->pooled(torch::stack(clouds)));
          clouds.clear();
        }
      }
      pooled = torch::cat(rows);
    }
    v_ref_ = world_v_ref(demos.actions);
    const double grip_weight = p.number("loss.grip_weight");
    const int64_t steps = p.integer("policy.steps"), batch = p.integer("policy.batch");
    Trainer trainer(net_->head->parameters(), p.number("policy.lr"), steps);
    net_->head->train();
    Rng rng(ctx.seed, "pointcontrast_policy");
    double first = -1, last = 0;
    for (int64_t step = 0; step < steps; ++step) {
      std::vector<int64_t> idx(batch);
      for (auto& i : idx) i = static_cast<int64_t>(rng.below(F));
      const auto sel = torch::tensor(idx, torch::kLong);
      const auto in = torch::cat({pooled.index_select(0, sel), proprio(demos.ee.index_select(0, sel))}, 1);
      const auto loss = bc_loss(net_->head->forward(in), demos.actions.index_select(0, sel), v_ref_, grip_weight);
      const double value = loss.item<double>();
      trainer.step(loss);
      if (Status s = trainer.status(); !s) return s;
      if (first < 0) first = value;
      last = value;
      report_progress(ctx, step, steps, value, "training head");
    }
    net_->eval();
    if (ctx.log) ctx.log("pointcontrast_bc training: loss " + std::to_string(first) + " -> " + std::to_string(last));
    config_ = bb.to_json();
    config_.update({{"kind", "pointcontrast_bc"},
                    {"head", {{"h1", p.integer("head.h1")}, {"h2", p.integer("head.h2")}}},
                    {"effectors", E},
                    {"v_ref", v_ref_},
                    {"pretrained", ctx.pretrained},
                    {"first_loss", first},
                    {"last_loss", last}});
    *checkpoint = (fs::path(ctx.out_dir) / "policy.pt").string();
    return save_checkpoint(*checkpoint, *net_, config_);
  } catch (const std::exception& e) {
    return Status::error(std::string("pointcontrast_bc training: ") + e.what());
  }

 private:
  std::shared_ptr<PolicyNet> make_net(const json& cfg) const override {
    const ConfigBlock head = ConfigBlock(cfg).block("head");
    return std::make_shared<PolicyNet>(BackboneConfig::from_json(cfg), config_size(head, "h1", 1, kMaxWidth),
                                       config_size(head, "h2", 1, kMaxWidth),
                                       config_size(cfg, "effectors", 1, kMaxEffectors));
  }
  torch::Tensor predict(const torch::Tensor& cloud, const torch::Tensor& ee) override {
    return net_->head->forward(torch::cat({net_->pooled(cloud), proprio(ee)}, 1));
  }
};

PluginDescriptor describe() {
  PluginDescriptor d;
  d.kind = PluginKind::policy;
  d.name = "pointcontrast_bc";
  d.version = "2.0.0";
  d.doc =
      "PointContrast(+aug)+BC: a sparse-convolution U-Net (PointContrast's kind) or the scalar twin, pre-trained "
      "with point-level PointInfoNCE, frozen, MLP head";
  d.capabilities = {"bc", "pretrain"};
  d.params = policy_specs();
  const auto u = unet_recipe_specs(), t = twin_recipe_specs();
  d.recipes = {{"unet_point", "sparse-convolution U-Net, point-level PointInfoNCE at matched observed points", u},
               {"unet_point_aug", "as unet_point with independent pose augmentation of each pair member", u},
               {"twin_point", "scalar twin of the VN encoder, point-level PointInfoNCE at matched observed points", t},
               {"twin_point_aug", "as twin_point with independent pose augmentation of each pair member", t}};
  d.libraries = {std::string("libtorch ") + TORCH_VERSION};
  d.create_policy = [] { return std::make_unique<PointContrastBc>(); };
  return d;
}

}  // namespace

EQUIVBENCH_PLUGIN(describe())
