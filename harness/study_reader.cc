#include "study_reader.h"

#include <algorithm>

#include "equivbench/params.h"

namespace equivbench::study_file {

const std::set<std::string> kStudyKeys = {
    "study",    "title",  "include",      "profile", "backend",      "seed",           "seeds",
    "episodes", "oracle", "methods_file", "data",    "tasks_config", "backend_config", "method_overrides",
    "variants", "limits", "artefacts",    "tasks",   "methods",      "setups",         "report"};

std::string join(const std::vector<std::string>& items, const char* sep) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) out += (i ? sep : "") + items[i];
  return out;
}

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

void check_task_params(Checker& c, const YAML::Node& node, const std::string& key, const Study& study,
                       const PluginRegistry* registry, std::map<std::string, ParamMap>* out) {
  if (!node || !c.expect_map(node, key, {})) return;
  const std::vector<std::string> tasks = study.all_tasks();
  for (const auto& kv : node) {
    const std::string task = kv.first.as<std::string>();
    if (std::find(tasks.begin(), tasks.end(), task) == tasks.end()) {
      c.fail(kv.first, task, key + " names a task the study does not run");
      continue;
    }
    const PluginDescriptor* t = find_plugin(registry, PluginKind::task, task);
    check_params(c, kv.second, "task " + task, study.profile, t ? &t->params : nullptr, &(*out)[task]);
  }
}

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

}  // namespace equivbench::study_file
