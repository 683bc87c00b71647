// The artefacts of a study (tasks x methods x setups, with the paper's numbers), read from the study
// file and the files it includes (docs/study-files.md, "Artefacts").
#include <algorithm>
#include <filesystem>

#include "study_reader.h"
#include "yaml_file.h"

namespace fs = std::filesystem;

namespace equivbench::study_file {

namespace {

const std::set<std::string> kArtefactKeys = {"name", "title", "backend", "tasks", "methods", "setups", "paper"};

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

// artefacts with their includes, and the backend of each
void read_artefacts(Checker& c, const YAML::Node& root, const PluginRegistry* registry,
                    const std::string& backend_override, Study& study) {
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
}

}  // namespace equivbench::study_file
