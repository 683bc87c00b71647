// The four baselines through the plugin interface: they learn their demonstrations, PointNet+BC is
// measurably not rotation-equivariant, _aug uses as much data as EquivAct, and the PointContrast
// backbones' pre-training (the sparse U-Net and the twin) retrieves correspondences above chance.
#include "policy_fixture.h"

namespace fs = std::filesystem;
using namespace equivbench;
using namespace equivbench::testing;

namespace {

ParamMap pointnet_params() {
  return {
      {"policy.points", "256"}, {"policy.steps", "300"}, {"policy.batch", "16"}, {"head.h1", "64"}, {"head.h2", "64"}};
}

std::string train(const char* plugin, const std::string& name, const ParamMap& params, const std::string& pretrained,
                  std::string* log) {
  auto policy = find_plugin(PluginKind::policy, plugin)->create_policy();
  TrainContext ctx = PolicyDatasets::context(name, params, log);
  ctx.pretrained = pretrained;
  std::string ckpt;
  Status s = policy->train(ctx, &ckpt);
  EXPECT_TRUE(s.ok) << s.message;
  return ckpt;
}

class Baselines : public PolicyDatasets {
 protected:
  // Pre-trains a PointContrast backbone with `recipe`, checks that the loss fell and that held-out
  // correspondences are retrieved above chance, trains the head on it and returns the head's relative
  // velocity error on its training frames.
  static double pointcontrast_error(const std::string& recipe, const ParamMap& recipe_params) {
    auto policy = find_plugin(PluginKind::policy, "pointcontrast_bc")->create_policy();
    std::string log;
    TrainContext ctx = PolicyDatasets::context("pointcontrast_pre_" + recipe, recipe_params, &log);
    ctx.recipe = recipe;
    std::string backbone;
    Status s = policy->pretrain(ctx, &backbone);
    EXPECT_TRUE(s.ok) << s.message;
    if (!s.ok) return 1e9;
    std::smatch m;
    EXPECT_TRUE(std::regex_search(
        log, m,
        std::regex(R"(loss ([0-9.]+) -> ([0-9.]+), held-out correspondence accuracy ([0-9.]+) \(chance ([0-9.]+)\))")))
        << log;
    if (m.empty()) return 1e9;
    std::cout << recipe << ": " << m[0] << std::endl;
    EXPECT_LT(std::stod(m[2]), 0.8 * std::stod(m[1])) << log;
    EXPECT_GT(std::stod(m[3]), 3 * std::stod(m[4])) << log;
    std::string head_log, why;
    const std::string ckpt = train(
        "pointcontrast_bc", "pointcontrast_head_" + recipe,
        {{"policy.steps", "300"}, {"policy.batch", "16"}, {"head.h1", "64"}, {"head.h2", "64"}}, backbone, &head_log);
    EXPECT_TRUE(loss_fell(head_log, 0.6, &why)) << why;
    auto trained = find_plugin(PluginKind::policy, "pointcontrast_bc")->create_policy();
    const Status loaded = trained->load(ckpt, {}, 1);
    EXPECT_TRUE(loaded.ok) << loaded.message;
    if (!loaded.ok) return 1e9;
    return velocity_error(*trained, demo_frames(demos()));
  }
};

TEST_F(Baselines, PointNetBcLearnsTheDemosAndIsNotRotationEquivariant) {
  if (!find_plugin(PluginKind::policy, "pointnet_bc")) GTEST_SKIP() << "built without LibTorch";
  std::string log, why;
  const std::string ckpt = train("pointnet_bc", "pointnet", pointnet_params(), "", &log);
  EXPECT_TRUE(loss_fell(log, 0.5, &why)) << why;
  auto policy = find_plugin(PluginKind::policy, "pointnet_bc")->create_policy();
  ASSERT_TRUE(policy->load(ckpt, {}, 1).ok);
  const auto frames = demo_frames(demos());
  const double err = velocity_error(*policy, frames);
  std::cout << "PointNet+BC relative velocity error on training frames: " << err << std::endl;
  EXPECT_LT(err, 0.6);
  // the right reason to fail: its output does not turn with the scene
  EXPECT_GT(yaw_equivariance_error(*policy, frames), 1e-2);
}

TEST_F(Baselines, PointNetBcAugUsesAsMuchDataAsEquivAct) {
  if (!find_plugin(PluginKind::policy, "pointnet_bc")) GTEST_SKIP() << "built without LibTorch";
  // |D_sim| clouds and |D_demo| frames of the fixture
  int64_t clouds = 0, frames = 0;
  DatasetReader r;
  ASSERT_TRUE(r.open(pretrain()).ok);
  for (int g = 0; g < r.num_groups(); ++g)
    for (int m = 0; m < r.group_size(g); ++m) {
      PretrainMember rec;
      ASSERT_TRUE(r.read_member(g, m, &rec).ok);
      clouds += rec.frames;
    }
  ASSERT_TRUE(r.open(demos()).ok);
  for (int d = 0; d < r.num_demos(); ++d) {
    DemoRecord rec;
    ASSERT_TRUE(r.read_demo(d, &rec).ok);
    frames += rec.steps;
  }
  ParamMap p = pointnet_params();
  p["augment"] = "true";
  p["policy.steps"] = "50";
  std::string log;
  train("pointnet_bc", "pointnet_aug", p, "", &log);
  const int64_t copies = std::llround(static_cast<double>(clouds) / frames);
  EXPECT_NE(log.find(std::to_string(copies) + " augmented copies per demo"), std::string::npos) << log;
  // originals plus copies: about |D_sim| + |D_demo| frames
  EXPECT_NEAR(static_cast<double>(frames * (1 + copies)), static_cast<double>(clouds + frames), 0.5 * frames);
}

ParamMap contrast_params() {
  return {{"encoder.points", "256"}, {"nce.points", "128"},    {"pretrain.steps", "150"},
          {"pretrain.batch", "4"},   {"pretrain.lr", "0.002"}, {"nce.tau", "0.1"}};
}

TEST_F(Baselines, PointContrastTwinPretrainsAboveChanceAndItsHeadLearns) {
  if (!find_plugin(PluginKind::policy, "pointcontrast_bc")) GTEST_SKIP() << "built without LibTorch";
  ParamMap p = contrast_params();
  p.insert({{"twin.width", "20"}, {"encoder.blocks", "2"}, {"proj.dim", "16"}});
  const double err = pointcontrast_error("twin_point", p);
  std::cout << "PointContrast+BC (twin) relative velocity error on training frames: " << err << std::endl;
  EXPECT_LT(err, 0.8);
}

// PointContrast's own kind of backbone: a quarter-width Res16UNet14A on 1.5 cm voxels (the quick
// profile's), trained as PointContrast trains it.
TEST_F(Baselines, PointContrastUNetPretrainsAboveChanceAndItsHeadLearns) {
  if (!find_plugin(PluginKind::policy, "pointcontrast_bc")) GTEST_SKIP() << "built without LibTorch";
  ParamMap p = contrast_params();
  p.insert(
      {{"unet.layout", "res16unet14a"}, {"unet.width_divisor", "4"}, {"unet.channels", "16"}, {"unet.voxel", "0.015"}});
  const double err = pointcontrast_error("unet_point", p);
  std::cout << "PointContrast+BC (U-Net) relative velocity error on training frames: " << err << std::endl;
  EXPECT_LT(err, 0.8);
}

}  // namespace
