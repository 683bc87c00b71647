#include "fit.h"

#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <stdexcept>

#include "equivbench/dataset.h"

namespace equivbench {

namespace {

// Sums of one phase bin (or of all frames).
struct FitSums {
  int frames = 0, effector_frames = 0, directed = 0, gripper_right = 0;
  double err2 = 0, norm2 = 0, pred2 = 0, cosine = 0;

  void add(const float* predicted, const float* demo, int effectors) {
    ++frames;
    for (int e = 0; e < effectors; ++e) {
      const float* p = predicted + 4 * e;
      const float* d = demo + 4 * e;
      double dot = 0, pp = 0, dd = 0;
      for (int k = 0; k < 3; ++k) {
        err2 += (p[k] - d[k]) * (p[k] - d[k]);
        dot += p[k] * d[k];
        pp += p[k] * p[k];
        dd += d[k] * d[k];
      }
      norm2 += dd;
      pred2 += pp;
      // the direction is only meaningful where the demonstration moves (1 mm/s)
      if (dd > 1e-6) {
        cosine += dot / std::sqrt(std::max(pp * dd, 1e-24));
        ++directed;
      }
      gripper_right += (p[3] >= 0.5f) == (d[3] >= 0.5f);
      ++effector_frames;
    }
  }
  nlohmann::json to_json() const {
    const double n = std::max(1, effector_frames);
    // where the demonstration stands still (its hold at the end) only the speeds say anything
    return {{"frames", frames},
            {"velocity_rel_error", norm2 > 1e-12 ? nlohmann::json(std::sqrt(err2 / norm2)) : nlohmann::json()},
            {"demo_speed_rms", std::sqrt(norm2 / n)},
            {"policy_speed_rms", std::sqrt(pred2 / n)},
            {"velocity_cosine", directed ? cosine / directed : 0.0},
            {"gripper_accuracy", double(gripper_right) / n}};
  }
};

}  // namespace

nlohmann::json fit_report(const PluginDescriptor& plugin, const FitOptions& o) {
  if (o.phases < 1) throw std::runtime_error("--phases must be at least 1");
  auto policy = plugin.create_policy();
  if (Status s = policy->load(o.checkpoint, o.params, 1); !s) throw std::runtime_error(s.message);
  DatasetReader reader;
  if (Status s = reader.open(o.demos); !s) throw std::runtime_error(s.message);
  std::vector<FitSums> bins(o.phases), per_demo(reader.num_demos());
  FitSums all;
  for (int d = 0; d < reader.num_demos(); ++d) {
    DemoRecord rec;
    if (Status s = reader.read_demo(d, &rec); !s) throw std::runtime_error(s.message);
    policy->reset(o.seed + d);
    const int E = rec.effectors, N = rec.points;
    for (int t = 0; t < rec.steps; ++t) {
      Observation obs;
      obs.points.assign(rec.obs_points.begin() + size_t(t) * N * 3, rec.obs_points.begin() + size_t(t + 1) * N * 3);
      obs.ee_pos.assign(rec.obs_ee_pos.begin() + size_t(t) * E * 3, rec.obs_ee_pos.begin() + size_t(t + 1) * E * 3);
      obs.gripper.assign(rec.obs_gripper.begin() + size_t(t) * E, rec.obs_gripper.begin() + size_t(t + 1) * E);
      obs.t = t;
      Action act;
      if (Status s = policy->act(obs, &act); !s) throw std::runtime_error(s.message);
      if (act.values.size() != size_t(4 * E))
        throw std::runtime_error(
            fmt::format("{}: the policy returned {} values for {} end-effectors", o.checkpoint, act.values.size(), E));
      const float* demo = rec.actions.data() + size_t(t) * 4 * E;
      const int bin = std::min(o.phases - 1, t * o.phases / std::max(rec.steps, 1));
      bins[bin].add(act.values.data(), demo, E);
      per_demo[d].add(act.values.data(), demo, E);
      all.add(act.values.data(), demo, E);
    }
  }
  nlohmann::json phases = nlohmann::json::array();
  for (int b = 0; b < o.phases; ++b) {
    nlohmann::json j = bins[b].to_json();
    j["phase"] = {double(b) / o.phases, double(b + 1) / o.phases};
    phases.push_back(j);
  }
  // demonstration k of `data --setup S` is evaluation episode k of S: rows to set beside its scene
  nlohmann::json demos = nlohmann::json::array();
  for (int d = 0; d < reader.num_demos(); ++d) {
    nlohmann::json j = per_demo[d].to_json();
    j["demonstration"] = d;
    demos.push_back(j);
  }
  return {{"checkpoint", o.checkpoint}, {"demos", o.demos}, {"demonstrations", reader.num_demos()},
          {"all", all.to_json()},       {"phases", phases}, {"per_demonstration", demos}};
}

int cmd_fit(const PluginDescriptor& plugin, const FitOptions& o, bool json) {
  const nlohmann::json r = fit_report(plugin, o);
  if (json) {
    std::cout << r.dump(1) << "\n";
    return 0;
  }
  std::cout << fmt::format("{} on {} ({} demonstrations), open loop:\n", o.checkpoint, o.demos,
                           r["demonstrations"].get<int>());
  std::cout
      << "phase t/T     frames  velocity rel. error  velocity cosine  speed demo / policy (m/s)  gripper accuracy\n";
  auto row = [](const std::string& label, const nlohmann::json& j) {
    const std::string rel =
        j["velocity_rel_error"].is_null() ? "-" : fmt::format("{:.3f}", j["velocity_rel_error"].get<double>());
    std::cout << fmt::format("{:<12} {:>7}  {:>19}  {:>15.3f}  {:>12.4f} / {:<12.4f}  {:>16.3f}\n", label,
                             j["frames"].get<int>(), rel, j["velocity_cosine"].get<double>(),
                             j["demo_speed_rms"].get<double>(), j["policy_speed_rms"].get<double>(),
                             j["gripper_accuracy"].get<double>());
  };
  for (const auto& ph : r["phases"])
    row(fmt::format("{:g}-{:g}", ph["phase"][0].get<double>(), ph["phase"][1].get<double>()), ph);
  row("all", r["all"]);
  if (o.by_demo)
    for (const auto& d : r["per_demonstration"]) row(fmt::format("demo {}", d["demonstration"].get<int>()), d);
  return 0;
}

}  // namespace equivbench
