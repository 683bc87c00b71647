// What the readers of study and methods files share (harness/study.cc, harness/study_methods.cc): a
// problem collector that knows file and line, and the checks of parameter values against plugins.
// Internal to the harness; the public interface is study.h.
#pragma once

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>
#include <vector>

#include "equivbench/plugin.h"
#include "plugin_loader.h"
#include "study.h"

namespace equivbench::study_file {

std::string join(const std::vector<std::string>& items, const char* sep = "\n  ");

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
bool resolve_param(Checker& c, const YAML::Node& node, const std::string& key, Profile profile, std::string* out);

// Checks parameter values against a plugin's declarations (specs == nullptr: no registry, accept all).
void check_params(Checker& c, const YAML::Node& node, const std::string& owner, Profile profile,
                  const std::vector<ParamSpec>* specs, ParamMap* out);

// A mapping task -> task parameters (`tasks_config`, a variant's `eval_tasks_config`): each task one the
// study's artefacts run, each parameter checked against that task plugin's declarations.
void check_task_params(Checker& c, const YAML::Node& node, const std::string& key, const Study& study,
                       const PluginRegistry* registry, std::map<std::string, ParamMap>* out);

// A positive integer count.
bool parse_count(const std::string& text, int* out);

const PluginDescriptor* find_plugin(const PluginRegistry* reg, PluginKind kind, const std::string& name);
// "available: a, b" or why there are none, for messages
std::string available(const PluginRegistry* reg, PluginKind kind);

// The top-level keys of a study file (an included file is one, too).
extern const std::set<std::string> kStudyKeys;

// study->artefacts from the study file and its includes, each with its backend (the command line's
// --backend wins, then the artefact's, then the study's).
void read_artefacts(Checker& c, const YAML::Node& root, const PluginRegistry* registry,
                    const std::string& backend_override, Study& study);

// The methods a study runs (catalogue methods, the study's variants, method_overrides, the oracle) into
// study->methods; problems of the methods file are reported against that file.
void read_methods(Checker& c, const YAML::Node& root, const PluginRegistry* registry, Study* study);

}  // namespace equivbench::study_file
