// The methods section of a study: catalogue methods from the methods file, the study's variants of them,
// method_overrides, and the oracle row (docs/study-files.md: `variants`, `method_overrides`).
#include <algorithm>
#include <filesystem>

#include "study_reader.h"
#include "yaml_file.h"

namespace fs = std::filesystem;

namespace equivbench::study_file {

namespace {

const std::set<std::string> kMethodKeys = {
    "label", "plugin", "color", "recipe", "recipe_params", "params", "task_params", "task_recipe_params", "doc"};
// A study's own method variants: a catalogue method with some of its parameters changed.
const std::set<std::string> kVariantKeys = {"base",
                                            "label",
                                            "color",
                                            "doc",
                                            "params",
                                            "recipe_params",
                                            "task_params",
                                            "task_recipe_params",
                                            "eval_tasks_config",
                                            "pretrain_seed"};

// `task_params` / `task_recipe_params`: task -> parameters, merged over the method's own in that task's
// cells. A catalogue serves many studies, so a task need not be one this study runs, but it must be a
// task plugin; each parameter is checked as the method's own are.
void check_per_task_params(Checker& c, const YAML::Node& node, const std::string& key, const std::string& owner,
                           Profile profile, const PluginRegistry* registry, const std::vector<ParamSpec>* specs,
                           std::map<std::string, ParamMap>* out) {
  if (!node || !c.expect_map(node, key, {})) return;
  for (const auto& kv : node) {
    const std::string task = kv.first.as<std::string>();
    if (registry && !find_plugin(registry, PluginKind::task, task)) {
      c.fail(kv.first, task, key + " names no task plugin (" + available(registry, PluginKind::task) + ")");
      continue;
    }
    check_params(c, kv.second, owner, profile, specs, &(*out)[task]);
  }
}

MethodDef oracle_method() {
  MethodDef o;
  o.name = "oracle";
  o.label = "Oracle (expert)";
  o.color = "#7f7f7f";
  o.oracle = true;
  return o;
}

}  // namespace

void read_methods(Checker& c, const YAML::Node& root, const PluginRegistry* registry, Study* study_out) {
  Study& study = *study_out;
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
        study.methods[name] = oracle_method();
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
      const std::vector<ParamSpec>* policy_specs = p ? &p->params : nullptr;
      const std::string policy_owner = "plugin " + m.plugin, recipe_owner = "recipe " + m.recipe;
      check_params(mc, node["params"], policy_owner, study.profile, policy_specs, &m.params);
      check_params(mc, node["recipe_params"], recipe_owner, study.profile, recipe_specs, &m.recipe_params);
      check_per_task_params(mc, node["task_params"], "task_params", policy_owner, study.profile, registry, policy_specs,
                            &m.task_params);
      check_per_task_params(mc, node["task_recipe_params"], "task_recipe_params", recipe_owner, study.profile, registry,
                            recipe_specs, &m.task_recipe_params);
      if (variant) {
        if (variant["label"]) c.scalar(variant["label"], "label", &m.label);
        if (variant["color"]) c.scalar(variant["color"], "color", &m.color);
        ParamMap own, own_recipe;
        check_params(c, variant["params"], policy_owner, study.profile, policy_specs, &own);
        check_params(c, variant["recipe_params"], recipe_owner, study.profile, recipe_specs, &own_recipe);
        // the variant's own values are meant for every task
        for (const auto& [key, value] : own) m.set_param_everywhere(key, value);
        for (const auto& [key, value] : own_recipe) m.set_recipe_param_everywhere(key, value);
        check_per_task_params(c, variant["task_params"], "task_params", policy_owner, study.profile, registry,
                              policy_specs, &m.task_params);
        check_per_task_params(c, variant["task_recipe_params"], "task_recipe_params", recipe_owner, study.profile,
                              registry, recipe_specs, &m.task_recipe_params);
        // task parameters of the variant's evaluation cells alone (its other cells stay the base's)
        check_task_params(c, variant["eval_tasks_config"], "eval_tasks_config", study, registry, &m.eval_task_params);
        int seed = 0;
        if (const YAML::Node ps = variant["pretrain_seed"];
            ps && c.as(ps, "pretrain_seed", &seed, "a seed (an integer >= 0)")) {
          if (m.recipe.empty())
            c.fail(ps, "pretrain_seed", "method '" + base + "' has no pre-training recipe to take a seed of");
          else if (seed < 0)
            c.fail(ps, "pretrain_seed", "expected a seed (an integer >= 0), got '" + ps.as<std::string>() + "'");
          else
            m.pretrain_seed = seed;
        }
      }
      if (overrides && overrides[name]) {
        ParamMap own;
        check_params(c, overrides[name], policy_owner, study.profile, policy_specs, &own);
        for (const auto& [key, value] : own) m.set_param_everywhere(key, value);
      }
      study.methods[name] = m;
    }
  if (study.oracle && !study.methods.count("oracle")) study.methods["oracle"] = oracle_method();
  for (auto& p : mc.problems()) c.problems().push_back(p);
}

}  // namespace equivbench::study_file
