#include "study.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>

#include "equivbench/interfaces.h"
#include "equivbench/params.h"
#include "plugin_loader.h"
#include "yaml_file.h"

namespace fs = std::filesystem;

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

static std::string join(const std::vector<std::string>& items, const char* sep = "\n  ") {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) out += (i ? sep : "") + items[i];
  return out;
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

// Collects problems with file and line; `at` formats the location of a node.
class Checker {
 public:
  explicit Checker(std::string file) : file_(std::move(file)) {}
  std::string at(const YAML::Node& node) const {
    if (!node.IsDefined() || node.Mark().line < 0) return file_;
    return file_ + ":" + std::to_string(node.Mark().line + 1);
  }
  void fail(const YAML::Node& node, const std::string& key, const std::string& message) {
    problems_.push_back(at(node) + ": " + (key.empty() ? "" : "'" + key + "': ") + message);
  }
  // Unknown keys in a mapping are errors (with the closest allowed ones listed).
  bool expect_map(const YAML::Node& node, const std::string& key, const std::set<std::string>& allowed) {
    if (!node.IsMap()) {
      fail(node, key, "expected a mapping");
      return false;
    }
    for (const auto& kv : node) {
      std::string k = kv.first.as<std::string>();
      if (!allowed.empty() && !allowed.count(k)) {
        std::vector<std::string> names(allowed.begin(), allowed.end());
        fail(kv.first, k, "unknown key (allowed: " + join(names, ", ") + ")");
      }
    }
    return true;
  }
  bool scalar(const YAML::Node& node, const std::string& key, std::string* out) {
    if (!node.IsScalar()) {
      fail(node, key, "expected a single value");
      return false;
    }
    *out = node.Scalar();
    return true;
  }
  template <typename T>
  bool as(const YAML::Node& node, const std::string& key, T* out, const char* what) {
    try {
      if (!node.IsScalar()) throw YAML::Exception(node.Mark(), "not a scalar");
      *out = node.as<T>();
      return true;
    } catch (const YAML::Exception&) {
      fail(node, key, std::string("expected ") + what + ", got " + describe(node));
      return false;
    }
  }
  bool string_list(const YAML::Node& node, const std::string& key, std::vector<std::string>* out) {
    if (!node.IsSequence()) {
      fail(node, key, "expected a list, got " + describe(node));
      return false;
    }
    out->clear();
    for (const auto& item : node) {
      std::string s;
      if (scalar(item, key, &s)) out->push_back(s);
    }
    return true;
  }
  static std::string describe(const YAML::Node& node) {
    if (node.IsScalar()) return "'" + node.Scalar() + "'";
    if (node.IsSequence()) return "a list";
    if (node.IsMap()) return "a mapping";
    return "nothing";
  }
  std::vector<std::string>& problems() { return problems_; }
  const std::string& file() const { return file_; }

 private:
  std::string file_;
  std::vector<std::string> problems_;
};

// A parameter value: a scalar, or a per-profile mapping {smoke: .., quick: .., paper: ..}.
bool resolve_param(Checker& c, const YAML::Node& node, const std::string& key, Profile profile, std::string* out) {
  if (node.IsMap()) {
    for (const auto& kv : node) {
      Profile p;
      if (!parse_profile(kv.first.as<std::string>(), &p)) {
        c.fail(kv.first, key, "per-profile values take only the keys smoke, quick, paper");
        return false;
      }
    }
    YAML::Node v = node[profile_name(profile)];
    if (!v) return false;  // not set at this profile: the plugin's default applies
    return c.scalar(v, key, out);
  }
  return c.scalar(node, key, out);
}

// Checks parameter values against a plugin's declarations.
void check_params(Checker& c, const YAML::Node& node, const std::string& owner, Profile profile,
                  const std::vector<ParamSpec>* specs, ParamMap* out) {
  if (!node) return;
  if (node.IsSequence()) {  // a list of mappings, merged in order (shared blocks through YAML aliases)
    for (const auto& part : node) check_params(c, part, owner, profile, specs, out);
    return;
  }
  if (!node.IsMap()) {
    c.fail(node, owner, "expected a mapping of parameters (or a list of them)");
    return;
  }
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    std::string value;
    if (!resolve_param(c, kv.second, key, profile, &value)) continue;
    if (specs) {
      auto it = std::find_if(specs->begin(), specs->end(), [&](const ParamSpec& s) { return s.key == key; });
      if (it == specs->end()) {
        std::vector<std::string> names;
        for (const auto& s : *specs) names.push_back(s.key);
        c.fail(kv.first, key,
               "unknown parameter of " + owner + " (accepted: " + (names.empty() ? "none" : join(names, ", ")) + ")");
        continue;
      }
      std::string why;
      if (!param_text_valid(it->type, value, &why)) {
        c.fail(kv.second, key, why);
        continue;
      }
    }
    (*out)[key] = value;
  }
}

// A positive integer count.
bool parse_count(const std::string& text, int* out) {
  std::string why;
  if (!param_text_valid(ParamType::integer, text, &why)) return false;
  long long v = std::stoll(text);
  if (v < 1 || v > 100000000) return false;
  *out = static_cast<int>(v);
  return true;
}

const PluginDescriptor* find_plugin(const PluginRegistry* reg, PluginKind kind, const std::string& name) {
  if (!reg) return nullptr;
  const LoadedPlugin* p = reg->find(kind, name);
  return p ? p->descriptor : nullptr;
}

std::string available(const PluginRegistry* reg, PluginKind kind) {
  auto names = reg->names(kind);
  return names.empty() ? "none found on the plugin path" : "available: " + join(names, ", ");
}

}  // namespace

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

const std::set<std::string> kStudyKeys = {
    "study",    "title",  "include",      "profile", "backend",      "seed",           "seeds",
    "episodes", "oracle", "methods_file", "data",    "tasks_config", "backend_config", "method_overrides",
    "variants", "limits", "artefacts",    "tasks",   "methods",      "setups",         "report"};
const std::set<std::string> kArtefactKeys = {"name", "title", "backend", "tasks", "methods", "setups", "paper"};
const std::set<std::string> kMethodKeys = {"label", "plugin", "color", "recipe", "recipe_params", "params", "doc"};
// A study's own method variants: a catalogue method with some of its parameters changed.
const std::set<std::string> kVariantKeys = {"base", "label", "color", "doc", "recipe_params", "params"};
const std::set<std::string> kStages = {"data", "pretrain", "train", "eval"};

void parse_artefacts(Checker& c, const YAML::Node& root, const std::string& study_name, std::vector<Artefact>* out,
                     std::vector<std::string>* includes_seen, int depth);

// Reads the artefact list of one study file (and, recursively, of the files it includes).
void parse_artefact_file(const std::string& path, Checker& parent, const YAML::Node& at, std::vector<Artefact>* out,
                         std::vector<std::string>* seen, int depth) {
  std::string canon = fs::weakly_canonical(path).string();
  if (std::find(seen->begin(), seen->end(), canon) != seen->end() || depth > 8) {
    parent.fail(at, "include", "'" + path + "' is included twice or in a cycle");
    return;
  }
  seen->push_back(canon);
  Checker c(canon);
  YAML::Node root = load_yaml_file(canon, &c.problems());
  if (root && c.expect_map(root, "", kStudyKeys)) {
    std::string name = root["study"] ? root["study"].as<std::string>() : fs::path(canon).stem().string();
    parse_artefacts(c, root, name, out, seen, depth + 1);
  }
  for (auto& p : c.problems()) parent.problems().push_back(p);
}

void parse_artefacts(Checker& c, const YAML::Node& root, const std::string& study_name, std::vector<Artefact>* out,
                     std::vector<std::string>* seen, int depth) {
  if (const auto inc = root["include"]) {
    std::vector<std::string> files;
    if (c.string_list(inc, "include", &files))
      for (const auto& f : files) {
        fs::path p = fs::path(c.file()).parent_path() / f;
        parse_artefact_file(p.string(), c, inc, out, seen, depth);
      }
  }
  auto read_lists = [&](const YAML::Node& node, Artefact* a) {
    if (node["tasks"]) c.string_list(node["tasks"], "tasks", &a->tasks);
    if (node["methods"]) c.string_list(node["methods"], "methods", &a->methods);
    if (node["setups"]) c.string_list(node["setups"], "setups", &a->setups);
  };
  Artefact defaults;
  read_lists(root, &defaults);
  if (const auto list = root["artefacts"]) {
    if (!list.IsSequence()) {
      c.fail(list, "artefacts", "expected a list");
      return;
    }
    for (const auto& node : list) {
      if (!c.expect_map(node, "artefacts", kArtefactKeys)) continue;
      Artefact a = defaults;
      if (!node["name"])
        c.fail(node, "name", "every artefact needs a name");
      else
        c.scalar(node["name"], "name", &a.name);
      if (node["title"]) c.scalar(node["title"], "title", &a.title);
      if (node["backend"]) c.scalar(node["backend"], "backend", &a.backend);
      read_lists(node, &a);
      if (node["paper"]) {
        // method -> task -> setup -> number
        nlohmann::json j = nlohmann::json::object();
        const auto p = node["paper"];
        if (c.expect_map(p, "paper", {}))
          for (const auto& m : p) {
            if (!c.expect_map(m.second, "paper", {})) continue;
            for (const auto& t : m.second) {
              if (!c.expect_map(t.second, "paper", {})) continue;
              for (const auto& s : t.second) {
                double v = 0;
                if (c.as(s.second, "paper", &v, "a number"))
                  j[m.first.as<std::string>()][t.first.as<std::string>()][s.first.as<std::string>()] = v;
              }
            }
          }
        a.paper = j;
      }
      out->push_back(a);
    }
  } else if (!defaults.tasks.empty() || !defaults.methods.empty()) {
    defaults.name = study_name;
    out->push_back(defaults);
  }
}

}  // namespace

namespace {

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

Study load_checked(const std::string& path, const PluginRegistry* registry, const std::string& backend_override,
                   const std::string& profile_override, Checker& c) {
  Study study;
  study.file = path;
  YAML::Node root = load_yaml_file(study.file, &c.problems());
  if (!root) throw StudyError(c.problems());
  if (!c.expect_map(root, "", kStudyKeys)) throw StudyError(c.problems());

  // --- identity and profile ---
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

  // --- sizes ---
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
  if (const auto d = root["data"]) {
    if (c.expect_map(d, "data",
                     {"demos", "pretrain", "demo_length", "demo_noise", "tasks", "pretrain_backend", "demos_files"})) {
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

  if (const auto r = root["report"]) {
    if (c.expect_map(r, "report", {"success_threshold", "videos"})) {
      double& t = study.report.success_threshold;
      if (r["success_threshold"] && c.as(r["success_threshold"], "success_threshold", &t, "a reward in (0, 1]") &&
          !(t > 0 && t <= 1))
        c.fail(r["success_threshold"], "success_threshold", "expected a reward in (0, 1], got " + std::to_string(t));
      if (r["videos"]) c.as(r["videos"], "videos", &study.report.videos, "true or false");
    }
  }

  // --- backend ---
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

  // --- artefacts (with includes) ---
  std::vector<std::string> seen = {study.file};
  parse_artefacts(c, root, study.name, &study.artefacts, &seen, 0);
  if (study.artefacts.empty()) c.fail(root, "artefacts", "the study names no artefact (tasks x methods x setups)");

  // --- backends: --backend overrides every artefact's; else the artefact's, else the study's ---
  for (auto& a : study.artefacts) {
    if (!backend_override.empty() || a.backend.empty()) a.backend = study.backend;
    if (registry && a.backend != study.backend && !find_plugin(registry, PluginKind::backend, a.backend))
      c.fail(root["artefacts"], a.name,
             "artefact '" + a.name + "' names backend '" + a.backend + "' (" +
                 available(registry, PluginKind::backend) + ")");
  }

  // --- tasks ---
  std::map<std::string, const PluginDescriptor*> tasks;
  for (const auto& a : study.artefacts) {
    if (a.tasks.empty()) c.fail(root, a.name, "artefact '" + a.name + "' names no task");
    if (a.methods.empty()) c.fail(root, a.name, "artefact '" + a.name + "' names no method");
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
  if (const auto tc = root["tasks_config"]; tc && c.expect_map(tc, "tasks_config", {}))
    for (const auto& kv : tc) {
      std::string task = kv.first.as<std::string>();
      if (!tasks.count(task)) {
        c.fail(kv.first, task, "tasks_config names a task the study does not run");
        continue;
      }
      check_params(c, kv.second, "task " + task, study.profile, tasks[task] ? &tasks[task]->params : nullptr,
                   &study.task_params[task]);
    }
  for (const auto& [task, _] : study.demos_files)
    if (!tasks.count(task))
      c.fail(root["data"]["demos_files"], task, "data.demos_files names a task the study does not run");
  if (const auto dt = study.data_per_task; !dt.empty())
    for (const auto& [task, _] : dt)
      if (!tasks.count(task)) c.fail(root["data"], task, "data.tasks names a task the study does not run");

  // --- methods ---
  study.methods_file =
      root["methods_file"]
          ? fs::weakly_canonical(fs::path(study.file).parent_path() / root["methods_file"].as<std::string>()).string()
          : default_methods_file(study.file);
  if (study.methods_file.empty()) {
    std::string looked;
    for (const auto& p : methods_file_candidates(study.file)) looked += (looked.empty() ? "" : ", ") + p;
    c.fail(root, "methods_file",
           "no methods file given and none found where the default is looked for (" + looked +
               "); name one with methods_file: PATH");
    throw StudyError(c.problems());
  }
  Checker mc(study.methods_file);
  YAML::Node methods_root = load_yaml_file(study.methods_file, &mc.problems());
  YAML::Node catalogue = methods_root ? methods_root["methods"] : YAML::Node();
  if (methods_root && (!catalogue || !catalogue.IsMap()))
    mc.fail(methods_root, "methods", "the methods file needs a top-level 'methods' mapping");
  const YAML::Node overrides = root["method_overrides"];
  if (overrides && c.expect_map(overrides, "method_overrides", {}))
    for (const auto& kv : overrides) {
      bool used = false;
      for (const auto& a : study.artefacts)
        used |= std::find(a.methods.begin(), a.methods.end(), kv.first.as<std::string>()) != a.methods.end();
      if (!used) c.fail(kv.first, kv.first.as<std::string>(), "method_overrides names a method the study does not run");
    }
  for (const auto& a : study.artefacts)
    for (const auto& name : a.methods) {
      if (study.methods.count(name)) continue;
      MethodDef m;
      m.name = name;
      if (name == "oracle") {
        m.label = "Oracle (expert)";
        m.color = "#7f7f7f";
        m.oracle = true;
        study.methods[name] = m;
        continue;
      }
      // a variant defined by the study names its base method in the catalogue
      const YAML::Node variants = root["variants"];
      YAML::Node variant;
      std::string base = name;
      if (variants && c.expect_map(variants, "variants", {}) && variants[name]) {
        variant = variants[name];
        if (!c.expect_map(variant, name, kVariantKeys)) continue;
        if (!variant["base"] || !c.scalar(variant["base"], "base", &base)) {
          c.fail(variant, name, "a variant needs 'base': the catalogue method it changes");
          continue;
        }
        if (catalogue && catalogue.IsMap() && catalogue[name]) {
          c.fail(variants[name], name, "a variant may not reuse the name of a catalogue method");
          continue;
        }
      }
      const YAML::Node node = catalogue && catalogue.IsMap() ? catalogue[base] : YAML::Node();
      if (!node) {
        std::vector<std::string> known;
        if (catalogue && catalogue.IsMap())
          for (const auto& kv : catalogue) known.push_back(kv.first.as<std::string>());
        c.fail(variant             ? variant["base"]
               : root["artefacts"] ? root["artefacts"]
                                   : root["methods"],
               base, "unknown method (not in " + study.methods_file + "; known: " + join(known, ", ") + ")");
        continue;
      }
      if (!mc.expect_map(node, name, kMethodKeys)) continue;
      if (!node["plugin"]) {
        mc.fail(node, name, "missing 'plugin'");
        continue;
      }
      mc.scalar(node["plugin"], "plugin", &m.plugin);
      m.label = node["label"] ? node["label"].as<std::string>() : name;
      m.color = node["color"] ? node["color"].as<std::string>() : "#333333";
      if (node["recipe"]) mc.scalar(node["recipe"], "recipe", &m.recipe);
      const PluginDescriptor* p = find_plugin(registry, PluginKind::policy, m.plugin);
      if (registry && !p) {
        mc.fail(node["plugin"], "plugin",
                "method '" + name + "' needs policy plugin '" + m.plugin + "' (" +
                    available(registry, PluginKind::policy) + ")");
        continue;
      }
      const std::vector<ParamSpec>* recipe_specs = nullptr;
      if (p && !m.recipe.empty()) {
        for (const auto& r : p->recipes)
          if (r.name == m.recipe) recipe_specs = &r.params;
        if (!recipe_specs) {
          std::vector<std::string> names;
          for (const auto& r : p->recipes) names.push_back(r.name);
          mc.fail(node["recipe"], "recipe",
                  "plugin '" + m.plugin + "' has no pre-training recipe '" + m.recipe +
                      "' (it has: " + (names.empty() ? "none" : join(names, ", ")) + ")");
        }
      }
      check_params(mc, node["params"], "plugin " + m.plugin, study.profile, p ? &p->params : nullptr, &m.params);
      check_params(mc, node["recipe_params"], "recipe " + m.recipe, study.profile, recipe_specs, &m.recipe_params);
      if (variant) {
        if (variant["label"]) c.scalar(variant["label"], "label", &m.label);
        if (variant["color"]) c.scalar(variant["color"], "color", &m.color);
        check_params(c, variant["params"], "plugin " + m.plugin, study.profile, p ? &p->params : nullptr, &m.params);
        check_params(c, variant["recipe_params"], "recipe " + m.recipe, study.profile, recipe_specs, &m.recipe_params);
      }
      if (overrides && overrides[name])
        check_params(c, overrides[name], "plugin " + m.plugin, study.profile, p ? &p->params : nullptr, &m.params);
      study.methods[name] = m;
    }
  if (study.oracle && !study.methods.count("oracle")) {
    MethodDef o;
    o.name = "oracle";
    o.label = "Oracle (expert)";
    o.color = "#7f7f7f";
    o.oracle = true;
    study.methods["oracle"] = o;
  }
  for (auto& p : mc.problems()) c.problems().push_back(p);
  if (!c.problems().empty()) throw StudyError(c.problems());
  return study;
}

}  // namespace

}  // namespace equivbench
