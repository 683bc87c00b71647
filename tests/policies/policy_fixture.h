// Small cloth_fold datasets shared by the policy plugin tests, and helpers to train and query
// policies through the plugin interface only.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "datagen.h"
#include "equivbench/dataset.h"
#include "equivbench/geometry.h"
#include "equivbench/random.h"
#include "main_registry.h"
#include "plugin_loader.h"

namespace equivbench::testing {

inline const PluginRegistry& registry() { return main_registry(); }

inline const PluginDescriptor* find_plugin(PluginKind kind, const char* name) {
  const LoadedPlugin* p = registry().find(kind, name);
  return p ? p->descriptor : nullptr;
}

// 3 demonstrations and 4 pre-training episodes of cloth_fold with 256-point clouds.
class PolicyDatasets : public ::testing::Test {
 public:
  static void SetUpTestSuite() {
    dir_ = std::filesystem::temp_directory_path() / ("eb_policy_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    DataRequest r;
    r.task = find_plugin(PluginKind::task, "cloth_fold");
    r.backend = find_plugin(PluginKind::backend, "bullet");
    ASSERT_TRUE(r.task && r.backend);
    r.task_params = {{"obs.n_points", "256"}};
    nlohmann::json summary;
    r.kind = "demos";
    r.count = 3;
    r.path = demos();
    ASSERT_TRUE(generate_dataset(r, nullptr, &summary).ok);
    r.kind = "pretrain";
    r.count = 4;
    r.path = pretrain();
    ASSERT_TRUE(generate_dataset(r, nullptr, &summary).ok);
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(dir_); }
  static std::string demos() { return (dir_ / "demos.h5").string(); }
  static std::string pretrain() { return (dir_ / "pretrain.h5").string(); }

  // A training context whose log lines are collected into *log.
  static TrainContext context(const std::string& name, ParamMap params, std::string* log) {
    TrainContext ctx;
    ctx.task = "cloth_fold";
    ctx.demo_datasets = {demos()};
    ctx.pretrain_datasets = {pretrain()};
    ctx.out_dir = (dir_ / name).string();
    std::filesystem::create_directories(ctx.out_dir);
    ctx.params = std::move(params);
    ctx.seed = 3;
    ctx.threads = 1;  // ctest runs two tests at once on two cores
    ctx.log = [name, log](const std::string& line) {
      std::cout << "[" << name << "] " << line << std::endl;
      if (log) *log += line + "\n";
    };
    return ctx;
  }
  inline static std::filesystem::path dir_;
};

struct Frame {
  std::vector<float> cloud, ee, action;
};

inline std::vector<Frame> demo_frames(const std::string& path, int stride = 3) {
  DatasetReader r;
  EXPECT_TRUE(r.open(path).ok);
  std::vector<Frame> out;
  for (int d = 0; d < r.num_demos(); ++d) {
    DemoRecord rec;
    EXPECT_TRUE(r.read_demo(d, &rec).ok);
    for (int t = 0; t < rec.steps; t += stride) {
      Frame f;
      f.cloud.assign(rec.obs_points.begin() + t * rec.points * 3, rec.obs_points.begin() + (t + 1) * rec.points * 3);
      f.ee.assign(rec.obs_ee_pos.begin() + t * 6, rec.obs_ee_pos.begin() + (t + 1) * 6);
      f.action.assign(rec.actions.begin() + t * 8, rec.actions.begin() + (t + 1) * 8);
      out.push_back(f);
    }
  }
  return out;
}

inline Action act(Policy& p, const std::vector<float>& cloud, const std::vector<float>& ee) {
  Observation o;
  o.points = cloud;
  o.ee_pos = ee;
  o.gripper = {1, 1};
  p.reset(42);
  Action a;
  EXPECT_TRUE(p.act(o, &a).ok);
  return a;
}

// Relative velocity error of a policy against the demonstrated actions.
inline double velocity_error(Policy& p, const std::vector<Frame>& frames) {
  double err = 0, norm = 0;
  for (const auto& f : frames) {
    const Action a = act(p, f.cloud, f.ee);
    for (int e = 0; e < 2; ++e)
      for (int d = 0; d < 3; ++d) {
        err += std::pow(a.values[4 * e + d] - f.action[4 * e + d], 2);
        norm += std::pow(f.action[4 * e + d], 2);
      }
  }
  return std::sqrt(err / norm);
}

// Applies p -> s R p + t to a flat xyz list.
inline std::vector<float> transform_points(const std::vector<float>& pts, double s, const geo::Quat& q,
                                           const geo::Vec3& t) {
  std::vector<float> out;
  for (size_t i = 0; i < pts.size(); i += 3) {
    const geo::Vec3 w = geo::add(geo::scale(geo::rotate(q, {pts[i], pts[i + 1], pts[i + 2]}), s), t);
    out.insert(out.end(), {float(w[0]), float(w[1]), float(w[2])});
  }
  return out;
}

// Worst relative deviation from v' = R v under a 90-degree yaw, over some frames.
inline double yaw_equivariance_error(Policy& p, const std::vector<Frame>& frames) {
  const geo::Quat yaw = geo::quat_yaw(geo::kPi / 2);
  double worst = 0;
  for (int trial = 0; trial < 5; ++trial) {
    const Frame& f = frames[trial * frames.size() / 5];
    const Action a = act(p, f.cloud, f.ee);
    const Action b = act(p, transform_points(f.cloud, 1, yaw, {0, 0, 0}), transform_points(f.ee, 1, yaw, {0, 0, 0}));
    for (int e = 0; e < 2; ++e) {
      const geo::Vec3 want = geo::rotate(yaw, {a.values[4 * e], a.values[4 * e + 1], a.values[4 * e + 2]});
      const double num = geo::norm(geo::sub({b.values[4 * e], b.values[4 * e + 1], b.values[4 * e + 2]}, want));
      worst = std::max(worst, num / std::max(1e-9, geo::norm(want)));
    }
  }
  return worst;
}

// "loss A -> B" in a log.
inline bool loss_fell(const std::string& log, double factor, std::string* why) {
  std::smatch m;
  if (!std::regex_search(log, m, std::regex(R"(loss ([0-9.eE+-]+) -> ([0-9.eE+-]+))"))) {
    *why = "no loss line in: " + log;
    return false;
  }
  const double first = std::stod(m[1]), last = std::stod(m[2]);
  *why = "loss " + std::to_string(first) + " -> " + std::to_string(last);
  return last < factor * first;
}

}  // namespace equivbench::testing
