#include "cell_spec.h"

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "equivbench/random.h"

namespace equivbench {

using nlohmann::json;

const char* stage_name(Stage s) {
  switch (s) {
    case Stage::data:
      return "data";
    case Stage::pretrain:
      return "pretrain";
    case Stage::train:
      return "train";
    case Stage::eval:
      return "eval";
  }
  return "?";
}

bool parse_stage(const std::string& text, Stage* s) {
  for (Stage st : {Stage::data, Stage::pretrain, Stage::train, Stage::eval})
    if (text == stage_name(st)) {
      *s = st;
      return true;
    }
  return false;
}

std::string content_key(const json& canonical) {
  // nlohmann::json keeps object keys sorted, so dump() is canonical
  const std::string text = canonical.dump();
  char buf[33];
  std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(fnv1a64(text)),
                static_cast<unsigned long long>(splitmix64(fnv1a64(text + "#equivbench"))));
  return buf;
}

namespace {

json plugin_json(const PluginRef& p) { return {{"name", p.name}, {"version", p.version}}; }

PluginRef plugin_of(const json& j) {
  if (j.is_string()) return {j.get<std::string>(), ""};
  if (j.is_object()) return {j.value("name", ""), j.value("version", "")};
  return {};
}

ParamMap params_of(const json& j, const char* field) {
  ParamMap out;
  if (j.is_null()) return out;
  if (!j.is_object()) throw std::runtime_error(std::string("cell spec: '") + field + "' is not a mapping");
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (!it.value().is_string())
      throw std::runtime_error(std::string("cell spec: ") + field + "." + it.key() + " is not a string");
    out[it.key()] = it.value().get<std::string>();
  }
  return out;
}

}  // namespace

json CellSpec::keyed_document() const {
  json d;
  d["stage"] = stage_name(stage);
  d["inputs"] = inputs;
  auto world = [&] {  // data and eval: the task with its version and parameters, the backend, the scenes
    d["task"] = plugin_json(task);
    d["task_params"] = task_params;
    d["backend"] = plugin_json(backend);
    d["backend_params"] = backend_params;
    d["study_seed"] = study_seed;
  };
  auto learner = [&] {  // pretrain, train and (not oracle) eval: the policy, its parameters and seed
    d["policy"] = plugin_json(policy);
    d["params"] = params;
    d["seed"] = seed;
  };
  switch (stage) {
    case Stage::data:
      world();
      d["kind"] = kind;
      if (!demos_file.empty()) {  // imported demonstrations: keyed by the file's content, not how to make them
        d["demos_file"] = demos_file;
        d["demos_file_content"] = demos_file_content;
        break;
      }
      d["count"] = count;
      // only when set, so that the keys of sketch-length demonstrations stay what they were
      if (kind == "demos" && demos_to_horizon) d["demo_length"] = "horizon";
      if (kind == "demos" && demo_noise != kDemoExecutionNoise) d["demo_noise"] = demo_noise;
      if (kind == "demos" && demo_views != 1) d["demo_views"] = demo_views;
      break;
    case Stage::pretrain:
    case Stage::train:
      learner();
      d["task"] = task.name;
      if (stage == Stage::pretrain) d["recipe"] = recipe;
      break;
    case Stage::eval:
      world();
      d["setup"] = setup;
      d["episodes"] = episodes;
      // what an evaluation cell records per episode; 2: also Task::metrics (ABI 5), which older entries
      // lack, so they are computed again rather than imported without them
      d["episode_record"] = kEpisodeRecordVersion;
      if (oracle)
        d["oracle"] = true;
      else
        learner();
      d["method"] = method;  // the method name labels rows; equal work under two names stays two cells
      break;
  }
  return d;
}

std::string CellSpec::content_key() const { return equivbench::content_key(keyed_document()); }

json to_document(const CellSpec& spec) {
  json d = spec.keyed_document();
  d["key"] = spec.key;
  return d;
}

CellSpec spec_from_document(const json& d) {
  if (!d.is_object()) throw std::runtime_error("cell spec: not a JSON object");
  CellSpec s;
  if (!parse_stage(d.value("stage", ""), &s.stage))
    throw std::runtime_error("cell spec: unknown stage '" + d.value("stage", "") + "'");
  s.key = d.value("key", "");
  s.inputs = d.value("inputs", std::vector<std::string>{});
  s.task = plugin_of(d.value("task", json()));
  s.task_params = params_of(d.value("task_params", json()), "task_params");
  s.backend = plugin_of(d.value("backend", json()));
  s.backend_params = params_of(d.value("backend_params", json()), "backend_params");
  s.study_seed = d.value("study_seed", uint64_t{0});
  s.kind = d.value("kind", "");
  s.count = d.value("count", 0);
  s.demos_to_horizon = d.value("demo_length", "sketch") == "horizon";
  s.demo_noise = d.value("demo_noise", kDemoExecutionNoise);
  s.demo_views = d.value("demo_views", 1);
  s.demos_file = d.value("demos_file", "");
  s.demos_file_content = d.value("demos_file_content", "");
  s.policy = plugin_of(d.value("policy", json()));
  s.recipe = d.value("recipe", "");
  s.params = params_of(d.value("params", json()), "params");
  s.seed = d.value("seed", 0);
  s.setup = d.value("setup", "");
  s.episodes = d.value("episodes", 0);
  s.oracle = d.value("oracle", false);
  s.method = d.value("method", "");
  return s;
}

std::string CellRun::input_output(Stage stage, const std::string& kind, const std::string& name) const {
  for (const auto& in : input_cells) {
    if (in.stage != stage || (!kind.empty() && in.kind != kind)) continue;
    if (!in.outputs.contains(name) || !in.outputs[name].is_string())
      throw std::runtime_error("input cell " + in.key + " has no output '" + name + "'");
    return (std::filesystem::path(in.dir) / in.outputs[name].get<std::string>()).string();
  }
  return "";
}

json to_document(const CellRun& run) {
  json d = to_document(run.spec);
  d["method"] = run.spec.method;
  d["work_dir"] = run.work_dir;
  d["final_dir"] = run.final_dir;
  json inputs = json::array();
  for (const auto& in : run.input_cells)
    inputs.push_back({{"key", in.key},
                      {"stage", stage_name(in.stage)},
                      {"kind", in.kind},
                      {"dir", in.dir},
                      {"outputs", in.outputs}});
  d["input_cells"] = inputs;
  d["plugin_files"] = run.plugin_files;
  d["threads"] = run.threads;
  if (run.spec.stage == Stage::eval) d["videos"] = run.videos;
  return d;
}

CellRun run_from_document(const json& d) {
  CellRun r;
  r.spec = spec_from_document(d);
  r.work_dir = d.value("work_dir", "");
  r.final_dir = d.value("final_dir", "");
  if (r.work_dir.empty() || r.final_dir.empty()) throw std::runtime_error("cell spec: no work_dir or final_dir");
  for (const auto& in : d.value("input_cells", json::array())) {
    InputCell c;
    c.key = in.value("key", "");
    if (!parse_stage(in.value("stage", ""), &c.stage))
      throw std::runtime_error("cell spec: input " + c.key + " has an unknown stage");
    c.kind = in.value("kind", "");
    c.dir = in.value("dir", "");
    c.outputs = in.value("outputs", json::object());
    r.input_cells.push_back(std::move(c));
  }
  r.plugin_files = d.value("plugin_files", std::map<std::string, std::string>{});
  r.threads = d.value("threads", 1);
  r.videos = d.value("videos", false);
  return r;
}

}  // namespace equivbench
