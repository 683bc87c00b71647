#include "study.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>

#include "equivbench/interfaces.h"
#include "equivbench/params.h"
#include "plugin_loader.h"
#include "study_reader.h"
#include "yaml_file.h"

namespace fs = std::filesystem;
using namespace equivbench::study_file;

namespace equivbench {

const char* profile_name(Profile p) {
  switch (p) {
    case Profile::smoke:
      return "smoke";
    case Profile::quick:
      return "quick";
    case Profile::paper:
      return "paper";
  }
  return "?";
}

bool parse_profile(const std::string& text, Profile* p) {
  if (text == "smoke")
    *p = Profile::smoke;
  else if (text == "quick")
    *p = Profile::quick;
  else if (text == "paper")
    *p = Profile::paper;
  else
    return false;
  return true;
}

StudyError::StudyError(std::vector<std::string> problems)
    : std::runtime_error("invalid study:\n  " + join(problems)), problems_(std::move(problems)) {}

namespace {

// Profile defaults of the harness-level sizes (docs/study-files.md); every one can be set in a study.
struct ProfileDefaults {
  int demos, pretrain, episodes;
  std::vector<int> seeds;
};
ProfileDefaults defaults_for(Profile p) {
  switch (p) {
    case Profile::smoke:
      return {2, 4, 2, {0}};
    case Profile::quick:
      return {20, 40, 10, {0}};
    case Profile::paper:
      return {50, 200, 50, {0, 1, 2}};
  }
  return {0, 0, 0, {0}};
}

ParamMap merged(ParamMap base, const std::map<std::string, ParamMap>& per_task, const std::string& task) {
  if (auto it = per_task.find(task); it != per_task.end())
    for (const auto& [key, value] : it->second) base[key] = value;
  return base;
}

void set_everywhere(const std::string& key, const std::string& value, ParamMap* params,
                    std::map<std::string, ParamMap>* per_task) {
  (*params)[key] = value;
  for (auto& t : *per_task) t.second.erase(key);
}

}  // namespace

ParamMap MethodDef::params_for(const std::string& task) const { return merged(params, task_params, task); }

ParamMap MethodDef::recipe_params_for(const std::string& task) const {
  return merged(recipe_params, task_recipe_params, task);
}

void MethodDef::set_param_everywhere(const std::string& key, const std::string& value) {
  set_everywhere(key, value, &params, &task_params);
}

void MethodDef::set_recipe_param_everywhere(const std::string& key, const std::string& value) {
  set_everywhere(key, value, &recipe_params, &task_recipe_params);
}

std::vector<std::string> Study::all_tasks() const {
  std::vector<std::string> out;
  for (const auto& a : artefacts)
    for (const auto& t : a.tasks)
      if (std::find(out.begin(), out.end(), t) == out.end()) out.push_back(t);
  return out;
}

int Study::demos_for(const std::string& task) const {
  auto it = data_per_task.find(task);
  if (it != data_per_task.end() && it->second.count("demos")) return it->second.at("demos");
  return demos;
}

int Study::pretrain_for(const std::string& task) const {
  auto it = data_per_task.find(task);
  if (it != data_per_task.end() && it->second.count("pretrain")) return it->second.at("pretrain");
  return pretrain;
}

#ifndef EQUIVBENCH_SOURCE_DIR
#define EQUIVBENCH_SOURCE_DIR ""
#endif

std::vector<std::string> methods_file_candidates(const std::string& study_path) {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  std::vector<fs::path> places = {
      fs::path(study_path).parent_path() / ".." / "policies" / "methods.yaml",  // studies/ of a tree
      exe.parent_path() / ".." / "share" / "equivbench" / "methods.yaml"};      // an install prefix
  if (const std::string src = EQUIVBENCH_SOURCE_DIR; !src.empty())
    places.push_back(fs::path(src) / "policies" / "methods.yaml");  // the tree this binary was built from
  std::vector<std::string> out;
  for (const auto& p : places) out.push_back(fs::weakly_canonical(p, ec).string());
  return out;
}

std::string default_methods_file(const std::string& study_path) {
  for (const auto& p : methods_file_candidates(study_path))
    if (fs::exists(p)) return p;
  return "";
}

namespace {

const std::set<std::string> kStages = {"data", "pretrain", "train", "eval"};

Study load_checked(const std::string& path, const PluginRegistry* registry, const std::string& backend_override,
                   const std::string& profile_override, Checker& c);

}  // namespace

// Every problem the checks know is reported with its line; a value of a shape no check expected (a list
// where a name belongs, a path the file system refuses) is still a StudyError naming the file, never an
// exception of another kind.
Study load_study(const std::string& path, const PluginRegistry* registry, const std::string& backend_override,
                 const std::string& profile_override) {
  std::error_code ec;
  const std::string file = fs::exists(path, ec) ? fs::canonical(path, ec).string() : path;
  const std::string named = file.empty() ? path : file;
  Checker c(named);
  try {
    return load_checked(named, registry, backend_override, profile_override, c);
  } catch (const StudyError&) {
    throw;
  } catch (const YAML::Exception& e) {
    c.problems().push_back(named + ":" + std::to_string(e.mark.line + 1) + ": a value of an unexpected shape (" +
                           e.msg + ")");
  } catch (const std::exception& e) {
    c.problems().push_back(named + ": " + e.what());
  }
  throw StudyError(c.problems());
}

namespace {

// study, title, profile (the command line's --profile wins), and the profile's default sizes
void read_identity(Checker& c, const YAML::Node& root, const std::string& profile_override, Study& study) {
  if (!root["study"])
    c.fail(root, "study", "missing: every study needs a name");
  else
    c.scalar(root["study"], "study", &study.name);
  if (root["title"]) c.scalar(root["title"], "title", &study.title);
  std::string profile_text = profile_override;
  if (profile_text.empty() && root["profile"]) c.scalar(root["profile"], "profile", &profile_text);
  if (profile_text.empty()) profile_text = "quick";
  if (!parse_profile(profile_text, &study.profile))
    c.fail(root["profile"], "profile", "unknown profile '" + profile_text + "' (smoke, quick or paper)");
  const ProfileDefaults def = defaults_for(study.profile);
  study.demos = def.demos;
  study.pretrain = def.pretrain;
  study.episodes = def.episodes;
  study.seeds = def.seeds;
}

// seed, seeds, episodes, oracle
void read_sizes(Checker& c, const YAML::Node& root, Study& study) {
  if (root["seed"]) c.as(root["seed"], "seed", &study.seed, "a non-negative integer");
  if (const auto s = root["seeds"]) {
    if (!s.IsSequence() || s.size() == 0)
      c.fail(s, "seeds", "expected a non-empty list of integers");
    else {
      study.seeds.clear();
      for (const auto& item : s) {
        int v = 0;
        if (c.as(item, "seeds", &v, "an integer")) study.seeds.push_back(v);
      }
    }
  }
  if (const auto e = root["episodes"]) {
    std::string text;
    if (resolve_param(c, e, "episodes", study.profile, &text) && !parse_count(text, &study.episodes))
      c.fail(e, "episodes", "expected a positive integer, got '" + text + "'");
  }
  if (root["oracle"]) c.as(root["oracle"], "oracle", &study.oracle, "true or false");
}

// data: counts, demonstration length and noise, imported demonstrations, the pre-training backend
void read_data(Checker& c, const YAML::Node& root, Study& study) {
  if (const auto d = root["data"]) {
    if (c.expect_map(d, "data",
                     {"demos", "pretrain", "demo_length", "demo_noise", "demo_views", "tasks", "pretrain_backend",
                      "demos_files"})) {
      if (const auto f = d["demos_files"]; f && c.expect_map(f, "data.demos_files", {}))
        for (const auto& kv : f) {
          const std::string task = kv.first.as<std::string>();
          std::string file;
          if (!c.scalar(kv.second, task, &file)) continue;
          fs::path path = fs::path(file).is_absolute() ? fs::path(file) : fs::path(c.file()).parent_path() / file;
          if (!fs::is_regular_file(path))
            c.fail(kv.second, task, "demonstrations file " + path.string() + " does not exist");
          study.demos_files[task] = fs::absolute(path).lexically_normal().string();
        }
      if (d["pretrain_backend"]) c.scalar(d["pretrain_backend"], "pretrain_backend", &study.pretrain_backend);
      auto read_count = [&](const YAML::Node& n, const std::string& key, int* out) {
        std::string text;
        if (resolve_param(c, n, key, study.profile, &text) && !parse_count(text, out))
          c.fail(n, key, "expected a positive integer, got '" + text + "'");
      };
      if (d["demos"]) read_count(d["demos"], "demos", &study.demos);
      if (d["pretrain"]) read_count(d["pretrain"], "pretrain", &study.pretrain);
      if (d["demo_noise"]) {
        std::string text;
        if (resolve_param(c, d["demo_noise"], "demo_noise", study.profile, &text)) {
          char* end = nullptr;
          study.demo_noise = std::strtod(text.c_str(), &end);
          if (text.empty() || *end || !(study.demo_noise >= 0 && study.demo_noise <= 0.5))
            c.fail(d["demo_noise"], "demo_noise", "expected a noise scale in [0, 0.5] m/s, got '" + text + "'");
        }
      }
      if (d["demo_views"]) {
        read_count(d["demo_views"], "demo_views", &study.demo_views);
        if (study.demo_views > kMaxDemoViews)
          c.fail(
              d["demo_views"], "demo_views",
              "expected 1 to " + std::to_string(kMaxDemoViews) + " cameras, got " + std::to_string(study.demo_views));
      }
      if (d["demo_length"]) {
        std::string text;
        if (resolve_param(c, d["demo_length"], "demo_length", study.profile, &text)) {
          if (text != "sketch" && text != "horizon")
            c.fail(d["demo_length"], "demo_length", "expected sketch or horizon, got '" + text + "'");
          study.demos_to_horizon = text == "horizon";
        }
      }
      if (const auto t = d["tasks"]; t && c.expect_map(t, "data.tasks", {}))
        for (const auto& kv : t)
          if (c.expect_map(kv.second, kv.first.as<std::string>(), {"demos", "pretrain"}))
            for (const auto& f : kv.second) {
              int v = 0;
              read_count(f.second, f.first.as<std::string>(), &v);
              study.data_per_task[kv.first.as<std::string>()][f.first.as<std::string>()] = v;
            }
    }
  }
}

// limits: per-stage wall time and memory of a cell
void read_limits(Checker& c, const YAML::Node& root, Study& study) {
  if (const auto l = root["limits"]) {
    if (c.expect_map(l, "limits", {"cell_seconds", "cell_memory_mb"})) {
      if (const auto s = l["cell_seconds"]) {
        if (s.IsMap()) {
          for (const auto& kv : s) {
            std::string stage = kv.first.as<std::string>();
            if (!kStages.count(stage)) c.fail(kv.first, stage, "unknown stage (data, pretrain, train, eval)");
            double v = 0;
            if (c.as(kv.second, stage, &v, "seconds")) study.limits.cell_seconds[stage] = v;
          }
        } else {
          double v = 0;
          if (c.as(s, "cell_seconds", &v, "seconds"))
            for (const auto& st : kStages) study.limits.cell_seconds[st] = v;
        }
      }
      if (l["cell_memory_mb"]) c.as(l["cell_memory_mb"], "cell_memory_mb", &study.limits.cell_memory_mb, "megabytes");
    }
  }
}

// report: success threshold, videos
void read_report(Checker& c, const YAML::Node& root, Study& study) {
  if (const auto r = root["report"]) {
    if (c.expect_map(r, "report", {"success_threshold", "videos"})) {
      double& t = study.report.success_threshold;
      if (r["success_threshold"] && c.as(r["success_threshold"], "success_threshold", &t, "a reward in (0, 1]") &&
          !(t > 0 && t <= 1))
        c.fail(r["success_threshold"], "success_threshold", "expected a reward in (0, 1], got " + std::to_string(t));
      if (r["videos"]) c.as(r["videos"], "videos", &study.report.videos, "true or false");
    }
  }
}

// backend and backend_config (the command line's --backend wins); a robot needs a simulator for
// pre-training data
void read_backend(Checker& c, const YAML::Node& root, const PluginRegistry* registry,
                  const std::string& backend_override, Study& study) {
  study.backend = backend_override;
  if (study.backend.empty() && root["backend"]) c.scalar(root["backend"], "backend", &study.backend);
  if (study.backend.empty()) study.backend = "bullet";
  const PluginDescriptor* backend = find_plugin(registry, PluginKind::backend, study.backend);
  if (registry && !backend)
    c.fail(root["backend"], "backend",
           "no backend plugin '" + study.backend + "' (" + available(registry, PluginKind::backend) + ")");

  if (const auto bc = root["backend_config"])
    check_params(c, bc, "backend " + study.backend, study.profile, backend ? &backend->params : nullptr,
                 &study.backend_params);

  // pre-training data comes from a simulator: a robot cannot pose sampled states (the paper's recipe)
  if (!study.pretrain_backend.empty()) {
    const PluginDescriptor* pb = find_plugin(registry, PluginKind::backend, study.pretrain_backend);
    if (registry && !pb)
      c.fail(root["data"]["pretrain_backend"], "pretrain_backend",
             "no backend plugin '" + study.pretrain_backend + "' (" + available(registry, PluginKind::backend) + ")");
    else if (pb && has_capability(*pb, capability::hardware))
      c.fail(root["data"]["pretrain_backend"], "pretrain_backend",
             "'" + study.pretrain_backend + "' is not a simulator");
  } else if (backend && has_capability(*backend, capability::hardware)) {
    c.fail(root["backend"], "backend",
           "backend '" + study.backend +
               "' is a robot; pre-training data needs a simulator: set data.pretrain_backend (e.g. bullet)");
  }
}

// the tasks the artefacts name: known, runnable on their backends, with the setups asked for;
// tasks_config and the per-task data sections name only those
void read_tasks(Checker& c, const YAML::Node& root, const PluginRegistry* registry, Study& study) {
  std::map<std::string, const PluginDescriptor*> tasks;
  for (const auto& a : study.artefacts) {
    if (a.tasks.empty()) c.fail(root, a.name, "artefact '" + a.name + "' names no task");
    // with the oracle on, an artefact of no method holds the experts alone (a physics or task study)
    if (a.methods.empty() && !study.oracle)
      c.fail(root, a.name, "artefact '" + a.name + "' names no method (and the study's oracle is off)");
    if (a.setups.empty()) c.fail(root, a.name, "artefact '" + a.name + "' names no setup");
  }
  for (const auto& task : study.all_tasks()) {
    const PluginDescriptor* t = find_plugin(registry, PluginKind::task, task);
    tasks[task] = t;
    if (registry && !t) {
      c.fail(root["artefacts"] ? root["artefacts"] : root["tasks"], task,
             "unknown task (" + available(registry, PluginKind::task) + ")");
      continue;
    }
    if (!t) continue;
    // can the backend run it? (the descriptor says; the task is not instantiated)
    const TaskInfo& info = t->task;
    std::set<std::string> checked;  // each backend that runs this task can run it
    for (const auto& a : study.artefacts) {
      if (std::find(a.tasks.begin(), a.tasks.end(), task) == a.tasks.end() || !checked.insert(a.backend).second)
        continue;
      const PluginDescriptor* b = find_plugin(registry, PluginKind::backend, a.backend);
      if (!b) continue;
      for (const auto& cap : t->capabilities)
        if (!has_capability(*b, cap))
          c.fail(a.backend == study.backend ? root["backend"] : root["artefacts"], task,
                 "backend '" + a.backend + "' cannot run task '" + task + "': it lacks the '" + cap +
                     "' capability (it has: " + join(b->capabilities, ", ") + ")");
    }
    for (const auto& a : study.artefacts)
      if (std::find(a.tasks.begin(), a.tasks.end(), task) != a.tasks.end())
        for (const auto& setup : a.setups)
          if (std::find(info.setups.begin(), info.setups.end(), setup) == info.setups.end())
            c.fail(root["artefacts"] ? root["artefacts"] : root["setups"], setup,
                   "task '" + task + "' has no evaluation setup '" + setup + "' (it has: " + join(info.setups, ", ") +
                       ")");
  }
  check_task_params(c, root["tasks_config"], "tasks_config", study, registry, &study.task_params);
  for (const auto& [task, _] : study.demos_files)
    if (!tasks.count(task))
      c.fail(root["data"]["demos_files"], task, "data.demos_files names a task the study does not run");
  if (const auto dt = study.data_per_task; !dt.empty())
    for (const auto& [task, _] : dt)
      if (!tasks.count(task)) c.fail(root["data"], task, "data.tasks names a task the study does not run");
}

Study load_checked(const std::string& path, const PluginRegistry* registry, const std::string& backend_override,
                   const std::string& profile_override, Checker& c) {
  Study study;
  study.file = path;
  YAML::Node root = load_yaml_file(study.file, &c.problems());
  if (!root) throw StudyError(c.problems());
  if (!c.expect_map(root, "", kStudyKeys)) throw StudyError(c.problems());
  read_identity(c, root, profile_override, study);
  read_sizes(c, root, study);
  read_data(c, root, study);
  read_limits(c, root, study);
  read_report(c, root, study);
  read_backend(c, root, registry, backend_override, study);
  read_artefacts(c, root, registry, backend_override, study);
  read_tasks(c, root, registry, study);
  read_methods(c, root, registry, &study);
  if (!c.problems().empty()) throw StudyError(c.problems());
  return study;
}

}  // namespace

}  // namespace equivbench
