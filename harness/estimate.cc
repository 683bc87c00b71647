#include "estimate.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "machine_share.h"
#include "plugin_loader.h"
#include "progress_display.h"
#include "runner.h"
#include "store.h"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace equivbench {

namespace {

constexpr const char* kPretrainSteps = "pretrain.steps";
constexpr const char* kPolicySteps = "policy.steps";

// The miniature's two sizes. The large one is several times the small one so that the difference, the
// cost of the extra units, stands well above the noise of a process start. Pre-training measures its
// held-out accuracy ten times a run (every steps/10, at least every step): 10 and 20 steps both measure
// it ten times, so that its cost stays in the fixed part, as in a full run.
constexpr int kPretrainStepsProbe[2] = {10, 20};
constexpr int kPolicyStepsProbe[2] = {10, 30};
constexpr int kEpisodesProbe[2] = {2, 4};  // two at least: the loop's span needs two reports
// Data cells: a two-hundredth of the study's count (the paper's 20,000 box snapshots give 100), at least
// two (pre-training pairs two instances), and three times that.
int data_probe_count(int count, int size) {
  const int small = std::max(2, (count + 199) / 200);
  return size == 0 ? small : 3 * small;
}

// The declared specification of a policy parameter (of a recipe when `recipe` is set), or nullptr.
const ParamSpec* declared(const PluginRegistry& registry, const std::string& plugin, const std::string& recipe,
                          const std::string& key) {
  const LoadedPlugin* p = registry.find(PluginKind::policy, plugin);
  if (!p) return nullptr;
  const std::vector<ParamSpec>* specs = &p->descriptor->params;
  if (!recipe.empty()) {
    specs = nullptr;
    for (const auto& r : p->descriptor->recipes)
      if (r.name == recipe) specs = &r.params;
    if (!specs) return nullptr;
  }
  for (const auto& s : *specs)
    if (s.key == key) return &s;
  return nullptr;
}

// A declared integer count: the cell's value, else the plugin's default; 1 when the plugin declares none.
double declared_count(const PluginRegistry& registry, const CellSpec& spec, const std::string& recipe,
                      const std::string& key) {
  const ParamSpec* s = declared(registry, spec.policy.name, recipe, key);
  if (!s) return 1;
  auto it = spec.params.find(key);
  const std::string& text = it != spec.params.end() ? it->second : s->default_value;
  try {
    return std::max(1.0, std::stod(text));
  } catch (const std::exception&) {
    return 1;
  }
}

// What makes two cells cost the same per unit: everything but the seed, the setup and the unit count.
std::string cost_kind(const Cell& c) {
  json k = {{"stage", stage_name(c.spec.stage)}, {"task", c.task}, {"backend", c.backend}};
  switch (c.spec.stage) {
    case Stage::data:
      k["kind"] = c.kind;
      break;
    case Stage::pretrain: {
      ParamMap params = c.spec.params;
      params.erase(kPretrainSteps);
      k["policy"] = c.spec.policy.name;
      k["recipe"] = c.spec.recipe;
      k["params"] = params;
      break;
    }
    case Stage::train:
    case Stage::eval:
      k["method"] = c.method;
      break;
  }
  return k.dump();
}

// What a cell reads that grows its fixed cost: the demonstrations a training cell caches features of,
// the episodes or snapshots a pre-training cell loads. (A training cell also reads the pre-training
// data, as a count or to augment: 20,000 box snapshots must not be priced as 20,000 demonstrations.)
double data_units(const Cell& c, const Plan& plan) {
  const char* kind = c.spec.stage == Stage::train ? "demos" : c.spec.stage == Stage::pretrain ? "pretrain" : "";
  double n = 0;
  for (const auto& key : c.spec.inputs)
    if (auto it = plan.index.find(key); it != plan.index.end()) {
      const Cell& input = plan.cells[it->second];
      if (input.spec.stage == Stage::data && input.kind == kind) n += input.spec.count;
    }
  return n;
}

std::string kind_label(const Cell& c) {
  std::string out = std::string(stage_name(c.spec.stage)) + " " + c.task + "/";
  out += c.spec.stage == Stage::data ? c.kind : c.spec.stage == Stage::pretrain ? c.spec.recipe : c.method;
  return c.backend.empty() || c.backend == "bullet" ? out : out + " on " + c.backend;
}

// A miniature cell's measurement: which size it ran at, its units, its data and its compute time.
struct Sample {
  int data_size = 0, work_size = 0;
  double units = 0, data_units = 0, seconds = 0;
  // the cell's loop between its first and last progress report: the units it covered and their seconds
  // (-1 when it reported fewer than twice)
  double span_units = -1, span_s = -1;
};

// Cost per unit from two cells of one kind that ran different numbers of units: the difference of their
// loops' spans when both have one (no set-up in it, so no set-up noise), else of their whole times.
std::optional<double> per_unit(const Sample& a, const Sample& b) {
  if (a.span_s >= 0 && b.span_s >= 0 && a.span_units != b.span_units)
    return std::max(0.0, (b.span_s - a.span_s) / (b.span_units - a.span_units));
  if (a.units != b.units) return std::max(0.0, (b.seconds - a.seconds) / (b.units - a.units));
  return std::nullopt;
}

// fixed + per_unit x units + per_data_unit x data units, from the small cell and one change at a time:
// more units at the same data (the large steps or episodes, or a data cell's larger count), and more data
// at the same steps. A kind measured once has a fixed cost only.
CostFit fit(const std::vector<Sample>& samples) {
  CostFit f;
  const Sample *small = nullptr, *more_work = nullptr, *more_data = nullptr;
  for (const auto& s : samples) {
    if (s.data_size == 0 && s.work_size == 0) small = &s;
    if (s.data_size == 0 && s.work_size == 1) more_work = &s;
    if (s.data_size == 1 && s.work_size == 0) more_data = &s;
  }
  if (!small) {
    if (samples.empty()) return f;
    f.measured = true;
    for (const auto& s : samples) f.fixed_s += s.seconds / samples.size();
    return f;
  }
  f.measured = true;
  std::optional<double> u;
  if (more_work) u = per_unit(*small, *more_work);
  if (!u && more_data && more_data->data_units == small->data_units) u = per_unit(*small, *more_data);
  f.per_unit_s = u.value_or(0);
  if (more_data && more_data->data_units != small->data_units)
    f.per_data_unit_s =
        std::max(0.0, (more_data->seconds - small->seconds - f.per_unit_s * (more_data->units - small->units)) /
                          (more_data->data_units - small->data_units));
  f.fixed_s = std::max(0.0, small->seconds - f.per_unit_s * small->units - f.per_data_unit_s * small->data_units);
  return f;
}

// A finished miniature cell's measurement from its done.json; false when it did not finish.
bool read_sample(const RunPaths& paths, const Cell& cell, Sample* s) {
  std::ifstream in(cell_dir(paths, cell) / "done.json");
  if (!in) return false;
  const json done = json::parse(in, nullptr, false);
  if (!done.is_object() || done.value("compute_s", -1.0) < 0) return false;
  s->seconds = done["compute_s"];
  if (const auto it = done.find("progress_span"); it != done.end() && it->is_object()) {
    s->span_units = (it->value("last_fraction", 0.0) - it->value("first_fraction", 0.0)) * s->units;
    s->span_s = it->value("last_s", 0.0) - it->value("first_s", 0.0);
  }
  return true;
}

const char* unit_name(Stage s) {
  switch (s) {
    case Stage::data:
      return "item";  // an episode, or a snapshot
    case Stage::pretrain:
    case Stage::train:
      return "step";
    case Stage::eval:
      return "episode";
  }
  return "";
}

std::string seconds_text(double s) {
  if (s <= 0) return "0";
  if (s < 0.01) return fmt::format("{:.1f} ms", s * 1e3);
  if (s < 10) return fmt::format("{:.2f} s", s);
  return fmt::format("{:.0f} s", s);
}

std::string range_text(double lo, double hi) {
  const std::string a = seconds_text(lo), b = seconds_text(hi);
  return a == b ? a : a + " - " + b;
}

}  // namespace

double cell_units(const Cell& cell, const PluginRegistry& registry) {
  const CellSpec& s = cell.spec;
  switch (s.stage) {
    case Stage::data:
      return std::max(1, s.count);
    case Stage::pretrain:
      return declared_count(registry, s, s.recipe, kPretrainSteps);
    case Stage::train:
      return declared_count(registry, s, "", kPolicySteps);
    case Stage::eval:
      return std::max(1, s.episodes);
  }
  return 1;
}

Study miniature_study(const Study& study, const PluginRegistry& registry, int data_size, int work_size) {
  Study m = study;
  m.name = fmt::format("{}-d{}-w{}", study.name, data_size, work_size);
  if (!study.seeds.empty()) m.seeds = {study.seeds.front()};
  m.episodes = kEpisodesProbe[work_size];
  for (const auto& task : study.all_tasks()) {
    m.data_per_task[task]["demos"] = data_probe_count(study.demos_for(task), data_size);
    m.data_per_task[task]["pretrain"] = data_probe_count(study.pretrain_for(task), data_size);
  }
  for (auto& a : m.artefacts)
    if (a.setups.size() > 1) a.setups.resize(1);
  for (auto& [name, method] : m.methods) {
    if (method.oracle) continue;
    if (declared(registry, method.plugin, "", kPolicySteps))
      method.set_param_everywhere(kPolicySteps, std::to_string(kPolicyStepsProbe[work_size]));
    if (!method.recipe.empty() && declared(registry, method.plugin, method.recipe, kPretrainSteps))
      method.set_recipe_param_everywhere(kPretrainSteps, std::to_string(kPretrainStepsProbe[work_size]));
  }
  return m;
}

double StudyEstimate::core_s() const {
  double total = 0;
  for (const auto& s : stages) total += s.core_s;
  return total;
}

StudyEstimate estimate_study(const Study& study, const Plan& plan, const PluginRegistry& registry,
                             const RunPaths& paths, const EstimateOptions& options) {
  StudyEstimate e;
  e.probe_root = options.probe_root.empty() ? (fs::path(paths.run_dir) / "estimate").string() : options.probe_root;
  const int jobs = options.jobs > 0 ? options.jobs : machine_cores();
  const auto started = std::chrono::steady_clock::now();

  // Three miniatures: small; more steps and episodes on the same data (the cost per unit); more data at
  // the same steps (data cells' cost per item, and the part of the others' set-up that grows with data).
  struct Size {
    int data, work;
  };
  std::map<std::string, std::vector<Sample>> samples;  // by cost_kind
  std::set<std::string> seen;
  for (const Size z : {Size{0, 0}, Size{0, 1}, Size{1, 0}}) {
    const Study m = miniature_study(study, registry, z.data, z.work);
    const Plan p = make_plan(m, registry);
    const RunPaths rp = run_paths(m, e.probe_root);
    fs::create_directories(rp.run_dir);
    ResultsStore store(rp.store);
    RunOptions ro;
    ro.results_root = e.probe_root;
    ro.jobs = ro.threads = jobs;  // one thread per cell: the cost is in core-seconds
    ro.progress_tty = options.progress_tty;
    ro.command_line = "plan --estimate " + study.file;
    // more data changes what evaluation costs in nothing: that size stops after training
    std::vector<std::optional<Stage>> stages = {std::nullopt};
    if (z.data == 1) stages = {Stage::data, Stage::pretrain, Stage::train};
    for (const auto& only : stages) {
      ro.stage = only;
      const RunSummary s = run_plan(m, p, registry, store, ro);
      if (s.interrupted) throw std::runtime_error("the estimate was interrupted; its finished cells are kept");
      if (!s.out_of_space.empty()) throw std::runtime_error("no space left on device: " + s.out_of_space);
      e.probe_cells_failed += s.failed;
      e.probe_cells_ran += s.done - s.imported;
    }
    for (const auto& c : p.cells) {
      if ((z.data == 1 && c.spec.stage == Stage::eval) || !seen.insert(c.spec.key).second) continue;
      ++e.probe_cells;
      Sample sample{z.data, z.work, cell_units(c, registry), data_units(c, p)};
      if (read_sample(rp, c, &sample)) samples[cost_kind(c)].push_back(sample);
    }
  }
  e.probe_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

  // a pre-training cell is named by the first method that reads it: one recipe may serve several
  std::map<std::string, std::string> reader;
  for (const auto& c : plan.cells)
    if (c.spec.stage == Stage::train)
      for (const auto& key : c.spec.inputs)
        if (plan.index.count(key) && plan.at(key).spec.stage == Stage::pretrain) reader.emplace(key, c.method);
  std::map<std::string, size_t> kind_index;  // cost_kind -> e.kinds
  for (const auto& c : plan.cells) {
    const std::string k = cost_kind(c);
    if (kind_index.count(k)) continue;
    kind_index[k] = e.kinds.size();
    KindCost kc;
    kc.stage = c.spec.stage;
    kc.label = kind_label(c);
    if (auto it = reader.find(c.spec.key); it != reader.end()) kc.label += " (" + it->second + ")";
    if (auto it = samples.find(k); it != samples.end()) kc.fit = fit(it->second), kc.samples = it->second.size();
    e.kinds.push_back(kc);
  }

  std::unique_ptr<ResultsStore> store;
  if (fs::exists(paths.store)) store = std::make_unique<ResultsStore>(paths.store);
  for (Stage st : {Stage::data, Stage::pretrain, Stage::train, Stage::eval}) {
    StageCost sc;
    sc.stage = st;
    bool first = true;
    for (const auto& c : plan.cells) {
      if (c.spec.stage != st) continue;
      ++sc.cells;
      const std::string state =
          store ? cell_state(c, *store, paths) : (fs::exists(cell_dir(paths, c) / "done.json") ? "cached" : "pending");
      if (state == "done" || state == "cached") continue;
      ++sc.to_run;
      const double units = cell_units(c, registry), data = data_units(c, plan);
      sc.units_to_run += units;
      KindCost& kc = e.kinds[kind_index.at(cost_kind(c))];
      ++kc.to_run;
      kc.units_to_run += units;
      kc.data_units_to_run += data;
      if (!kc.fit.measured) {
        ++sc.unmeasured;
        continue;
      }
      const CostFit& f = kc.fit;
      kc.core_s += f.seconds(units, data);
      sc.core_s += f.seconds(units, data);
      sc.per_unit_min = first ? f.per_unit_s : std::min(sc.per_unit_min, f.per_unit_s);
      sc.per_unit_max = first ? f.per_unit_s : std::max(sc.per_unit_max, f.per_unit_s);
      const double fixed = f.seconds(0, data);
      sc.fixed_min = first ? fixed : std::min(sc.fixed_min, fixed);
      sc.fixed_max = first ? fixed : std::max(sc.fixed_max, fixed);
      first = false;
    }
    e.stages.push_back(sc);
  }
  return e;
}

std::string estimate_text(const Study& study, const StudyEstimate& e, int cores) {
  int cells = 0, to_run = 0, unmeasured = 0;
  for (const auto& s : e.stages) cells += s.cells, to_run += s.to_run, unmeasured += s.unmeasured;
  std::string out = fmt::format("estimate for study {}, profile {}, backend {}: {} cells, {} to run\n", study.name,
                                profile_name(study.profile), study.backend, cells, to_run);
  out += fmt::format(
      "priced from a miniature of the study in {}: {} cells ({} run now, the rest from its cache), {} of wall "
      "time, one thread per cell\n\n",
      e.probe_root, e.probe_cells, e.probe_cells_ran, format_duration(e.probe_wall_s));
  out += fmt::format("{:<9} {:>6} {:>7} {:>11}  {:<28} {:<18} {:>11}\n", "stage", "cells", "to run", "units",
                     "per unit", "fixed per cell", "core-hours");
  for (const auto& s : e.stages) {
    const bool priced = s.to_run > s.unmeasured;
    out += fmt::format("{:<9} {:>6} {:>7} {:>11}  {:<28} {:<18} {:>11.2f}{}\n", stage_name(s.stage), s.cells, s.to_run,
                       fmt::format("{:.0f}", s.units_to_run),
                       priced ? range_text(s.per_unit_min, s.per_unit_max) + " / " + unit_name(s.stage) : "-",
                       priced ? range_text(s.fixed_min, s.fixed_max) : "-", s.core_s / 3600,
                       s.unmeasured ? fmt::format("  ({} of them unpriced)", s.unmeasured) : "");
  }
  const double core_h = e.core_s() / 3600;
  out += fmt::format("{:<9} {:>6} {:>7} {:>11}  {:<28} {:<18} {:>11.2f}\n", "total", cells, to_run, "", "", "", core_h);
  std::vector<const KindCost*> costliest;
  for (const auto& k : e.kinds)
    if (k.core_s > 0) costliest.push_back(&k);
  std::sort(costliest.begin(), costliest.end(), [](auto* a, auto* b) { return a->core_s > b->core_s; });
  if (costliest.size() > 5) costliest.resize(5);
  if (!costliest.empty()) out += "\nthe costliest kinds of cell:\n";
  size_t width = 0;
  for (const KindCost* k : costliest) width = std::max(width, k->label.size());
  for (const KindCost* k : costliest)
    out += fmt::format("  {:<{}}  {:>4} cells x {:>6.0f} {}s: {} fixed + {} per {}, {:.2f} core-hours\n", k->label,
                       width, k->to_run, k->units_to_run / std::max(1, k->to_run), unit_name(k->stage),
                       seconds_text(k->fit.seconds(0, k->data_units_to_run / std::max(1, k->to_run))),
                       seconds_text(k->fit.per_unit_s), unit_name(k->stage), k->core_s / 3600);
  out += fmt::format("\nOn {} cores, one cell per core: about {} of wall time, if the cores stay busy.\n", cores,
                     format_duration(e.core_s() / std::max(1, cores)));
  if (unmeasured)
    out += fmt::format(
        "{} cells to run are not in the total: the miniature did not finish a cell of their kind ({} of its cells "
        "failed; see the logs under {}).\n",
        unmeasured, e.probe_cells_failed, e.probe_root);
  return out;
}

}  // namespace equivbench

namespace equivbench {

json estimate_json(const Study& study, const StudyEstimate& e, int cores) {
  json stages = json::array(), kinds = json::array();
  for (const auto& s : e.stages)
    stages.push_back({{"stage", stage_name(s.stage)},
                      {"cells", s.cells},
                      {"to_run", s.to_run},
                      {"unpriced", s.unmeasured},
                      {"units_to_run", s.units_to_run},
                      {"unit", unit_name(s.stage)},
                      {"core_hours", s.core_s / 3600}});
  for (const auto& k : e.kinds)
    kinds.push_back({{"stage", stage_name(k.stage)},
                     {"kind", k.label},
                     {"measured", k.fit.measured},
                     {"samples", k.samples},
                     {"fixed_s", k.fit.fixed_s},
                     {"per_unit_s", k.fit.per_unit_s},
                     {"per_data_unit_s", k.fit.per_data_unit_s},
                     {"data_units_to_run", k.data_units_to_run},
                     {"to_run", k.to_run},
                     {"units_to_run", k.units_to_run},
                     {"core_s", k.core_s}});
  return {{"study", study.name},
          {"profile", profile_name(study.profile)},
          {"backend", study.backend},
          {"core_hours", e.core_s() / 3600},
          {"cores", cores},
          {"wall_hours", e.core_s() / 3600 / std::max(1, cores)},
          {"miniature",
           {{"root", e.probe_root},
            {"cells", e.probe_cells},
            {"ran", e.probe_cells_ran},
            {"failed", e.probe_cells_failed},
            {"wall_s", e.probe_wall_s}}},
          {"stages", stages},
          {"kinds", kinds}};
}

}  // namespace equivbench
