#include "plan.h"

#include <cstdio>
#include <fstream>
#include <iterator>

#include "equivbench/random.h"
#include "plugin_loader.h"

namespace equivbench {

std::string Cell::label() const {
  const Stage stage = spec.stage;
  std::string out = std::string(stage_name(stage)) + " " + task;
  const std::string on = backend.empty() || backend == "bullet" ? "" : " on " + backend;
  if (stage == Stage::data) return out + "/" + kind + on;
  if (stage == Stage::pretrain) return out + "/" + spec.recipe + " seed " + std::to_string(seed) + on;
  out += "/" + method;
  if (stage == Stage::eval) out += "/" + setup;
  return out + " seed " + std::to_string(seed) + on;
}

size_t Plan::count(Stage s) const {
  size_t n = 0;
  for (const auto& c : cells) n += c.spec.stage == s;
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

namespace {

PluginRef plugin_ref(const PluginRegistry& reg, PluginKind kind, const std::string& name) {
  const LoadedPlugin* p = reg.find(kind, name);
  return {name, p ? p->descriptor->version : "?"};
}

class Builder {
 public:
  Builder(const Study& study, const PluginRegistry& reg) : study_(study), reg_(reg) {}

  // Adds a cell (once per key) and returns its key.
  std::string add(Cell cell) {
    const std::string key = cell.spec.key = cell.spec.content_key();
    if (!plan_.index.count(key)) {
      plan_.index[key] = plan_.cells.size();
      plan_.cells.push_back(std::move(cell));
    }
    return key;
  }

  // a data or eval cell's stage, task and world
  CellSpec world_spec(Stage stage, const std::string& task, const std::string& backend) const {
    CellSpec s;
    s.stage = stage;
    s.task = plugin_ref(reg_, PluginKind::task, task);
    if (auto it = study_.task_params.find(task); it != study_.task_params.end()) s.task_params = it->second;
    s.backend = plugin_ref(reg_, PluginKind::backend, backend);
    if (backend == study_.backend) s.backend_params = study_.backend_params;
    s.study_seed = study_.seed;
    return s;
  }

  std::string data_cell(const std::string& task, const std::string& kind, const std::string& backend) {
    Cell c;
    c.spec = world_spec(Stage::data, task, backend);
    c.task = task;
    c.kind = kind;
    c.backend = backend;
    c.seed = static_cast<int>(study_.seed);
    c.spec.kind = kind;
    c.spec.count = kind == "demos" ? study_.demos_for(task) : study_.pretrain_for(task);
    if (kind == "demos") {
      c.spec.demos_to_horizon = study_.demos_to_horizon;
      c.spec.demo_noise = study_.demo_noise;
      c.spec.demo_views = study_.demo_views;
      if (auto f = study_.demos_files.find(task); f != study_.demos_files.end()) {
        c.spec.demos_file = f->second;
        c.spec.demos_file_content = file_fingerprint(f->second);
      }
    }
    return add(std::move(c));
  }

  // the policy side of a pretrain, train or eval cell
  void set_policy(const std::string& plugin, const ParamMap& params, int seed, CellSpec* s) const {
    s->policy = plugin_ref(reg_, PluginKind::policy, plugin);
    s->params = params;
    s->seed = seed;
  }

  std::string pretrain_cell(const std::string& task, const MethodDef& m, int seed, const std::string& backend) {
    Cell c;
    c.spec.stage = Stage::pretrain;
    c.task = task;
    c.seed = seed;
    c.backend = backend;
    c.spec.inputs = {data_cell(task, "pretrain", pretrain_backend(backend))};
    c.spec.task.name = task;
    c.spec.recipe = m.recipe;
    set_policy(m.plugin, m.recipe_params_for(task), seed, &c.spec);
    return add(std::move(c));
  }

  std::string train_cell(const std::string& task, const MethodDef& m, int seed, const std::string& backend) {
    Cell c;
    c.spec.stage = Stage::train;
    c.task = task;
    c.method = m.name;
    c.seed = seed;
    c.backend = backend;
    c.spec.inputs = {data_cell(task, "demos", backend)};
    // methods that use the pre-training data as a count (or to augment) read it too
    c.spec.inputs.push_back(data_cell(task, "pretrain", pretrain_backend(backend)));
    if (!m.recipe.empty())
      c.spec.inputs.push_back(pretrain_cell(task, m, m.pretrain_seed >= 0 ? m.pretrain_seed : seed, backend));
    c.spec.task.name = task;
    c.spec.method = m.name;  // for its logs; not keyed (two names of one training share the cell)
    set_policy(m.plugin, m.params_for(task), seed, &c.spec);
    return add(std::move(c));
  }

  void eval_cell(const std::string& task, const MethodDef& m, const std::string& setup, int seed,
                 const std::string& backend) {
    Cell c;
    c.spec = world_spec(Stage::eval, task, backend);
    c.task = task;
    c.method = m.name;
    c.setup = setup;
    c.seed = seed;
    c.backend = backend;
    c.spec.setup = setup;
    c.spec.episodes = study_.episodes;
    c.spec.method = m.name;
    c.spec.oracle = m.oracle;
    if (auto it = m.eval_task_params.find(task); it != m.eval_task_params.end())
      for (const auto& [key, value] : it->second) c.spec.task_params[key] = value;
    if (!m.oracle) {
      c.spec.inputs = {train_cell(task, m, seed, backend)};
      set_policy(m.plugin, m.params_for(task), seed, &c.spec);
    }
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
  std::stable_sort(plan.cells.begin(), plan.cells.end(), [](const Cell& x, const Cell& y) {
    return static_cast<int>(x.spec.stage) < static_cast<int>(y.spec.stage);
  });
  plan.index.clear();
  for (size_t i = 0; i < plan.cells.size(); ++i) plan.index[plan.cells[i].spec.key] = i;
  return plan;
}

}  // namespace equivbench
