// The artefacts of a study (tasks x methods x setups, with the paper's numbers), read from the study
// file and the files it includes (docs/study-files.md: the `artefacts` keys and "Claims").
#include <algorithm>
#include <filesystem>

#include "study_reader.h"
#include "yaml_file.h"

namespace fs = std::filesystem;

namespace equivbench::study_file {

namespace {

const std::set<std::string> kArtefactKeys = {"name",    "title",  "backend", "tasks",
                                             "methods", "setups", "paper",   "claims"};
const std::set<std::string> kClaimKeys = {"id", "statement", "tests", "notes"};
const std::set<std::string> kClaimTestKeys = {"mean",   "change", "paired", "minus", "setup",
                                              "setups", "from",   "above",  "below", "what"};
const std::set<std::string> kClaimNoteKeys = {"largest_drop", "from", "tasks"};

bool listed(const std::vector<std::string>& list, const std::string& name) {
  return std::find(list.begin(), list.end(), name) != list.end();
}

// A name a claim uses must be one of the artefact's: a claim is about what the artefact shows.
bool check_member(Checker& c, const YAML::Node& node, const std::string& key, const std::string& name,
                  const std::vector<std::string>& list, const char* what) {
  if (listed(list, name)) return true;
  c.fail(node, key, "'" + name + "' is not one of the artefact's " + what + " (" + join(list, ", ") + ")");
  return false;
}

ClaimTestSpec parse_claim_test(Checker& c, const YAML::Node& node, const Artefact& a) {
  ClaimTestSpec t;
  int kinds = 0;
  for (auto [key, kind] :
       {std::pair{"mean", ClaimTestSpec::Kind::mean}, std::pair{"change", ClaimTestSpec::Kind::change},
        std::pair{"paired", ClaimTestSpec::Kind::paired}})
    if (node[key] && c.scalar(node[key], key, &t.method)) {
      t.kind = kind;
      ++kinds;
      check_member(c, node[key], key, t.method, a.methods, "methods");
    }
  if (kinds != 1) c.fail(node, "tests", "a test names exactly one of mean, change or paired (the method tested)");
  if (t.kind == ClaimTestSpec::Kind::paired) {
    if (!node["minus"] || !c.scalar(node["minus"], "minus", &t.other))
      c.fail(node, "minus", "a paired test names the method it subtracts ('minus')");
    else
      check_member(c, node["minus"], "minus", t.other, a.methods, "methods");
  } else if (node["minus"]) {
    c.fail(node["minus"], "minus", "only a paired test subtracts another method");
  }
  if (node["setup"] && node["setups"]) c.fail(node, "setups", "give setup or setups, not both");
  std::string one;
  if (node["setup"] && c.scalar(node["setup"], "setup", &one)) t.setups = {one};
  if (node["setups"]) c.string_list(node["setups"], "setups", &t.setups);
  if (t.setups.empty()) c.fail(node, "setup", "a test names the setup (or setups) it pools");
  for (const auto& s : t.setups)
    check_member(c, node["setup"] ? node["setup"] : node["setups"], "setup", s, a.setups, "setups");
  if (t.kind == ClaimTestSpec::Kind::change) {
    if (t.setups.size() > 1) c.fail(node, "setups", "a change test compares one setup with its 'from'");
    if (node["from"] && c.scalar(node["from"], "from", &t.from))
      check_member(c, node["from"], "from", t.from, a.setups, "setups");
  } else if (node["from"]) {
    c.fail(node["from"], "from", "only a change test has a reference setup");
  }
  if (node["above"].IsDefined() == node["below"].IsDefined())
    c.fail(node, "above", "a test states exactly one threshold, above: X or below: X");
  else if (node["above"])
    c.as(node["above"], "above", &t.threshold, "a number");
  else {
    t.above = false;
    c.as(node["below"], "below", &t.threshold, "a number");
  }
  if (node["what"]) c.scalar(node["what"], "what", &t.what);
  return t;
}

// claims: [{id, statement, tests: [...], notes: [...]}]
void parse_claims(Checker& c, const YAML::Node& list, Artefact* a) {
  if (!list.IsSequence()) {
    c.fail(list, "claims", "expected a list of claims");
    return;
  }
  for (const auto& node : list) {
    if (!c.expect_map(node, "claims", kClaimKeys)) continue;
    ClaimSpec claim;
    if (!node["id"] || !node["statement"]) c.fail(node, "claims", "every claim needs an id and a statement");
    if (node["id"]) c.scalar(node["id"], "id", &claim.id);
    if (node["statement"]) c.scalar(node["statement"], "statement", &claim.statement);
    if (!node["tests"] || !node["tests"].IsSequence() || node["tests"].size() == 0)
      c.fail(node, "tests", "a claim needs a non-empty list of tests");
    else
      for (const auto& t : node["tests"])
        if (c.expect_map(t, "tests", kClaimTestKeys)) claim.tests.push_back(parse_claim_test(c, t, *a));
    if (const auto notes = node["notes"]; notes && !notes.IsSequence()) {
      c.fail(notes, "notes", "expected a list");
    } else if (notes) {
      for (const auto& n : notes) {
        if (!n.IsMap() || !c.expect_map(n, "notes", kClaimNoteKeys)) continue;
        ClaimNoteSpec note;
        if (!n["largest_drop"] || !n["from"] || !n["tasks"]) {
          c.fail(n, "notes", "a note names largest_drop (a method), from (the method it falls below) and tasks");
          continue;
        }
        if (c.scalar(n["largest_drop"], "largest_drop", &note.method))
          check_member(c, n["largest_drop"], "largest_drop", note.method, a->methods, "methods");
        if (c.scalar(n["from"], "from", &note.from))
          check_member(c, n["from"], "from", note.from, a->methods, "methods");
        if (c.string_list(n["tasks"], "tasks", &note.tasks))
          for (const auto& t : note.tasks) check_member(c, n["tasks"], "tasks", t, a->tasks, "tasks");
        claim.notes.push_back(note);
      }
    }
    a->claims.push_back(claim);
  }
}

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
      if (node["claims"]) parse_claims(c, node["claims"], &a);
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
