#include "plan.h"

#include <cstdio>
#include <fstream>
#include <iterator>

#include "equivbench/random.h"
#include "plugin_loader.h"

namespace equivbench {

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

std::string Cell::label() const {
  std::string out = std::string(stage_name(stage)) + " " + task;
  const std::string on = backend.empty() || backend == "bullet" ? "" : " on " + backend;
  if (stage == Stage::data) return out + "/" + kind + on;
  if (stage == Stage::pretrain) return out + "/" + spec.value("recipe", "") + " seed " + std::to_string(seed) + on;
  out += "/" + method;
  if (stage == Stage::eval) out += "/" + setup;
  return out + " seed " + std::to_string(seed) + on;
}

size_t Plan::count(Stage s) const {
  size_t n = 0;
  for (const auto& c : cells) n += c.stage == s;
  return n;
}

// Size and FNV-1a hash of a file's bytes: an imported file's cells change when its content does.
static std::string file_fingerprint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  char buf[64];
  std::snprintf(buf, sizeof buf, "%zu:%016llx", bytes.size(), static_cast<unsigned long long>(fnv1a64(bytes)));
  return buf;
}

std::string content_key(const nlohmann::json& canonical) {
  // nlohmann::json keeps object keys sorted, so dump() is canonical
  const std::string text = canonical.dump();
  char buf[33];
  std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(fnv1a64(text)),
                static_cast<unsigned long long>(splitmix64(fnv1a64(text + "#equivbench"))));
  return buf;
}

namespace {

nlohmann::json plugin_id(const PluginRegistry& reg, PluginKind kind, const std::string& name) {
  const LoadedPlugin* p = reg.find(kind, name);
  return {{"name", name}, {"version", p ? p->descriptor->version : "?"}};
}

class Builder {
 public:
  Builder(const Study& study, const PluginRegistry& reg) : study_(study), reg_(reg) {}

  // Adds a cell (once per key) and returns its key.
  std::string add(Cell cell) {
    nlohmann::json keyed = cell.spec;
    keyed["stage"] = stage_name(cell.stage);
    keyed["inputs"] = cell.inputs;
    cell.key = content_key(keyed);
    cell.spec["key"] = cell.key;
    cell.spec["stage"] = stage_name(cell.stage);
    const std::string key = cell.key;
    if (!plan_.index.count(key)) {
      plan_.index[key] = plan_.cells.size();
      plan_.cells.push_back(std::move(cell));
    }
    return key;
  }

  nlohmann::json task_spec(const std::string& task) const {
    auto it = study_.task_params.find(task);
    return {{"task", plugin_id(reg_, PluginKind::task, task)},
            {"task_params", it == study_.task_params.end() ? ParamMap{} : it->second}};
  }

  std::string data_cell(const std::string& task, const std::string& kind, const std::string& backend) {
    Cell c;
    c.stage = Stage::data;
    c.task = task;
    c.kind = kind;
    c.backend = backend;
    c.seed = static_cast<int>(study_.seed);
    c.spec = task_spec(task);
    c.spec["backend"] = plugin_id(reg_, PluginKind::backend, backend);
    c.spec["backend_params"] = backend == study_.backend ? study_.backend_params : ParamMap{};
    c.spec["kind"] = kind;
    c.spec["study_seed"] = study_.seed;
    c.spec["count"] = kind == "demos" ? study_.demos_for(task) : study_.pretrain_for(task);
    // only when set, so that the keys of sketch-length demonstrations stay what they were
    if (kind == "demos" && study_.demos_to_horizon) c.spec["demo_length"] = "horizon";
    if (kind == "demos" && study_.demo_noise != kDemoExecutionNoise) c.spec["demo_noise"] = study_.demo_noise;
    if (auto f = study_.demos_files.find(task); kind == "demos" && f != study_.demos_files.end()) {
      // imported demonstrations: keyed by the file's content, not by how to generate them
      c.spec["demos_file"] = f->second;
      c.spec["demos_file_content"] = file_fingerprint(f->second);
      c.spec.erase("count");
      c.spec.erase("demo_noise");
      c.spec.erase("demo_length");
    }
    return add(std::move(c));
  }

  std::string pretrain_cell(const std::string& task, const MethodDef& m, int seed, const std::string& backend) {
    Cell c;
    c.stage = Stage::pretrain;
    c.task = task;
    c.seed = seed;
    c.backend = backend;
    c.inputs = {data_cell(task, "pretrain", pretrain_backend(backend))};
    c.spec = {{"policy", plugin_id(reg_, PluginKind::policy, m.plugin)},
              {"recipe", m.recipe},
              {"params", m.recipe_params},
              {"seed", seed},
              {"task", task}};
    return add(std::move(c));
  }

  std::string train_cell(const std::string& task, const MethodDef& m, int seed, const std::string& backend) {
    Cell c;
    c.stage = Stage::train;
    c.task = task;
    c.method = m.name;
    c.seed = seed;
    c.backend = backend;
    c.inputs = {data_cell(task, "demos", backend)};
    // methods that use the pre-training data as a count (or to augment) read it too
    c.inputs.push_back(data_cell(task, "pretrain", pretrain_backend(backend)));
    if (!m.recipe.empty()) c.inputs.push_back(pretrain_cell(task, m, seed, backend));
    c.spec = {{"policy", plugin_id(reg_, PluginKind::policy, m.plugin)},
              {"params", m.params},
              {"seed", seed},
              {"task", task}};
    return add(std::move(c));
  }

  void eval_cell(const std::string& task, const MethodDef& m, const std::string& setup, int seed,
                 const std::string& backend) {
    Cell c;
    c.stage = Stage::eval;
    c.task = task;
    c.method = m.name;
    c.setup = setup;
    c.seed = seed;
    c.backend = backend;
    c.spec = task_spec(task);
    c.spec["backend"] = plugin_id(reg_, PluginKind::backend, backend);
    c.spec["backend_params"] = backend == study_.backend ? study_.backend_params : ParamMap{};
    c.spec["setup"] = setup;
    c.spec["episodes"] = study_.episodes;
    c.spec["study_seed"] = study_.seed;
    if (m.oracle) {
      c.spec["oracle"] = true;
    } else {
      c.inputs = {train_cell(task, m, seed, backend)};
      c.spec["policy"] = plugin_id(reg_, PluginKind::policy, m.plugin);
      c.spec["params"] = m.params;
      c.spec["seed"] = seed;
    }
    c.spec["method"] = m.name;  // the method name labels rows; equal work under two names stays two cells
    add(std::move(c));
  }

  Plan finish() { return std::move(plan_); }

  // pre-training data of a study on a robot comes from the simulator the study names
  std::string pretrain_backend(const std::string& backend) const {
    return study_.pretrain_backend.empty() ? backend : study_.pretrain_backend;
  }

 private:
  const Study& study_;
  const PluginRegistry& reg_;
  Plan plan_;
};

}  // namespace

Plan make_plan(const Study& study, const PluginRegistry& registry) {
  Builder b(study, registry);
  std::vector<std::string> methods;
  for (const auto& a : study.artefacts) {
    std::vector<std::string> row = a.methods;
    if (study.oracle && std::find(row.begin(), row.end(), "oracle") == row.end()) row.push_back("oracle");
    for (const auto& task : a.tasks)
      for (const auto& name : row) {
        const MethodDef& m = study.methods.at(name);
        const std::vector<int> seeds = m.oracle ? std::vector<int>{0} : study.seeds;
        for (const auto& setup : a.setups)
          for (int seed : seeds) b.eval_cell(task, m, setup, seed, a.backend);
      }
  }
  Plan plan = b.finish();
  // order by stage (inputs are created before readers within a builder call; stage order keeps the
  // scheduler's view simple and the plan listing readable)
  std::stable_sort(plan.cells.begin(), plan.cells.end(),
                   [](const Cell& x, const Cell& y) { return static_cast<int>(x.stage) < static_cast<int>(y.stage); });
  plan.index.clear();
  for (size_t i = 0; i < plan.cells.size(); ++i) plan.index[plan.cells[i].key] = i;
  return plan;
}

}  // namespace equivbench
