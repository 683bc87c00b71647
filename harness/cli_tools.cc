// The tools: data, stretch, record, act and fit here, expert, views and rollout in cli_episode_tools.cc;
// all eight registered with their options in add_tool_commands.
#include <signal.h>

#include <fmt/format.h>

#include <atomic>
#include <cmath>
#include <iostream>

#include "camera.h"
#include "cli.h"
#include "cli_episode_tools.h"
#include "datagen.h"
#include "episode.h"
#include "equivbench/params.h"
#include "fit.h"
#include "mesh_stretch.h"

namespace equivbench {
namespace {

struct DataArgs {
  std::string task, kind = "demos", backend = "bullet", out, setup = "original";
  int count = 0;
  uint64_t seed = 0;
  std::string demo_length = "sketch";
  int demo_views = 1;
  std::vector<std::string> params, backend_params;
};

int cmd_data(const DataArgs& a) {
  PluginRegistry reg;
  reg.scan_default();
  TaskAndBackend tb = find_task_backend(reg, a.task, a.backend);
  if (a.kind != "demos" && a.kind != "pretrain") throw std::runtime_error("--kind must be demos or pretrain");
  DataRequest req;
  req.task = tb.task;
  req.backend = tb.backend;
  req.kind = a.kind;
  req.count = a.count > 0 ? a.count : (a.kind == "demos" ? 50 : 200);
  if (a.demo_length != "sketch" && a.demo_length != "horizon")
    throw std::runtime_error("--demo-length must be sketch or horizon");
  req.demos_to_horizon = a.demo_length == "horizon";
  req.demo_views = a.demo_views;
  check_setup(*tb.task, a.setup);
  if (a.setup != "original" && a.kind != "demos") throw std::runtime_error("--setup applies to --kind demos only");
  req.setup = a.setup;
  req.study_seed = a.seed;
  req.task_params = parse_params(a.params, tb.task->params, "task " + a.task);
  req.backend_params = parse_params(a.backend_params, tb.backend->params, "backend " + a.backend);
  req.path = a.out.empty() ? a.task + "-" + a.kind + ".h5" : a.out;
  nlohmann::json summary;
  const bool tty = isatty(STDOUT_FILENO);
  Status s = generate_dataset(
      req,
      [&](double f, const std::string& m) {
        if (tty) std::cout << fmt::format("\r{:5.1f}%  {}   ", 100 * f, m) << std::flush;
      },
      &summary);
  if (tty) std::cout << "\n";
  if (!s) throw std::runtime_error(s.message);
  std::cout << fmt::format("{}: {} {} kept of {} attempts ({} discarded) in {:.1f} s\n", req.path,
                           summary["kept"].get<int>(), a.kind == "demos" ? "demonstrations" : "groups",
                           summary["attempts"].get<int>(), summary["discarded"].get<int>(),
                           summary["wall_s"].get<double>());
  return 0;
}

int cmd_stretch(const std::string& dataset, bool json) {
  LinkStretch st;
  if (Status s = measure_link_stretch(dataset, &st); !s) throw std::runtime_error(s.message);
  if (json) {
    std::cout << nlohmann::json{{"dataset", dataset}, {"members", st.members}, {"frames", st.frames},
                                {"links", st.links},  {"mean", st.mean},       {"p95_frame_max", st.p95_frame_max},
                                {"max", st.max}}
                     .dump(1)
              << "\n";
    return 0;
  }
  std::cout << fmt::format(
      "{}: {} links over {} frames of {} members, each against the member's first frame\n"
      "  mean link stretch {:.1f} %, 95th percentile of each frame's largest {:.1f} %, largest {:.1f} %\n",
      dataset, st.links, st.frames, st.members, 100 * st.mean, 100 * st.p95_frame_max, 100 * st.max);
  return 0;
}

struct RecordArgs {
  std::string task, backend = "remote", out;
  int episodes = 10;
  int64_t first = 0;
  uint64_t seed = 0;
  double min_reward = kDemoMinReward;
  std::vector<std::string> params, backend_params;
};

std::atomic<bool> g_record_interrupted{false};

int cmd_record(const RecordArgs& a) {
  PluginRegistry reg;
  reg.scan_default();
  TaskAndBackend tb = find_task_backend(reg, a.task, a.backend);
  RecordRequest req;
  req.task = tb.task;
  req.backend = tb.backend;
  req.episodes = a.episodes;
  req.first = a.first;
  req.min_reward = a.min_reward;
  req.study_seed = a.seed;
  req.task_params = parse_params(a.params, tb.task->params, "task " + a.task);
  req.backend_params = parse_params(a.backend_params, tb.backend->params, "backend " + a.backend);
  req.path = a.out;
  req.interrupted = &g_record_interrupted;
  // Ctrl-C ends the recording between control steps: the episode under way is dropped, the rest kept
  struct sigaction sa {};
  sa.sa_handler = [](int) { g_record_interrupted = true; };
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  nlohmann::json summary;
  Status s = record_demonstrations(req, &summary);
  if (!s) throw std::runtime_error(s.message);
  std::cout << fmt::format(
      "{}: {} demonstrations recorded ({} not kept) in {:.1f} s; a study imports them with data.demos_files\n",
      req.path, summary["kept"].get<int>(), summary["discarded"].get<int>(), summary["wall_s"].get<double>());
  return 0;
}

struct ActArgs {
  std::string checkpoint, cloud, eef, gripper, plugin = "equivact";
  std::vector<std::string> params;
  bool json = false;
};

std::vector<float> parse_floats(const std::string& text, const char* what) {
  std::vector<float> out;
  std::string item;
  for (char c : text + ";") {
    if (c == ',' || c == ';') {
      if (item.empty()) continue;
      char* end = nullptr;
      out.push_back(std::strtof(item.c_str(), &end));
      if (*end != '\0') throw std::runtime_error(std::string(what) + ": '" + item + "' is not a number");
      item.clear();
    } else if (c != ' ') {
      item += c;
    }
  }
  return out;
}

int cmd_act(const ActArgs& a) {
  PluginRegistry reg;
  reg.scan_default();
  const PluginDescriptor& p = find_plugin(reg, PluginKind::policy, a.plugin);
  auto policy = p.create_policy();
  if (Status s = policy->load(a.checkpoint, parse_params(a.params, p.params, a.plugin), 1); !s)
    throw std::runtime_error(s.message);
  Observation obs;
  if (Status s = load_cloud(a.cloud, &obs.points); !s) throw std::runtime_error(s.message);
  const int total = obs.num_points();
  if (const int dropped = drop_nonfinite_points(&obs.points); dropped > 0)
    std::cerr << a.cloud << ": dropped " << dropped << " of " << total << " points with a non-finite coordinate\n";
  if (obs.num_points() < kMinCloudPoints)
    throw std::runtime_error(a.cloud + ": " + std::to_string(obs.num_points()) +
                             " finite points; a policy needs at least " + std::to_string(kMinCloudPoints));
  obs.ee_pos = parse_floats(a.eef, "--eef");
  if (obs.ee_pos.empty() || obs.ee_pos.size() % 3 != 0) throw std::runtime_error("--eef: expected x,y,z[;x,y,z]");
  for (float v : obs.ee_pos)
    if (!std::isfinite(v)) throw std::runtime_error("--eef: a coordinate is not finite");
  obs.gripper =
      a.gripper.empty() ? std::vector<float>(obs.ee_pos.size() / 3, 0.f) : parse_floats(a.gripper, "--gripper");
  if (obs.gripper.size() != obs.ee_pos.size() / 3) throw std::runtime_error("--gripper: one value per end-effector");
  policy->reset(0);
  Action act;
  if (Status s = policy->act(obs, &act); !s) throw std::runtime_error(s.message);
  for (float v : act.values)  // a non-finite command must never reach a robot
    if (!std::isfinite(v)) throw std::runtime_error("the policy returned a non-finite action for " + a.cloud);
  if (act.values.size() != 4 * obs.gripper.size())
    throw std::runtime_error("the policy returned " + std::to_string(act.values.size()) + " action values for " +
                             std::to_string(obs.gripper.size()) + " end effectors");
  nlohmann::json out = nlohmann::json::array();
  for (size_t e = 0; e < obs.gripper.size(); ++e)
    out.push_back({{"velocity", {act.values[4 * e], act.values[4 * e + 1], act.values[4 * e + 2]}},
                   {"gripper", act.values[4 * e + 3]},
                   {"closed", act.values[4 * e + 3] >= 0.5f}});
  if (a.json) {
    std::cout << out.dump(1) << "\n";
  } else {
    for (size_t e = 0; e < out.size(); ++e)
      std::cout << fmt::format("end-effector {}: velocity ({:+.4f}, {:+.4f}, {:+.4f}) m/s, gripper {:.3f} ({})\n", e,
                               act.values[4 * e], act.values[4 * e + 1], act.values[4 * e + 2], act.values[4 * e + 3],
                               act.values[4 * e + 3] >= 0.5f ? "close" : "open");
  }
  return 0;
}

}  // namespace

void add_tool_commands(CLI::App& app, CommandRun* chosen) {
  struct Options {
    ExpertArgs ea, va;
    DataArgs da;
    RecordArgs rca;
    std::string stretch_dataset;
    bool stretch_json = false;
    ActArgs aa;
    FitOptions fo;
    std::vector<std::string> fit_params;
    bool fit_json = false;
    RolloutArgs ra;
  };
  auto o = std::make_shared<Options>();  // owned by the callbacks, so it lives as long as `app`
  ExpertArgs& ea = o->ea;
  DataArgs& da = o->da;
  RecordArgs& rca = o->rca;
  ActArgs& aa = o->aa;
  FitOptions& fo = o->fo;
  std::vector<std::string>& fit_params = o->fit_params;
  bool& fit_json = o->fit_json;
  RolloutArgs& ra = o->ra;
  auto* expert =
      app.add_subcommand("expert", "run the scripted expert of a task and print each episode's final reward");
  expert->add_option("--task", ea.task, "task plugin")->required();
  expert->add_option("--setup", ea.setup, "evaluation setup (default original)");
  expert->add_option("--episodes", ea.episodes, "episodes (default 5)");
  expert->add_option("--first", ea.first, "index of the first episode (default 0)");
  expert->add_option("--backend", ea.backend, "backend plugin (default bullet)");
  expert->add_option("--seed", ea.seed, "study seed (default 0)");
  expert->add_option("--param", ea.params, "task parameter key=value (repeatable)");
  expert->add_option("--backend-param", ea.backend_params,
                     "backend parameter key=value (repeatable; `plugins` lists them)");
  expert->add_flag("--json", ea.json, "print JSON");

  auto* views = app.add_subcommand(
      "views",
      "how far one Rot (or Rot+Scale) scene's first cloud lies from the same scene's with the camera turned with it");
  views->add_option("--task", o->va.task, "task plugin")->required();
  o->va.setup = "rot";
  views->add_option("--setup", o->va.setup, "rot (against rot_view, the default) or rot_scale (against rot_scale_view)")
      ->check(CLI::IsMember({"rot", "rot_scale"}));
  views->add_option("--episodes", o->va.episodes, "evaluation episodes (default 5)");
  views->add_option("--first", o->va.first, "index of the first episode (default 0)");
  views->add_option("--backend", o->va.backend, "backend plugin (default bullet)");
  views->add_option("--seed", o->va.seed, "study seed (default 0)");
  views->add_option("--param", o->va.params, "task parameter key=value (repeatable)");
  views->add_flag("--json", o->va.json, "print JSON");

  auto* data = app.add_subcommand("data", "write a task's demonstrations or pre-training samples to an HDF5 dataset");
  data->add_option("--task", da.task, "task plugin")->required();
  data->add_option("--kind", da.kind, "demos or pretrain (default demos)");
  data->add_option("--count", da.count, "demonstrations, or pre-training episodes (default 50 / 200)");
  data->add_option("--backend", da.backend, "backend plugin (default bullet)");
  data->add_option("--seed", da.seed, "study seed (default 0)");
  data->add_option("--param", da.params, "task parameter key=value (repeatable)");
  data->add_option("--backend-param", da.backend_params,
                   "backend parameter key=value (repeatable; `plugins` lists them)");
  data->add_option("--out", da.out, "output file (default <task>-<kind>.h5)");
  data->add_option("--demo-length", da.demo_length,
                   "demonstrations end with the expert's sketch (default) or go on to the horizon");
  data->add_option("--demo-views", da.demo_views,
                   "cameras recording each demonstration, turned 360/V degrees apart about the vertical through the "
                   "target (default 1; a study's data.demo_views)")
      ->check(CLI::Range(1, kMaxDemoViews));
  data->add_option("--setup", da.setup,
                   "demonstrations in the evaluation scenes of this setup (demo k = evaluation episode k), for "
                   "`fit` (default original: the canonical scene policies train on)");

  auto* stretch = app.add_subcommand(
      "stretch",
      "how far a pre-training dataset's cloth links stretch from their lengths in each member's first frame");
  stretch->add_option("dataset", o->stretch_dataset, "pre-training dataset (HDF5), e.g. a data cell's dataset.h5")
      ->required();
  stretch->add_flag("--json", o->stretch_json, "print JSON");

  auto* record = app.add_subcommand(
      "record", "record teleoperated demonstrations from a robot into a demonstrations file (docs/hardware.md)");
  record->add_option("--task", rca.task, "task plugin")->required();
  record->add_option("--out", rca.out, "demonstrations file to write (HDF5)")->required();
  record->add_option("--episodes", rca.episodes, "episodes to record (default 10)");
  record->add_option("--first", rca.first, "index of the first episode: its scene and seeds (default 0)");
  record->add_option("--seed", rca.seed, "study seed the scenes are drawn with (default 0)");
  record->add_option("--min-reward", rca.min_reward,
                     "keep only episodes scoring at least this (default 0.9, as generated demos)");
  record->add_option("--backend", rca.backend, "backend plugin with the teleop capability (default remote)");
  record->add_option("--param", rca.params, "task parameter key=value (repeatable)");
  record->add_option("--backend-param", rca.backend_params,
                     "backend parameter key=value, e.g. endpoint=tcp://robot:5555 (repeatable)");

  auto* actc = app.add_subcommand("act", "print the action a trained policy takes for one observation read from files");
  actc->add_option("--checkpoint", aa.checkpoint, "policy checkpoint")->required();
  actc->add_option("--cloud", aa.cloud, "segmented point cloud, .pcd or .ply, world frame")->required();
  actc->add_option("--eef", aa.eef, "end-effector positions x,y,z[;x,y,z]")->required();
  actc->add_option("--gripper", aa.gripper, "gripper states g[,g] (default open)");
  actc->add_option("--policy", aa.plugin, "policy plugin (default equivact)");
  actc->add_option("--param", aa.params, "policy parameter key=value (repeatable)");
  actc->add_flag("--json", aa.json, "print JSON");

  auto* fit =
      app.add_subcommand("fit", "how well a trained policy reproduces demonstrations, open loop, by phase of the demo");
  fit->add_option("--checkpoint", fo.checkpoint, "policy checkpoint")->required();
  fit->add_option("--demos", fo.demos, "demonstrations (HDF5), e.g. a data cell's dataset.h5")->required();
  fit->add_option("--policy", fo.plugin, "policy plugin (default equivact)");
  fit->add_option("--param", fit_params, "policy parameter key=value (repeatable)");
  fit->add_option("--phases", fo.phases, "bins of normalised demonstration time (default 10)");
  fit->add_flag("--by-demo", fo.by_demo, "also one row per demonstration (with --setup data, demo k is episode k)");
  fit->add_flag("--json", fit_json, "print JSON");

  auto* rollout =
      app.add_subcommand("rollout", "run one episode, writing its point clouds (PCD) and a picture (PNG) per step");
  rollout->add_option("--task", ra.episode.task, "task plugin")->required();
  rollout->add_option("--video", ra.video, "also film the episode into this WebM file (VP9, 5 frames a second)");
  rollout->add_option("--setup", ra.episode.setup, "evaluation setup (default original)");
  rollout->add_option("--episode", ra.episode.first, "episode index (default 0)");
  rollout->add_option("--backend", ra.episode.backend, "backend plugin (default bullet)");
  rollout->add_option("--seed", ra.episode.seed, "study seed (default 0)");
  rollout->add_option("--param", ra.episode.params, "task parameter key=value (repeatable)");
  rollout->add_option("--backend-param", ra.episode.backend_params,
                      "backend parameter key=value (repeatable; `plugins` lists them)");
  rollout->add_option("--policy", ra.plugin, "policy plugin (default: the task's expert)");
  rollout->add_option("--checkpoint", ra.checkpoint, "the policy's checkpoint");
  rollout->add_option("--policy-param", ra.policy_params, "policy parameter key=value (repeatable)");
  rollout->add_option("--out", ra.out, "output directory")->required();
  rollout->add_flag("!--no-images", ra.images, "skip the PNG pictures");

  expert->callback([o, chosen] { *chosen = [o] { return cmd_expert(o->ea); }; });
  views->callback([o, chosen] { *chosen = [o] { return cmd_views(o->va); }; });
  data->callback([o, chosen] { *chosen = [o] { return cmd_data(o->da); }; });
  stretch->callback([o, chosen] { *chosen = [o] { return cmd_stretch(o->stretch_dataset, o->stretch_json); }; });
  record->callback([o, chosen] { *chosen = [o] { return cmd_record(o->rca); }; });
  actc->callback([o, chosen] { *chosen = [o] { return cmd_act(o->aa); }; });
  rollout->callback([o, chosen] { *chosen = [o] { return cmd_rollout(o->ra); }; });
  fit->callback([o, chosen] {
    *chosen = [o] {
      PluginRegistry reg;
      reg.scan_default();
      const PluginDescriptor& p = find_plugin(reg, PluginKind::policy, o->fo.plugin);
      o->fo.params = parse_params(o->fit_params, p.params, o->fo.plugin);
      return cmd_fit(p, o->fo, o->fit_json);
    };
  });
}

}  // namespace equivbench
