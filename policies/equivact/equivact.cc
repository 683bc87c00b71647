// EquivAct (paper section IV; docs/design/networks.md 3-6) and its three ablations as one policy plugin:
//   equivact               VN SIM(3) encoder pre-trained with PointInfoNCE through the implicit decoder
//                          (recipe vn_psi), frozen; VN velocity and gripper heads trained on the demos
//   equivact_no_pretrain   the same encoder from random initialisation, trained end to end
//   equivact_no_equiv      scalar twin encoder and decoder (recipe twin_psi), scalar heads
//   equivact_no_equiv_aug  as above, pre-trained with pose + scale augmentation (recipe twin_psi_aug)
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "equivact_net.h"
#include "equivbench/interfaces.h"
#include "equivbench/params.h"
#include "train.h"
#include "vn.h"
#include "vn_fused.h"

namespace {

using namespace equivbench;
using namespace equivbench::nn;
using namespace equivbench::nn::equivact;
using nlohmann::json;
namespace fs = std::filesystem;

// --- parameters ------------------------------------------------------------------------------

std::vector<ParamSpec> encoder_specs() {
  return {
      {"variant", ParamType::text, "vn", "vn (equivariant) or scalar (the twin, for the w/o-equivariance ablations)"},
      {"encoder.hidden", ParamType::integer, "32", "VN hidden channels H"},
      {"encoder.out_channels", ParamType::integer, "32", "VN latent channels C"},
      {"encoder.blocks", ParamType::integer, "4", "VN-PointNet blocks L"},
      {"encoder.knn", ParamType::integer, "8", "neighbours K of the edge input layer"},
      {"encoder.points", ParamType::integer, "1024", "points N drawn from the observation for the encoder"},
      {"encoder.block_context", ParamType::text, "cloud",
       "what each VN block concatenates to a point's features: cloud (their mean over all points, VN-PointNet) or "
       "neighbours (their mean over the point's k nearest neighbours)"},
      {"twin.width", ParamType::integer, "40", "scalar twin width H_s = C_s (1.29 H)"},
      {"nn.kernels", ParamType::text, "reference",
       "VN edge-layer kernels: reference (LibTorch ops) or fused (one hand-written pass, 2-3x faster; rounding "
       "differs)"},
  };
}

// Selects the process-wide VN kernels; an unknown name is an error, not a silent fallback.
Status use_kernels(const std::string& name) {
  if (name == "reference")
    set_vn_kernels(VNKernels::reference);
  else if (name == "fused")
    set_vn_kernels(VNKernels::fused);
  else
    return Status::error("equivact: nn.kernels must be reference or fused, not '" + name + "'");
  return Status::success();
}

std::vector<ParamSpec> policy_specs() {
  auto s = encoder_specs();
  const std::vector<ParamSpec> more = {
      {"head.velocity_hidden", ParamType::integer, "64", "velocity branch width H_v"},
      {"head.gripper_hidden", ParamType::integer, "32", "gripper branch width H_g"},
      {"policy.steps", ParamType::integer, "20000", "policy training steps"},
      {"policy.batch", ParamType::integer, "32", "frames per step"},
      {"policy.lr", ParamType::number, "0.001", "policy learning rate"},
      {"policy.train_encoder", ParamType::boolean, "false", "train the encoder end to end (Ours w/o pre-training)"},
      {"policy.encoder_lr_scale", ParamType::number, "1",
       "with policy.train_encoder: the encoder's learning rate as a fraction of policy.lr (a pre-trained encoder "
       "fine-tuned gently beside heads trained from scratch)"},
      {"policy.cache_features", ParamType::boolean, "true", "compute a frozen encoder's features once per frame"},
      {"policy.cache_draws", ParamType::integer, "1",
       "point draws cached per frame; each training step picks one at random (deployment draws afresh every step)"},
      {"policy.view_crop", ParamType::number, "0",
       "with policy.cache_draws > 1: every draw after a frame's first leaves out the points beyond a random vertical "
       "plane, a share of the cloud drawn from U(0, this), as an occlusion the demonstrations' view did not have"},
      {"head.velocity_input", ParamType::text, "local",
       "velocity branch input per point: local (V only, the paper's text) or local_eef (V plus each end-effector's "
       "offset y~ - x~_n and its position y~: one velocity map per end-effector)"},
      {"head.velocity_global", ParamType::boolean, "false", "append the global feature Theta_R to the velocity branch"},
      {"head.velocity_local", ParamType::boolean, "true",
       "give the velocity branch the local features V; false leaves it the end-effector channels (local_eef) and "
       "Theta_R (head.velocity_global), read at the nearest point as before"},
      {"head.eef_position", ParamType::boolean, "true",
       "with local_eef: also give the velocity branch y~ itself, the end-effector's position relative to the "
       "cloud's centroid (which moves with the view); false keeps only the offsets y~ - x~_n"},
      {"grip.eef_channels", ParamType::boolean, "true", "end-effector channels y~ and y~ - x~_k in the gripper branch"},
      {"loss.sigma", ParamType::text, "auto", "Gaussian weight variance in the normalised frame, or auto"},
      {"loss.grip_weight", ParamType::number, "0.05", "lambda of the gripper loss"},
  };
  s.insert(s.end(), more.begin(), more.end());
  return s;
}

std::vector<ParamSpec> recipe_specs() {
  auto s = encoder_specs();
  const std::vector<ParamSpec> more = {
      {"decoder.hidden", ParamType::integer, "128", "decoder width H_Psi"},
      {"decoder.blocks", ParamType::integer, "1", "decoder residual blocks n_Psi"},
      {"decoder.out_dim", ParamType::integer, "32", "contrastive feature width D"},
      {"decoder.local_features", ParamType::boolean, "false",
       "feed the decoder the features of the observed point nearest each query, so pre-training trains the per-point "
       "features"},
      {"nce.tau", ParamType::number, "0.07", "PointInfoNCE temperature"},
      {"nce.include_positive", ParamType::boolean, "false",
       "include the positive in the denominator (PointContrast's code)"},
      {"nce.points", ParamType::integer, "4096", "corresponding vertices P per pair"},
      {"nce.global_weight", ParamType::number, "0",
       "weight of a second PointInfoNCE term on the invariants of the global feature Theta_R (VN encoder): the two "
       "clouds of a pair are positives, the batch's other pairs negatives"},
      {"pretrain.steps", ParamType::integer, "20000", "pre-training steps"},
      {"pretrain.batch", ParamType::integer, "16", "pairs per step"},
      {"pretrain.lr", ParamType::number, "0.0003", "pre-training learning rate"},
      {"pretrain.holdout", ParamType::number, "0.1", "share of pairs held out for the correspondence accuracy"},
      {"encoder.center_noise_std", ParamType::number, "0",
       "pre-training: Gaussian noise on Theta_c per cloud and axis, in mean radii of the cloud (EFEM used 0.05); "
       "VN encoder only"},
  };
  s.insert(s.end(), more.begin(), more.end());
  return s;
}

json encoder_config(const Params& p) {
  json j = {{"variant", p.text("variant")},
            {"hidden", p.integer("encoder.hidden")},
            {"out_channels", p.integer("encoder.out_channels")},
            {"blocks", p.integer("encoder.blocks")},
            {"knn", p.integer("encoder.knn")},
            {"points", p.integer("encoder.points")},
            {"twin_width", p.integer("twin.width")}};
  // only when asked for, so that the checkpoints of the default stay as they were
  if (p.text("encoder.block_context") != "cloud") j["block_context"] = p.text("encoder.block_context");
  return j;
}

// --- networks --------------------------------------------------------------------------------

struct PretrainNet : torch::nn::Module {
  PretrainNet(const ConfigBlock& enc, const DecoderConfig& dec) {
    encoder = register_module("encoder", std::make_shared<Encoder>(enc));
    if (encoder->scalar)
      sdec = register_module("sdec", ScalarDecoder(encoder->channels(), dec));
    else
      vdec = register_module("vdec", ImplicitDecoder(encoder->channels(), dec));
  }
  // z at query points [B, M, 3] of clouds [B, N, 3]; center_noise_std > 0 draws a centroid shift per cloud.
  // latent, if given, receives the VN encoder's output the decoder read (left empty for the scalar twin).
  torch::Tensor features(const torch::Tensor& cloud, const torch::Tensor& queries, double center_noise_std = 0,
                         Latent* latent = nullptr) {
    if (encoder->scalar) return sdec->forward(encoder->twin->forward(cloud), queries);
    torch::Tensor offset;
    if (center_noise_std > 0) offset = center_noise_std * torch::randn({cloud.size(0), 3}, cloud.options());
    Latent l = encoder->vn->forward(cloud, {}, offset);
    auto z = vdec->forward(l, queries);
    if (latent) *latent = std::move(l);
    return z;
  }
  std::shared_ptr<Encoder> encoder;
  ImplicitDecoder vdec{nullptr};
  ScalarDecoder sdec{nullptr};
};

// The cloud [N, 3] without its points beyond a vertical plane of random direction: a share q ~ U(0,
// max_share) of them, at most N - keep_at_least, so that the draw that follows still finds its points.
torch::Tensor crop_beyond_vertical_plane(const torch::Tensor& cloud, double max_share, int64_t keep_at_least,
                                         Rng& rng) {
  const int64_t n = cloud.size(0);
  const int64_t drop = std::min<int64_t>(static_cast<int64_t>(rng.uniform(0, max_share) * n), n - keep_at_least);
  if (drop <= 0) return cloud;
  const double theta = rng.uniform(0, 2 * M_PI);
  const auto dir = torch::tensor({static_cast<float>(std::cos(theta)), static_cast<float>(std::sin(theta)), 0.f});
  const auto along = torch::matmul(cloud, dir);                                       // [N]
  const auto kept = std::get<1>(torch::topk(along, n - drop, 0, /*largest=*/false));  // the n - drop lowest
  return cloud.index_select(0, std::get<0>(kept.sort()));
}

// --- the policy ------------------------------------------------------------------------------

class EquivAct final : public Policy {
 public:
  Status pretrain(const TrainContext& ctx, std::string* checkpoint) override try {
    const auto& specs = recipe_spec_list();
    Params p(ctx.params, specs);
    set_threads(ctx.threads);
    if (Status s = use_kernels(p.text("nn.kernels")); !s) return s;
    torch::manual_seed(ctx.seed);
    json enc = encoder_config(p);
    if (ctx.recipe == "vn_psi")
      enc["variant"] = "vn";
    else if (ctx.recipe == "twin_psi" || ctx.recipe == "twin_psi_aug")
      enc["variant"] = "scalar";
    else
      return Status::error("equivact has no recipe '" + ctx.recipe + "'");
    const bool augment = ctx.recipe == "twin_psi_aug";
    DecoderConfig dec;
    dec.hidden = p.integer("decoder.hidden");
    dec.blocks = p.integer("decoder.blocks");
    dec.out_dim = p.integer("decoder.out_dim");
    dec.local_features = p.boolean("decoder.local_features");
    PretrainData data;
    if (Status s = load_pretrain(ctx.pretrain_datasets, &data); !s) return s;
    PretrainNet net(enc, dec);
    net.train();
    // held-out pairs for the selection metric
    Rng rng(ctx.seed, "pretrain");
    std::vector<size_t> order(data.pairs.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    for (size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
    const size_t held =
        std::min(order.size() - 1, static_cast<size_t>(std::ceil(p.number("pretrain.holdout") * order.size())));
    const std::vector<size_t> holdout(order.begin(), order.begin() + held), train(order.begin() + held, order.end());
    const int64_t steps = p.integer("pretrain.steps"), batch = p.integer("pretrain.batch");
    const int64_t npts = p.integer("encoder.points"), nverts = p.integer("nce.points");
    const double tau = p.number("nce.tau");
    const bool with_positive = p.boolean("nce.include_positive");
    const double center_noise = p.number("encoder.center_noise_std");
    if (center_noise < 0) return Status::error("equivact: encoder.center_noise_std must be >= 0");
    const double global_weight = p.number("nce.global_weight");
    if (global_weight < 0) return Status::error("equivact: nce.global_weight must be >= 0");
    if (global_weight > 0 && enc["variant"] != "vn")
      return Status::error("equivact: nce.global_weight needs the VN encoder (recipe vn_psi), not " + ctx.recipe);
    if (global_weight > 0 && p.integer("pretrain.batch") < 2)
      return Status::error("equivact: nce.global_weight needs pretrain.batch >= 2 (the other pairs are its negatives)");
    Trainer trainer(net.parameters(), p.number("pretrain.lr"), steps);
    double first_loss = -1, last_loss = 0;
    // one pair's two clouds and their matched mesh vertices, drawn from r (the training batches' draw order)
    auto draw_pair = [&](const PretrainData::Pair& pair, Rng& r, std::vector<torch::Tensor>* a,
                         std::vector<torch::Tensor>* b, std::vector<torch::Tensor>* c, std::vector<torch::Tensor>* d) {
      const int first = static_cast<int>(r.below(2));  // which member anchors
      torch::Tensor p1 = data.points[pair.group][first][pair.frame],
                    p2 = data.points[pair.group][1 - first][pair.frame];
      torch::Tensor q1 = data.mesh[pair.group][first][pair.frame], q2 = data.mesh[pair.group][1 - first][pair.frame];
      if (augment) {  // Siamese: each member its own pose + scale, its mesh with it
        const SimTransform t1 = random_transform(r, true, true, true), t2 = random_transform(r, true, true, true);
        p1 = t1.points(p1);
        q1 = t1.points(q1);
        p2 = t2.points(p2);
        q2 = t2.points(q2);
      }
      const auto verts = sample_indices(q1.size(0), nverts, r);  // the same vertices in both views
      a->push_back(sample_rows(p1, npts, r));
      b->push_back(sample_rows(p2, npts, r));
      c->push_back(q1.index_select(0, verts));
      d->push_back(q2.index_select(0, verts));
    };
    auto make_batch = [&](const std::vector<size_t>& pool, Rng& r, torch::Tensor* x1, torch::Tensor* x2,
                          torch::Tensor* m1, torch::Tensor* m2) {
      std::vector<torch::Tensor> a, b, c, d;
      for (int64_t k = 0; k < batch; ++k) draw_pair(data.pairs[pool[r.below(pool.size())]], r, &a, &b, &c, &d);
      *x1 = torch::stack(a);
      *x2 = torch::stack(b);
      *m1 = torch::stack(c);
      *m2 = torch::stack(d);
    };
    auto batch_loss = [&](const torch::Tensor& x1, const torch::Tensor& x2, const torch::Tensor& m1,
                          const torch::Tensor& m2) {
      Latent l1, l2;
      Latent* want1 = global_weight > 0 ? &l1 : nullptr;
      Latent* want2 = global_weight > 0 ? &l2 : nullptr;
      const auto z1 = net.features(x1, m1, center_noise, want1), z2 = net.features(x2, m2, center_noise, want2);
      std::vector<torch::Tensor> losses;
      for (int64_t k = 0; k < z1.size(0); ++k) losses.push_back(point_info_nce(z1[k], z2[k], tau, with_positive));
      auto loss = torch::stack(losses).mean();
      if (global_weight > 0) {  // one row per pair: [B, C] unit vectors of Theta_R's invariants
        const auto g1 = torch::nn::functional::normalize(l1.inv, torch::nn::functional::NormalizeFuncOptions().dim(1));
        const auto g2 = torch::nn::functional::normalize(l2.inv, torch::nn::functional::NormalizeFuncOptions().dim(1));
        loss = loss + global_weight * point_info_nce(g1, g2, tau, with_positive);
      }
      return loss;
    };
    // correspondence accuracy on one fixed batch of held-out pairs (its own random stream, so measuring
    // it does not change the training draws)
    auto held_out_accuracy = [&] {
      torch::NoGradGuard no_grad;
      net.eval();
      Rng eval_rng(ctx.seed, "pretrain_eval");
      torch::Tensor x1, x2, m1, m2;
      make_batch(holdout.empty() ? train : holdout, eval_rng, &x1, &x2, &m1, &m2);
      const auto z1 = net.features(x1, m1), z2 = net.features(x2, m2);
      double accuracy = 0;
      for (int64_t k = 0; k < z1.size(0); ++k) accuracy += correspondence_accuracy(z1[k], z2[k]) / z1.size(0);
      net.train();
      return accuracy;
    };
    // The same accuracy on every held-out pair, each drawn once from its own stream, and apart by what the
    // pair's members share: a view pair is one instance under two cameras (equal meshes), an instance pair
    // two instances in one state (pretrain.pairs). The one batch above is a noisy estimate of the first (H39).
    // On view pairs it also measures how far the features the heads read move with the camera alone: the
    // relative change of the global feature Theta_R and of the local features V at the observed points
    // nearest the matched vertices (VN encoder only; both clouds are in one world frame).
    struct HeldOutProbe {
      double all = 0, views = 0, instances = 0, view_global_change = 0, view_local_change = 0;
      int64_t pairs = 0, view_pairs = 0;
    };
    auto relative_change = [](const torch::Tensor& a, const torch::Tensor& b) {  // per batch row
      const auto dims = std::vector<int64_t>{1, 2, 3};
      const auto sq = [&](const torch::Tensor& t) { return (t * t).sum(dims).sqrt(); };
      return 2 * sq(a - b) / torch::clamp_min(sq(a) + sq(b), 1e-12);
    };
    auto probe_held_out = [&] {
      HeldOutProbe probe;
      if (holdout.empty()) return probe;
      torch::NoGradGuard no_grad;
      net.eval();
      Rng probe_rng(ctx.seed, "pretrain_probe");
      for (size_t start = 0; start < holdout.size(); start += batch) {
        std::vector<torch::Tensor> a, b, c, d;
        std::vector<bool> view;
        for (size_t i = start; i < std::min(holdout.size(), start + batch); ++i) {
          const auto& pair = data.pairs[holdout[i]];
          const auto& mesh = data.mesh[pair.group];
          view.push_back(torch::equal(mesh[0][pair.frame], mesh[1][pair.frame]));
          draw_pair(pair, probe_rng, &a, &b, &c, &d);
        }
        const auto x1 = torch::stack(a), x2 = torch::stack(b), verts = torch::stack(c);
        Latent l1, l2;
        const auto z1 = net.features(x1, verts, 0, &l1), z2 = net.features(x2, torch::stack(d), 0, &l2);
        torch::Tensor global_change, local_change;
        if (!net.encoder->scalar) {
          global_change = relative_change(l1.R.unsqueeze(3), l2.R.unsqueeze(3));
          auto at_vertices = [&](const Latent& l, const torch::Tensor& x) {  // V at the point nearest each vertex
            const auto nearest = torch::cdist(verts, x).argmin(2);           // [B, M]
            const auto sizes = l.V.sizes();
            return l.V.gather(3, nearest.view({sizes[0], 1, 1, -1}).expand({sizes[0], sizes[1], sizes[2], -1}));
          };
          local_change = relative_change(at_vertices(l1, x1), at_vertices(l2, x2));
        }
        for (int64_t k = 0; k < z1.size(0); ++k) {
          if (view[k] && global_change.defined()) {
            probe.view_global_change += global_change[k].item<double>();
            probe.view_local_change += local_change[k].item<double>();
          }
          const double acc = correspondence_accuracy(z1[k], z2[k]);
          probe.all += acc;
          (view[k] ? probe.views : probe.instances) += acc;
          probe.view_pairs += view[k];
          ++probe.pairs;
        }
      }
      probe.all /= probe.pairs;
      if (probe.view_pairs) {
        probe.views /= probe.view_pairs;
        probe.view_global_change /= probe.view_pairs;
        probe.view_local_change /= probe.view_pairs;
      }
      if (probe.pairs > probe.view_pairs) probe.instances /= probe.pairs - probe.view_pairs;
      net.train();
      return probe;
    };
    std::ofstream metrics(fs::path(ctx.out_dir) / kMetricsFile);
    const int64_t measure_every = std::max<int64_t>(1, steps / 10);
    double accuracy = 0;
    for (int64_t step = 0; step < steps; ++step) {
      torch::Tensor x1, x2, m1, m2;
      make_batch(train, rng, &x1, &x2, &m1, &m2);
      const auto loss = batch_loss(x1, x2, m1, m2);
      const double value = loss.item<double>();
      trainer.step(loss);
      if (Status s = trainer.status(); !s) return s;
      if (first_loss < 0) first_loss = value;
      last_loss = value;
      report_progress(ctx, step, steps, value, "pre-training " + ctx.recipe);
      if ((step + 1) % measure_every == 0 || step + 1 == steps) {
        accuracy = held_out_accuracy();
        metrics << json{{"name", "held_out_accuracy"},
                        {"fraction", static_cast<double>(step + 1) / steps},
                        {"value", accuracy}}
                       .dump()
                << std::endl;
      }
    }
    const HeldOutProbe probe = probe_held_out();
    auto final_metric = [&](const std::string& name, double value) {
      metrics << json{{"name", name}, {"fraction", 1.0}, {"value", value}}.dump() << std::endl;
    };
    if (probe.pairs) final_metric("held_out_accuracy_all", probe.all);
    if (probe.view_pairs) final_metric("held_out_accuracy_views", probe.views);
    if (probe.view_pairs && !net.encoder->scalar) {
      final_metric("view_global_change", probe.view_global_change);
      final_metric("view_local_change", probe.view_local_change);
    }
    if (probe.pairs > probe.view_pairs) final_metric("held_out_accuracy_instances", probe.instances);
    net.eval();
    if (ctx.log) {
      std::string line = "pre-training " + ctx.recipe + ": loss " + std::to_string(first_loss) + " -> " +
                         std::to_string(last_loss) + ", held-out correspondence accuracy " + std::to_string(accuracy) +
                         " (chance " + std::to_string(1.0 / std::min<int64_t>(nverts, data.mesh[0][0].size(1))) +
                         "); on every held-out pair " + std::to_string(probe.all) + " over " +
                         std::to_string(probe.pairs) + ", view pairs " + std::to_string(probe.views) + " over " +
                         std::to_string(probe.view_pairs) + ", instance pairs " + std::to_string(probe.instances) +
                         " over " + std::to_string(probe.pairs - probe.view_pairs);
      if (probe.view_pairs && !net.encoder->scalar)
        line += "; relative change with the view: global feature " + std::to_string(probe.view_global_change) +
                ", local features " + std::to_string(probe.view_local_change);
      ctx.log(line);
    }
    *checkpoint = (fs::path(ctx.out_dir) / "encoder.pt").string();
    json config = {{"kind", "equivact_pretrain"},
                   {"recipe", ctx.recipe},
                   {"encoder", enc},
                   {"decoder",
                    {{"hidden", dec.hidden},
                     {"blocks", dec.blocks},
                     {"out_dim", dec.out_dim},
                     {"local_features", dec.local_features}}},
                   {"first_loss", first_loss},
                   {"last_loss", last_loss},
                   {"holdout_accuracy", accuracy},
                   {"holdout_pairs", probe.pairs},
                   {"holdout_accuracy_all", probe.all},
                   {"holdout_view_pairs", probe.view_pairs},
                   {"holdout_accuracy_views", probe.views},
                   {"holdout_accuracy_instances", probe.instances},
                   {"view_global_change", probe.view_global_change},
                   {"view_local_change", probe.view_local_change},
                   {"skipped_steps", trainer.skipped()},
                   {"seed", ctx.seed}};
    return save_checkpoint(*checkpoint, net, config);
  } catch (const std::exception& e) {
    return Status::error(std::string("equivact pre-training: ") + e.what());
  }

  Status train(const TrainContext& ctx, std::string* checkpoint) override try {
    Params p(ctx.params, policy_specs());
    set_threads(ctx.threads);
    if (Status s = use_kernels(p.text("nn.kernels")); !s) return s;
    torch::manual_seed(ctx.seed);
    const bool end_to_end = p.boolean("policy.train_encoder");
    json enc = encoder_config(p);
    std::shared_ptr<PretrainNet> pre;
    if (!ctx.pretrained.empty()) {
      json cfg;
      if (Status s = read_checkpoint_config(ctx.pretrained, &cfg); !s) return s;
      try {
        const ConfigBlock top(cfg), decoder = top.block("decoder");
        DecoderConfig dec;
        dec.hidden = config_size(decoder, "hidden", 1, kMaxWidth);
        dec.blocks = config_size(decoder, "blocks", 1, kMaxBlocks);
        dec.out_dim = config_size(decoder, "out_dim", 1, kMaxWidth);
        dec.local_features = decoder.value("local_features", false);
        pre = std::make_shared<PretrainNet>(top.block("encoder"), dec);
      } catch (const std::exception& e) {
        return Status::error(ctx.pretrained + ": invalid configuration: " + e.what());
      }
      enc = cfg.at("encoder");
      if (Status s = load_checkpoint(ctx.pretrained, *pre); !s) return s;
    } else if (!end_to_end) {
      return Status::error("equivact: a frozen encoder needs a pre-training recipe (or policy.train_encoder: true)");
    }
    DemoFrames demos;
    if (Status s = load_demo_frames(ctx.demo_datasets, &demos); !s) return s;
    const int64_t F = demos.frames(), E = demos.ee.size(1);
    HeadConfig head;
    head.velocity_hidden = p.integer("head.velocity_hidden");
    head.gripper_hidden = p.integer("head.gripper_hidden");
    head.effectors = E;
    const std::string velocity_input = p.text("head.velocity_input");
    if (velocity_input != "local" && velocity_input != "local_eef")
      return Status::error("equivact: head.velocity_input must be local or local_eef, not '" + velocity_input + "'");
    head.velocity_eef = velocity_input == "local_eef";
    head.velocity_global = p.boolean("head.velocity_global");
    head.velocity_position = p.boolean("head.eef_position");
    head.velocity_local = p.boolean("head.velocity_local");
    if (!head.velocity_local && !head.velocity_eef && !head.velocity_global)
      return Status::error(
          "equivact: head.velocity_local: false leaves the velocity branch no input; give it head.velocity_input: "
          "local_eef or head.velocity_global: true");
    head.grip_eef = p.boolean("grip.eef_channels");
    net_ = std::make_shared<PolicyNet>(enc, head);
    if (pre) copy_module_state(*pre->encoder, *net_->encoder);
    const int64_t npts = enc.at("points");
    const bool scalar = enc.at("variant") == "scalar";
    Rng rng(ctx.seed, "policy_train");

    // A frozen encoder's features are computed once per point draw of each frame: draws x frames
    // clouds, draw d of frame f at d * F + f. Deployment draws fresh points at every step, so more
    // draws per frame bring training closer to it.
    const bool cache = !end_to_end && p.boolean("policy.cache_features");
    const int64_t draws = p.integer("policy.cache_draws");
    if (draws < 1) return Status::error("equivact: policy.cache_draws must be at least 1");
    const double view_crop = p.number("policy.view_crop");
    if (!(view_crop >= 0 && view_crop < 1)) return Status::error("equivact: policy.view_crop must lie in [0, 1)");
    if (view_crop > 0 && draws < 2)
      return Status::error(
          "equivact: policy.view_crop crops every draw but a frame's first: give policy.cache_draws > 1");
    std::vector<torch::Tensor> sampled(draws * F);
    for (int64_t d = 0; d < draws; ++d) {
      for (int64_t f = 0; f < F; ++f) {
        // draw 0 keeps the stream of the single-draw cache, so cache_draws: 1 trains as before
        Rng frame_rng(ctx.seed, "frame_" + std::to_string(f) + (d == 0 ? "" : "_draw_" + std::to_string(d)));
        torch::Tensor cloud = demos.points[f];
        if (d > 0 && view_crop > 0) cloud = crop_beyond_vertical_plane(cloud, view_crop, npts, frame_rng);
        sampled[d * F + f] = sample_rows(cloud, npts, frame_rng);
      }
    }
    Features cached;
    net_->encoder->eval();
    if (cache) cached = encode_all(*net_->encoder, sampled);
    // dataset constants: v_ref (RMS speed in the head's units) and sigma
    torch::Tensor s_all, c_all, x_all;
    {
      torch::NoGradGuard no_grad;
      const auto pts = torch::stack(std::vector<torch::Tensor>(sampled.begin(), sampled.begin() + F));
      c_all = pts.mean(1);
      s_all = torch::clamp_min(safe_norm(pts - c_all.unsqueeze(1), 2, false).mean(1), 1e-8);
      x_all = (pts - c_all.unsqueeze(1)) / s_all.view({-1, 1, 1});
    }
    const auto vel =
        demos.actions.index({torch::indexing::Slice(), torch::indexing::Slice(), torch::indexing::Slice(0, 3)});
    const auto speed = safe_norm(vel, 2, false);  // [F, E]
    v_ref_ = scalar ? std::sqrt((speed * speed).mean().item<double>())
                    : std::sqrt(((speed / s_all.unsqueeze(1)) * (speed / s_all.unsqueeze(1))).mean().item<double>());
    v_ref_ = std::max(v_ref_, 1e-6);
    const auto y_all = (demos.ee - c_all.unsqueeze(1)) / s_all.view({-1, 1, 1});
    const auto d_near = std::get<0>(torch::cdist(y_all, x_all).min(2));  // [F, E]
    const double d90 = torch::quantile(d_near.flatten(), 0.9).item<double>();
    const std::string sigma_text = p.text("loss.sigma");
    sigma_ = sigma_text == "auto" ? std::max(0.05, d90 * d90) : std::stod(sigma_text);
    const double grip_weight = p.number("loss.grip_weight");
    const auto grip_target =
        (demos.actions.index({torch::indexing::Slice(), torch::indexing::Slice(), 3}) >= 0.5).to(torch::kFloat);

    const double encoder_lr_scale = p.number("policy.encoder_lr_scale");
    if (!(encoder_lr_scale > 0 && encoder_lr_scale <= 1))
      return Status::error("equivact: policy.encoder_lr_scale must lie in (0, 1]");
    ParamGroup head_params, encoder_params{{}, encoder_lr_scale};
    for (auto& kv : net_->named_parameters()) {
      const bool of_encoder = kv.key().rfind("encoder.", 0) == 0;
      if (!of_encoder || end_to_end)
        (of_encoder && encoder_lr_scale != 1 ? encoder_params : head_params).params.push_back(kv.value());
    }
    if (end_to_end) net_->encoder->train();
    const int64_t steps = p.integer("policy.steps"), batch = p.integer("policy.batch");
    // at scale 1 one group, so that training is exactly what it was before the option existed
    std::vector<ParamGroup> groups{head_params};
    if (!encoder_params.params.empty()) groups.push_back(encoder_params);
    Trainer trainer(groups, p.number("policy.lr"), steps);
    double first = -1, last = 0;
    for (int64_t step = 0; step < steps; ++step) {
      std::vector<int64_t> idx(batch), drawn(batch);
      for (auto& i : idx) i = static_cast<int64_t>(rng.below(F));
      // with one draw, no random number is taken, so the stream is that of the single-draw cache
      for (int64_t k = 0; k < batch; ++k)
        drawn[k] = (draws > 1 ? static_cast<int64_t>(rng.below(draws)) : 0) * F + idx[k];
      const auto sel = torch::tensor(idx, torch::kLong), sel_drawn = torch::tensor(drawn, torch::kLong);
      Features f;
      if (cache) {
        f.local = cached.local.index_select(0, sel_drawn);
        f.global = cached.global.index_select(0, sel_drawn);
        f.x = cached.x.index_select(0, sel_drawn);
        f.world = cached.world.index_select(0, sel_drawn);
        f.c = cached.c.index_select(0, sel_drawn);
        f.s = cached.s.index_select(0, sel_drawn);
      } else {
        std::vector<torch::Tensor> clouds;
        for (int64_t k = 0; k < batch; ++k)
          clouds.push_back(end_to_end ? sample_rows(demos.points[idx[k]], npts, rng) : sampled[drawn[k]]);
        f = encode(*net_->encoder, torch::stack(clouds));
      }
      const auto ee = demos.ee.index_select(0, sel);
      const auto out = heads(*net_, f, ee, true);
      // targets in the head's units: normalised frame for VN, world for the twin
      auto target = vel.index_select(0, sel);  // [B, E, 3]
      target = scalar ? target / v_ref_ : target / (f.s.view({-1, 1, 1}) * v_ref_);
      const auto loss = bc_loss(out, f, ee, target, grip_target.index_select(0, sel), sigma_, grip_weight);
      const double value = loss.item<double>();
      trainer.step(loss);
      if (Status s = trainer.status(); !s) return s;
      if (first < 0) first = value;
      last = value;
      report_progress(ctx, step, steps, value, "training heads");
    }
    net_->eval();
    if (ctx.log) ctx.log("policy training: loss " + std::to_string(first) + " -> " + std::to_string(last));
    *checkpoint = (fs::path(ctx.out_dir) / "policy.pt").string();
    config_ = {{"kind", "equivact_policy"},
               {"encoder", enc},
               {"head", head.to_json()},
               {"cache_draws", draws},
               {"v_ref", v_ref_},
               {"sigma", sigma_},
               {"r0", 1.0},
               {"pretrained", ctx.pretrained},
               {"first_loss", first},
               {"last_loss", last},
               {"frames", F},
               {"effectors", E},
               {"seed", ctx.seed}};
    return save_checkpoint(*checkpoint, *net_, config_);
  } catch (const std::exception& e) {
    return Status::error(std::string("equivact training: ") + e.what());
  }

  Status load(const std::string& checkpoint, const ParamMap& params, int threads) override {
    if (Status s = use_kernels(Params(params, policy_specs()).text("nn.kernels")); !s) return s;
    auto configure = [this](const json& cfg) {
      v_ref_ = config_scale(cfg, "v_ref");
      sigma_ = config_scale(cfg, "sigma");
      const ConfigBlock top(cfg);
      return std::make_shared<PolicyNet>(top.block("encoder"), HeadConfig::from_json(top.block("head")));
    };
    if (Status s = load_policy_checkpoint<PolicyNet>(checkpoint, "equivact_policy", configure, &net_, &config_); !s)
      return s;
    net_->eval();
    set_threads(threads);
    return Status::success();
  }

  void reset(uint64_t seed) override { rng_ = Rng(seed); }

  Status act(const Observation& obs, Action* action) override try {
    if (!net_) return Status::error("equivact: act before load or train");
    torch::NoGradGuard no_grad;
    const int64_t N = obs.num_points(), E = obs.num_effectors();
    if (N == 0) return Status::error("equivact: empty observation cloud");
    if (E != net_->head.effectors)
      return Status::error("equivact: the policy was trained for " + std::to_string(net_->head.effectors) +
                           " end-effectors, the observation has " + std::to_string(E));
    auto cloud = torch::from_blob(const_cast<float*>(obs.points.data()), {N, 3}, torch::kFloat).clone();
    cloud = sample_rows(cloud, config_["encoder"].at("points").get<int64_t>(), rng_).unsqueeze(0);
    const auto ee = torch::from_blob(const_cast<float*>(obs.ee_pos.data()), {1, E, 3}, torch::kFloat).clone();
    const Features f = encode(*net_->encoder, cloud);
    const auto out = heads(*net_, f, ee, false);
    // back to the world: v = Theta_s v_ref v_hat (VN) or v_ref v_hat (twin)
    const auto v = net_->encoder->scalar ? out.velocity * v_ref_ : out.velocity * (f.s.view({-1, 1, 1}) * v_ref_);
    action->values.assign(4 * E, 0.f);
    for (int64_t e = 0; e < E; ++e) {
      for (int d = 0; d < 3; ++d) action->values[4 * e + d] = v[0][e][d].item<float>();
      action->values[4 * e + 3] = out.gripper[0][e].item<float>();
    }
    return Status::success();
  } catch (const std::exception& e) {
    return Status::error(std::string("equivact act: ") + e.what());
  }

  // For tests and `equivbench act`: the network and the constants of a loaded policy.
  PolicyNet* net() { return net_.get(); }

 private:
  static const std::vector<ParamSpec>& recipe_spec_list() {
    static const std::vector<ParamSpec> s = recipe_specs();
    return s;
  }

  static Features encode_all(Encoder& enc, const std::vector<torch::Tensor>& clouds) {
    torch::NoGradGuard no_grad;
    std::vector<Features> parts;
    const size_t chunk = 64;
    for (size_t i = 0; i < clouds.size(); i += chunk) {
      std::vector<torch::Tensor> batch(clouds.begin() + i, clouds.begin() + std::min(clouds.size(), i + chunk));
      parts.push_back(encode(enc, torch::stack(batch)));
    }
    Features all;
    auto cat = [&](torch::Tensor Features::*field) {
      std::vector<torch::Tensor> v;
      for (auto& p : parts) v.push_back(p.*field);
      return torch::cat(v);
    };
    all.local = cat(&Features::local);
    all.global = cat(&Features::global);
    all.x = cat(&Features::x);
    all.world = cat(&Features::world);
    all.c = cat(&Features::c);
    all.s = cat(&Features::s);
    return all;
  }

  std::shared_ptr<PolicyNet> net_;
  json config_;
  double v_ref_ = 1.0, sigma_ = 0.05;
  Rng rng_{0};
};

PluginDescriptor describe() {
  PluginDescriptor d;
  d.kind = PluginKind::policy;
  d.name = "equivact";
  // 1.1.0: VN channel mixing as one bmm (vn.cc, mix_channels): the same function, another rounding
  d.version = "1.1.0";
  d.doc = "EquivAct: SIM(3)-equivariant VN encoder + PointInfoNCE pre-training + equivariant heads, and its ablations";
  d.capabilities = {"equivariant", "pretrain"};
  d.params = policy_specs();
  const auto r = recipe_specs();
  d.recipes = {{"vn_psi", "VN encoder + implicit decoder, PointInfoNCE at mesh vertices", r},
               {"twin_psi", "scalar twin encoder + scalar decoder, PointInfoNCE at mesh vertices", r},
               {"twin_psi_aug", "as twin_psi with independent pose + scale augmentation of each pair member", r}};
  d.libraries = {std::string("libtorch ") + TORCH_VERSION};
  d.create_policy = [] { return std::make_unique<EquivAct>(); };
  return d;
}

}  // namespace

EQUIVBENCH_PLUGIN(describe())
