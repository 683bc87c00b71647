// The EquivAct plugin through its interface: pre-training learns correspondences, the policy learns
// its demonstrations, the trained policy is SIM(3)-equivariant, the ablation without equivariance
// measurably is not, and a damaged checkpoint is refused.
#include <fstream>
#include <set>

#include "fit.h"
#include "policy_fixture.h"

namespace fs = std::filesystem;
using namespace equivbench;
using namespace equivbench::testing;

namespace {

const PluginDescriptor* find(PluginKind kind, const char* name) { return find_plugin(kind, name); }

// One pre-trained encoder per recipe and trained policies, on the shared small datasets.
class EquivActPlugin : public PolicyDatasets {
 protected:
  static ParamMap sizes() {
    return {{"encoder.hidden", "16"}, {"encoder.out_channels", "16"}, {"encoder.blocks", "2"},
            {"encoder.knn", "8"},     {"encoder.points", "256"},      {"twin.width", "20"}};
  }
  // Pre-trains a recipe; returns the checkpoint path and the log.
  static std::string pretrained(const std::string& recipe, std::string* log = nullptr) {
    auto policy = find(PluginKind::policy, "equivact")->create_policy();
    ParamMap p = sizes();
    p.insert({{"decoder.hidden", "64"},
              {"decoder.out_dim", "16"},
              {"nce.points", "128"},
              {"pretrain.steps", "150"},
              {"pretrain.batch", "4"},
              {"pretrain.lr", "0.002"},
              {"nce.tau", "0.1"}});
    TrainContext ctx = context("pre_" + recipe, p, log);
    ctx.recipe = recipe;
    std::string ckpt;
    Status s = policy->pretrain(ctx, &ckpt);
    EXPECT_TRUE(s.ok) << s.message;
    return ckpt;
  }
  static std::string trained(const std::string& name, const std::string& encoder, ParamMap extra) {
    auto policy = find(PluginKind::policy, "equivact")->create_policy();
    ParamMap p = sizes();
    p.insert({{"head.velocity_hidden", "32"},
              {"head.gripper_hidden", "16"},
              {"policy.steps", "1000"},
              {"policy.batch", "16"}});
    for (auto& kv : extra) p[kv.first] = kv.second;
    TrainContext ctx = context(name, p, nullptr);
    ctx.pretrained = encoder;
    std::string ckpt;
    Status s = policy->train(ctx, &ckpt);
    EXPECT_TRUE(s.ok) << s.message;
    return ckpt;
  }
};

// v -> s R v and g unchanged under random (s, R, t) of the whole observation: the median relative
// velocity error over 10 transforms below 1e-4 (float32; the worst below 1e-2 allows a near-tie of the
// nearest point), the gripper command unchanged.
void expect_sim3_equivariant(Policy& policy, const std::vector<Frame>& frames) {
  Rng rng(5, "test");
  std::vector<double> v_err, g_err;
  for (int trial = 0; trial < 10; ++trial) {
    const Frame& f = frames[trial * frames.size() / 10];
    const double s = rng.uniform(0.5, 2.0);
    const geo::Quat q = geo::quat_axis_angle({rng.normal(), rng.normal(), rng.normal()}, rng.uniform(0, 2 * geo::kPi));
    const geo::Vec3 t{rng.normal(), rng.normal(), rng.normal()};
    const Action a = act(policy, f.cloud, f.ee);
    const Action b = act(policy, transform_points(f.cloud, s, q, t), transform_points(f.ee, s, q, t));
    double num = 0, den = 0;
    for (int e = 0; e < 2; ++e) {
      const geo::Vec3 want = geo::scale(geo::rotate(q, {a.values[4 * e], a.values[4 * e + 1], a.values[4 * e + 2]}), s);
      for (int d = 0; d < 3; ++d) {
        num = std::max(num, std::abs(b.values[4 * e + d] - want[d]));
        den = std::max(den, std::abs(want[d]));
      }
      g_err.push_back(std::abs(b.values[4 * e + 3] - a.values[4 * e + 3]));
    }
    v_err.push_back(num / den);
  }
  std::sort(v_err.begin(), v_err.end());
  std::sort(g_err.begin(), g_err.end());
  EXPECT_LT(v_err[v_err.size() / 2], 1e-4);
  EXPECT_LT(v_err.back(), 1e-2);
  EXPECT_LT(g_err[g_err.size() / 2], 1e-4);
}

TEST_F(EquivActPlugin, PretrainingLowersTheLossAndRetrievesCorrespondencesAboveChance) {
  if (!find(PluginKind::policy, "equivact")) GTEST_SKIP() << "built without LibTorch";
  std::string log;
  pretrained("vn_psi", &log);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      log, m,
      std::regex(R"(loss ([0-9.]+) -> ([0-9.]+), held-out correspondence accuracy ([0-9.]+) \(chance ([0-9.]+)\))")))
      << log;
  const double first = std::stod(m[1]), last = std::stod(m[2]), accuracy = std::stod(m[3]), chance = std::stod(m[4]);
  EXPECT_LT(last, 0.8 * first) << log;
  EXPECT_GT(accuracy, 5 * chance) << log;  // a measured retrieval accuracy, not a print
}

// The probe at the end of pre-training scores every held-out pair and tells the two kinds apart by their
// meshes: on mixed pairs (group 0 one instance under two cameras, group 1 two instances) with all pairs
// but one held out, the view pairs counted are group 0's frames (one fewer if the training pair is one of
// them), and the metrics file holds the three accuracies.
TEST_F(EquivActPlugin, TheHeldOutProbeScoresEveryHeldOutPairAndSplitsViewPairsFromInstancePairs) {
  if (!find(PluginKind::policy, "equivact")) GTEST_SKIP() << "built without LibTorch";
  DataRequest r;
  r.task = find(PluginKind::task, "cloth_fold");
  r.backend = find(PluginKind::backend, "bullet");
  r.task_params = {{"obs.n_points", "256"}, {"pretrain.pairs", "mixed"}};
  r.kind = "pretrain";
  r.count = 4;
  r.path = (dir_ / "pretrain_mixed.h5").string();
  nlohmann::json summary;
  ASSERT_TRUE(generate_dataset(r, nullptr, &summary).ok);
  DatasetReader reader;
  ASSERT_TRUE(reader.open(r.path).ok);
  ASSERT_EQ(reader.num_groups(), 2);
  int64_t frames[2];
  for (int g = 0; g < 2; ++g) {
    PretrainMember a, b;
    ASSERT_TRUE(reader.read_member(g, 0, &a).ok && reader.read_member(g, 1, &b).ok);
    frames[g] = std::min(a.frames, b.frames);
  }

  ParamMap p = sizes();
  p.insert({{"decoder.hidden", "32"},
            {"decoder.out_dim", "16"},
            {"nce.points", "64"},
            {"pretrain.steps", "20"},
            {"pretrain.batch", "4"},
            {"pretrain.holdout", "0.99"}});
  std::string log;
  TrainContext ctx = context("pre_probe", p, &log);
  ctx.recipe = "vn_psi";
  ctx.pretrain_datasets = {r.path};
  std::string ckpt;
  auto policy = find(PluginKind::policy, "equivact")->create_policy();
  ASSERT_TRUE(policy->pretrain(ctx, &ckpt).ok);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(log, m,
                                std::regex(R"(on every held-out pair ([0-9.]+) over ([0-9]+), view pairs ([0-9.]+) )"
                                           R"(over ([0-9]+), instance pairs ([0-9.]+) over ([0-9]+))")))
      << log;
  const int64_t pairs = std::stoll(m[2]), views = std::stoll(m[4]), instances = std::stoll(m[6]);
  EXPECT_EQ(pairs, frames[0] + frames[1] - 1) << log;
  EXPECT_EQ(views + instances, pairs);
  EXPECT_GE(views, frames[0] - 1) << log;
  EXPECT_LE(views, frames[0]) << log;
  for (int k : {1, 3, 5}) {
    EXPECT_GE(std::stod(m[k]), 0.0);
    EXPECT_LE(std::stod(m[k]), 1.0);
  }
  std::ifstream metrics(fs::path(ctx.out_dir) / kMetricsFile);
  std::set<std::string> names;
  for (std::string line; std::getline(metrics, line);) names.insert(nlohmann::json::parse(line).at("name"));
  for (const char* name :
       {"held_out_accuracy", "held_out_accuracy_all", "held_out_accuracy_views", "held_out_accuracy_instances"})
    EXPECT_TRUE(names.count(name)) << name;
}

TEST_F(EquivActPlugin, PolicyReproducesTheDemonstratedActionsAndIsSim3Equivariant) {
  if (!find(PluginKind::policy, "equivact")) GTEST_SKIP() << "built without LibTorch";
  const std::string ckpt = trained("policy_vn", pretrained("vn_psi"), {});
  auto policy = find(PluginKind::policy, "equivact")->create_policy();
  ASSERT_TRUE(policy->load(ckpt, {}, 2).ok);
  const auto frames = demo_frames(demos());
  // an untrained policy is far from the demos; the trained one close
  const std::string untrained = trained("policy_untrained", pretrained("vn_psi"), {{"policy.steps", "1"}});
  auto before = find(PluginKind::policy, "equivact")->create_policy();
  ASSERT_TRUE(before->load(untrained, {}, 2).ok);
  const double err_before = velocity_error(*before, frames), err_after = velocity_error(*policy, frames);
  std::cout << "relative velocity error on training frames, frozen encoder: untrained " << err_before << ", trained "
            << err_after << std::endl;
  // measured: 0.84 -> 0.71 with 150 pre-training steps (the frozen features limit the fit; docs/policies.md)
  EXPECT_LT(err_after, 0.92 * err_before);
  // trained end to end (Ours w/o pre-training) the same heads fit the demonstrations better: 0.84 -> 0.50
  const std::string e2e =
      trained("policy_e2e_fit", "", {{"policy.train_encoder", "true"}, {"policy.steps", "500"}, {"policy.batch", "8"}});
  auto fitted = find(PluginKind::policy, "equivact")->create_policy();
  ASSERT_TRUE(fitted->load(e2e, {}, 2).ok);
  const double err_e2e = velocity_error(*fitted, frames);
  std::cout << "relative velocity error on training frames, end to end: " << err_e2e << std::endl;
  EXPECT_LT(err_e2e, 0.76);
  EXPECT_LT(err_e2e, 0.8 * err_before);

  expect_sim3_equivariant(*policy, frames);
}

// Every input channel the heads can take (the end-effector offsets and positions of the velocity
// branch, the global feature, several cached point draws) keeps the trained policy SIM(3)-equivariant,
// and the end-effector channels let the frozen-encoder heads fit the demonstrations better than the
// paper's local-only read-out with the same steps.
TEST_F(EquivActPlugin, EndEffectorAndGlobalChannelsKeepThePolicySim3Equivariant) {
  if (!find(PluginKind::policy, "equivact")) GTEST_SKIP() << "built without LibTorch";
  const std::string encoder = pretrained("vn_psi");
  const auto frames = demo_frames(demos());
  const std::string local = trained("policy_local_400", encoder, {{"policy.steps", "400"}});
  const std::string eef = trained("policy_eef", encoder,
                                  {{"policy.steps", "400"},
                                   {"head.velocity_input", "local_eef"},
                                   {"head.velocity_global", "true"},
                                   {"policy.cache_draws", "2"}});
  auto a = find(PluginKind::policy, "equivact")->create_policy();
  auto b = find(PluginKind::policy, "equivact")->create_policy();
  ASSERT_TRUE(a->load(local, {}, 2).ok);
  ASSERT_TRUE(b->load(eef, {}, 2).ok);
  const double err_local = velocity_error(*a, frames), err_eef = velocity_error(*b, frames);
  std::cout << "relative velocity error on training frames, 400 steps: local " << err_local
            << ", with eef and global channels " << err_eef << std::endl;
  EXPECT_LT(err_eef, err_local);
  expect_sim3_equivariant(*b, frames);
  // likewise without the end-effector's own position (offsets only) and without the local features
  // (Theta_R and the end-effector channels only)
  for (const char* key : {"head.eef_position", "head.velocity_local"}) {
    const std::string ckpt = trained(std::string("policy_eef_without_") + key, encoder,
                                     {{"policy.steps", "100"},
                                      {"head.velocity_input", "local_eef"},
                                      {"head.velocity_global", "true"},
                                      {key, "false"}});
    auto policy = find(PluginKind::policy, "equivact")->create_policy();
    ASSERT_TRUE(policy->load(ckpt, {}, 2).ok) << key;
    expect_sim3_equivariant(*policy, frames);
  }
  // a scalar twin fed the same channels stays measurably non-equivariant
  const std::string twin =
      trained("policy_twin_eef", pretrained("twin_psi"),
              {{"policy.steps", "100"}, {"head.velocity_input", "local_eef"}, {"head.velocity_global", "true"}});
  auto c = find(PluginKind::policy, "equivact")->create_policy();
  ASSERT_TRUE(c->load(twin, {}, 2).ok);
  EXPECT_GT(yaw_equivariance_error(*c, frames), 1e-2);
}

// The investigations' switches (H62-H65) train when given values they can use and refuse, naming the
// key, values they cannot.
TEST_F(EquivActPlugin, InvestigationSwitchesTrainOrRefuseNamingTheKey) {
  if (!find(PluginKind::policy, "equivact")) GTEST_SKIP() << "built without LibTorch";
  const std::string encoder = pretrained("vn_psi");
  // four draws per frame, three of them cropped by a vertical plane
  trained("policy_view_crop", encoder,
          {{"policy.steps", "20"}, {"policy.cache_draws", "4"}, {"policy.view_crop", "0.5"}});
  auto refused = [&](const char* recipe, ParamMap extra, const std::string& key) {
    auto policy = find(PluginKind::policy, "equivact")->create_policy();
    ParamMap p = sizes();
    p.insert({{"nce.points", "64"}, {"pretrain.steps", "2"}, {"pretrain.batch", "2"}, {"policy.steps", "2"}});
    for (auto& kv : extra) p[kv.first] = kv.second;
    TrainContext ctx = context(std::string("refused_") + recipe, p, nullptr);
    std::string ckpt;
    Status st;
    if (recipe[0]) {
      ctx.recipe = recipe;
      st = policy->pretrain(ctx, &ckpt);
    } else {
      ctx.pretrained = encoder;
      st = policy->train(ctx, &ckpt);
    }
    EXPECT_FALSE(st.ok) << key;
    EXPECT_NE(st.message.find(key), std::string::npos) << st.message;
  };
  refused("", {{"head.velocity_local", "false"}}, "head.velocity_local");  // a velocity branch with no input
  refused("", {{"policy.view_crop", "1"}}, "policy.view_crop");
  refused("", {{"policy.view_crop", "0.5"}}, "policy.cache_draws");  // one draw: nothing would be cropped
  refused("twin_psi", {{"nce.global_weight", "1"}}, "nce.global_weight");
  refused("vn_psi", {{"encoder.block_context", "everything"}}, "block_context");
  refused("vn_psi", {{"nce.global_weight", "-1"}}, "nce.global_weight");
  refused("vn_psi", {{"nce.global_weight", "1"}, {"pretrain.batch", "1"}}, "nce.global_weight");
  // and the global term itself pre-trains
  auto policy = find(PluginKind::policy, "equivact")->create_policy();
  ParamMap p = sizes();
  p.insert({{"nce.points", "64"}, {"pretrain.steps", "5"}, {"pretrain.batch", "4"}, {"nce.global_weight", "1"}});
  TrainContext ctx = context("pre_global_term", p, nullptr);
  ctx.recipe = "vn_psi";
  std::string ckpt;
  const Status st = policy->pretrain(ctx, &ckpt);
  EXPECT_TRUE(st.ok) << st.message;
}

// `equivbench fit` splits one open-loop pass over the demonstrations by phase and by demonstration: both
// splits hold every frame once, and the overall mean square speeds are the splits' frame-weighted means.
TEST_F(EquivActPlugin, FitSplitsEveryFrameOnceByPhaseAndByDemonstration) {
  if (!find(PluginKind::policy, "equivact")) GTEST_SKIP() << "built without LibTorch";
  const std::string ckpt = trained("policy_fit", "", {{"policy.train_encoder", "true"}, {"policy.steps", "2"}});
  FitOptions o;
  o.checkpoint = ckpt;
  o.demos = demos();
  o.phases = 3;
  const nlohmann::json r = fit_report(*find(PluginKind::policy, "equivact"), o);
  ASSERT_EQ(r["per_demonstration"].size(), r["demonstrations"].get<size_t>());
  ASSERT_EQ(r["phases"].size(), 3u);
  const int frames = r["all"]["frames"].get<int>();
  ASSERT_GT(frames, 0);
  for (const char* split : {"phases", "per_demonstration"}) {
    int n = 0;
    double demo2 = 0, policy2 = 0;
    for (const auto& row : r[split]) {
      const int f = row["frames"].get<int>();
      n += f;
      demo2 += f * std::pow(row["demo_speed_rms"].get<double>(), 2);
      policy2 += f * std::pow(row["policy_speed_rms"].get<double>(), 2);
    }
    EXPECT_EQ(n, frames) << split;
    EXPECT_NEAR(demo2 / n, std::pow(r["all"]["demo_speed_rms"].get<double>(), 2), 1e-9) << split;
    EXPECT_NEAR(policy2 / n, std::pow(r["all"]["policy_speed_rms"].get<double>(), 2), 1e-9) << split;
  }
  for (size_t d = 0; d < r["per_demonstration"].size(); ++d)
    EXPECT_EQ(r["per_demonstration"][d]["demonstration"].get<size_t>(), d);
}

TEST_F(EquivActPlugin, AblationWithoutEquivarianceIsMeasurablyNotEquivariant) {
  if (!find(PluginKind::policy, "equivact")) GTEST_SKIP() << "built without LibTorch";
  const std::string ckpt = trained("policy_twin", pretrained("twin_psi"), {});
  auto policy = find(PluginKind::policy, "equivact")->create_policy();
  ASSERT_TRUE(policy->load(ckpt, {}, 2).ok);
  const auto frames = demo_frames(demos());
  const double worst = yaw_equivariance_error(*policy, frames);
  EXPECT_GT(worst, 1e-2);
}

TEST_F(EquivActPlugin, WithoutPretrainingTrainsEndToEndAndDamagedCheckpointsAreRefused) {
  if (!find(PluginKind::policy, "equivact")) GTEST_SKIP() << "built without LibTorch";
  const std::string ckpt = trained("policy_e2e", "", {{"policy.train_encoder", "true"}, {"policy.steps", "20"}});
  auto policy = find(PluginKind::policy, "equivact")->create_policy();
  ASSERT_TRUE(policy->load(ckpt, {}, 1).ok);
  // truncated
  const std::string broken = (dir_ / "truncated.pt").string();
  fs::copy_file(ckpt, broken);
  fs::resize_file(broken, fs::file_size(broken) / 2);
  Status s = policy->load(broken, {}, 1);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find(broken), std::string::npos) << s.message;
  // not a checkpoint at all
  const std::string text = (dir_ / "text.pt").string();
  std::ofstream(text) << "hello";
  s = policy->load(text, {}, 1);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find(text), std::string::npos) << s.message;
  // a frozen encoder without a recipe is a configuration error, not a crash
  auto fresh = find(PluginKind::policy, "equivact")->create_policy();
  std::string out;
  s = fresh->train(context("no_encoder", sizes(), nullptr), &out);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("pre-training recipe"), std::string::npos) << s.message;
}

}  // namespace
