// PointContrast+BC and PointContrast_aug+BC (paper V.A (3)-(4); docs/design/networks.md 5, 7.1, 8): a dense
// non-equivariant point backbone pre-trained with point-level PointInfoNCE on the pre-training pairs,
// frozen, then an MLP head on its pooled features and the end-effector positions.
//
// A stated substitution: PointContrast's sparse-convolution Res16UNet34C (about 38 M weights, and a
// sparse-convolution library) is replaced by the scalar twin of our VN encoder, of similar size to
// EquivAct's encoder. Reports say so.
#include <cmath>
#include <filesystem>

#include "bc_common.h"
#include "equivbench/interfaces.h"
#include "equivbench/params.h"
#include "pointnet.h"
#include "train.h"
#include "vn.h"

namespace {

using namespace equivbench;
using namespace equivbench::nn;
using nlohmann::json;
namespace fs = std::filesystem;

std::vector<ParamSpec> backbone_specs() {
  return {
      {"twin.width", ParamType::integer, "40", "backbone width H_s = C_s"},
      {"encoder.blocks", ParamType::integer, "4", "backbone blocks"},
      {"encoder.knn", ParamType::integer, "8", "neighbours K of the edge layer"},
      {"encoder.points", ParamType::integer, "1024", "points drawn from each cloud"},
  };
}

std::vector<ParamSpec> recipe_specs() {
  auto s = backbone_specs();
  const std::vector<ParamSpec> more = {
      {"proj.dim", ParamType::integer, "32", "contrastive projection width D"},
      {"nce.tau", ParamType::number, "0.07", "PointInfoNCE temperature"},
      {"nce.include_positive", ParamType::boolean, "false", "include the positive in the denominator"},
      {"nce.points", ParamType::integer, "4096", "matched vertices P per pair"},
      {"match.radius", ParamType::number, "0.1", "r_match in units of each cloud's mean radius"},
      {"pretrain.steps", ParamType::integer, "20000", "pre-training steps"},
      {"pretrain.batch", ParamType::integer, "16", "pairs per step"},
      {"pretrain.lr", ParamType::number, "0.0003", "pre-training learning rate"},
      {"pretrain.holdout", ParamType::number, "0.1", "share of pairs held out for the correspondence accuracy"},
  };
  s.insert(s.end(), more.begin(), more.end());
  return s;
}

std::vector<ParamSpec> policy_specs() {
  auto s = backbone_specs();
  const std::vector<ParamSpec> more = {
      {"head.h1", ParamType::integer, "128", "first head layer width"},
      {"head.h2", ParamType::integer, "128", "second head layer width"},
      {"policy.steps", ParamType::integer, "20000", "training steps"},
      {"policy.batch", ParamType::integer, "32", "frames per step"},
      {"policy.lr", ParamType::number, "0.001", "learning rate"},
      {"loss.grip_weight", ParamType::number, "0.05", "weight of the gripper loss"},
  };
  s.insert(s.end(), more.begin(), more.end());
  return s;
}

struct PretrainNet : torch::nn::Module {
  PretrainNet(int64_t width, int64_t blocks, int64_t knn, int64_t dim) {
    backbone = register_module("backbone", ScalarEncoder(width, blocks, knn));
    proj = register_module("proj", torch::nn::Linear(width, dim));
  }
  ScalarEncoder backbone{nullptr};
  torch::nn::Linear proj{nullptr};
};

struct PolicyNet : torch::nn::Module {
  PolicyNet(int64_t width, int64_t blocks, int64_t knn, int64_t h1, int64_t h2, int64_t E) {
    backbone = register_module("backbone", ScalarEncoder(width, blocks, knn));
    head = register_module("head", BcHead(2 * width + 3 * E, h1, h2, E));
  }
  // pooled features concat(max_N F, mean_N F) [B, 2C]
  torch::Tensor pooled(const torch::Tensor& cloud) {
    const auto z = backbone->forward(cloud);
    return torch::cat({std::get<0>(z.F.max(2)), z.F.mean(2)}, 1);
  }
  ScalarEncoder backbone{nullptr};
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

class PointContrastBc final : public BcPolicy<PolicyNet> {
 public:
  PointContrastBc() : BcPolicy("pointcontrast_bc") {}

  Status pretrain(const TrainContext& ctx, std::string* checkpoint) override try {
    Params p(ctx.params, recipe_specs());
    if (ctx.recipe != "twin_point" && ctx.recipe != "twin_point_aug")
      return Status::error("pointcontrast_bc has no recipe '" + ctx.recipe + "'");
    const bool augment = ctx.recipe == "twin_point_aug";
    set_threads(ctx.threads);
    torch::manual_seed(ctx.seed);
    PretrainData data;
    if (Status s = load_pretrain(ctx.pretrain_datasets, &data); !s) return s;
    const int64_t width = p.integer("twin.width"), blocks = p.integer("encoder.blocks"),
                  knn_k = p.integer("encoder.knn");
    PretrainNet net(width, blocks, knn_k, p.integer("proj.dim"));
    net.train();
    Rng rng(ctx.seed, "pointcontrast");
    std::vector<size_t> order(data.pairs.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    for (size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
    const size_t held =
        std::min(order.size() - 1, static_cast<size_t>(std::ceil(p.number("pretrain.holdout") * order.size())));
    const std::vector<size_t> holdout(order.begin(), order.begin() + held), train(order.begin() + held, order.end());
    const int64_t npts = p.integer("encoder.points"), nverts = p.integer("nce.points"),
                  batch = p.integer("pretrain.batch");
    const double tau = p.number("nce.tau"), radius = p.number("match.radius");
    const bool with_positive = p.boolean("nce.include_positive");
    // one pair's matched point features (z1, z2), or undefined when fewer than 16 vertices match
    auto pair_features = [&](const PretrainData::Pair& pair, Rng& r, torch::Tensor* z1, torch::Tensor* z2) {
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
      const auto f1 = net.backbone->forward(c1.unsqueeze(0)).F[0].t();  // [N, C]
      const auto f2 = net.backbone->forward(c2.unsqueeze(0)).F[0].t();
      *z1 = safe_normalize(net.proj->forward(f1.index_select(0, i1.index_select(0, pick))), 1);
      *z2 = safe_normalize(net.proj->forward(f2.index_select(0, i2.index_select(0, pick))), 1);
      return true;
    };
    const int64_t steps = p.integer("pretrain.steps");
    Trainer trainer(net.parameters(), p.number("pretrain.lr"), steps);
    double first_loss = -1, last_loss = 0;
    int64_t skipped_pairs = 0;
    for (int64_t step = 0; step < steps; ++step) {
      std::vector<torch::Tensor> losses;
      for (int64_t k = 0; k < batch; ++k) {
        torch::Tensor z1, z2;
        if (!pair_features(data.pairs[train[rng.below(train.size())]], rng, &z1, &z2)) {
          ++skipped_pairs;
          continue;
        }
        losses.push_back(point_info_nce(z1, z2, tau, with_positive));
      }
      if (losses.empty()) continue;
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
      for (int64_t k = 0; k < batch; ++k) {
        torch::Tensor z1, z2;
        if (!pair_features(data.pairs[pool[eval_rng.below(pool.size())]], eval_rng, &z1, &z2)) continue;
        accuracy += correspondence_accuracy(z1, z2);
        chance += 1.0 / z1.size(0);
        ++counted;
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
    json config = {{"kind", "pointcontrast_pretrain"},
                   {"recipe", ctx.recipe},
                   {"width", width},
                   {"blocks", blocks},
                   {"knn", knn_k},
                   {"points", npts},
                   {"proj_dim", p.integer("proj.dim")},
                   {"first_loss", first_loss},
                   {"last_loss", last_loss},
                   {"holdout_accuracy", accuracy},
                   {"skipped_pairs", skipped_pairs}};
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
    PretrainNet pre(pcfg.at("width"), pcfg.at("blocks"), pcfg.at("knn"), pcfg.at("proj_dim"));
    if (Status s = load_checkpoint(ctx.pretrained, pre); !s) return s;
    DemoFrames demos;
    if (Status s = load_demo_frames(ctx.demo_datasets, &demos); !s) return s;
    const int64_t F = demos.frames(), E = demos.ee.size(1), npts = pcfg.at("points");
    net_ = std::make_shared<PolicyNet>(pcfg.at("width"), pcfg.at("blocks"), pcfg.at("knn"), p.integer("head.h1"),
                                       p.integer("head.h2"), E);
    copy_module_state(*pre.backbone, *net_->backbone);  // frozen, with its BN statistics
    net_->backbone->eval();
    // frozen features: computed once per frame (fixed point draws per frame)
    torch::Tensor pooled;
    {
      torch::NoGradGuard no_grad;
      std::vector<torch::Tensor> rows;
      for (int64_t f = 0; f < F; ++f) {
        Rng frame_rng(ctx.seed, "frame_" + std::to_string(f));
        rows.push_back(net_->pooled(sample_rows(demos.points[f], npts, frame_rng).unsqueeze(0))[0]);
      }
      pooled = torch::stack(rows);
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
    config_ = {{"kind", "pointcontrast_bc"},
               {"width", pcfg.at("width")},
               {"blocks", pcfg.at("blocks")},
               {"knn", pcfg.at("knn")},
               {"points", npts},
               {"head", {{"h1", p.integer("head.h1")}, {"h2", p.integer("head.h2")}}},
               {"effectors", E},
               {"v_ref", v_ref_},
               {"pretrained", ctx.pretrained},
               {"first_loss", first},
               {"last_loss", last}};
    *checkpoint = (fs::path(ctx.out_dir) / "policy.pt").string();
    return save_checkpoint(*checkpoint, *net_, config_);
  } catch (const std::exception& e) {
    return Status::error(std::string("pointcontrast_bc training: ") + e.what());
  }

 private:
  std::shared_ptr<PolicyNet> make_net(const json& cfg) const override {
    const json& head = cfg.at("head");
    return std::make_shared<PolicyNet>(config_size(cfg, "width", 1, kMaxWidth),
                                       config_size(cfg, "blocks", 1, kMaxBlocks), config_size(cfg, "knn", 1, kMaxKnn),
                                       config_size(head, "h1", 1, kMaxWidth), config_size(head, "h2", 1, kMaxWidth),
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
  d.version = "1.0.0";
  d.doc =
      "PointContrast(+aug)+BC: scalar twin backbone pre-trained with point-level PointInfoNCE, frozen, MLP head "
      "(substitutes the twin for PointContrast's sparse-convolution network)";
  d.capabilities = {"bc", "pretrain"};
  d.params = policy_specs();
  const auto r = recipe_specs();
  d.recipes = {{"twin_point", "point-level PointInfoNCE at matched observed points", r},
               {"twin_point_aug", "as twin_point with independent pose augmentation of each pair member", r}};
  d.libraries = {std::string("libtorch ") + TORCH_VERSION};
  d.create_policy = [] { return std::make_unique<PointContrastBc>(); };
  return d;
}

}  // namespace

EQUIVBENCH_PLUGIN(describe())
