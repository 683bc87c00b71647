// What one cell computes, typed: written by the plan, keyed by its content, stored with the cell's row,
// and handed to the cell's child process with what the runner adds for one execution
// (docs/architecture.md, sections 3 and 5).
#pragma once

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "episode.h"
#include "equivbench/plugin.h"

namespace equivbench {

enum class Stage { data, pretrain, train, eval };
const char* stage_name(Stage s);
bool parse_stage(const std::string& text, Stage* s);

// The version of what an evaluation cell records per episode, part of its key: raised when a record
// gains a field that cached entries lack (2: the task's metrics beside the reward).
inline constexpr int kEpisodeRecordVersion = 2;

// A plugin by name and version: the version is part of every key that names the plugin.
struct PluginRef {
  std::string name, version;
  bool empty() const { return name.empty(); }
};

struct CellSpec {
  Stage stage = Stage::data;
  std::string key;                  // content_key() of the keyed document, set by the plan
  std::vector<std::string> inputs;  // keys of the cells this one reads

  // every stage: the task. Data and eval cells also key its version and the study's task parameters;
  // pretrain and train cells key its name only (their inputs carry the rest).
  PluginRef task;
  ParamMap task_params;

  // data and eval cells: the world they run in
  PluginRef backend;
  ParamMap backend_params;
  uint64_t study_seed = 0;

  // data cells
  std::string kind;  // demos | pretrain
  int count = 0;
  bool demos_to_horizon = false;               // data.demo_length: horizon
  double demo_noise = kDemoExecutionNoise;     // data.demo_noise
  int demo_views = 1;                          // data.demo_views
  std::string demos_file, demos_file_content;  // imported demonstrations and their fingerprint

  // pretrain, train and eval cells: the policy and its training seed
  PluginRef policy;
  std::string recipe;  // pretrain cells
  ParamMap params;     // recipe parameters in pretrain cells, method parameters otherwise
  int seed = 0;

  // eval cells
  std::string setup;
  int episodes = 0;
  bool oracle = false;
  std::string method;  // keyed in eval cells (the row's name); passed to train cells for their logs

  // The document the content key hashes. Its field names and shapes are frozen: changing them re-keys
  // every cached cell of every results root, so a new field is written only when it is set.
  nlohmann::json keyed_document() const;
  // content_key(keyed_document())
  std::string content_key() const;
};

// The stored form: the keyed document and the key, so that a stored spec re-computes its own key. Reading
// accepts every shape written since the first schema (rows of older runs have no "inputs").
nlohmann::json to_document(const CellSpec& spec);
CellSpec spec_from_document(const nlohmann::json& document);

// An input of a cell as its child process sees it: where the finished cell lies and what it produced.
struct InputCell {
  std::string key;
  Stage stage = Stage::data;
  std::string kind;
  std::string dir;
  nlohmann::json outputs = nlohmann::json::object();  // the input's done.json "outputs"
};

// cell.json: the spec and what the runner adds for one execution (none of it keyed).
struct CellRun {
  CellSpec spec;
  std::string work_dir, final_dir;
  std::vector<InputCell> input_cells;
  std::map<std::string, std::string> plugin_files;  // role (task, backend, policy) -> shared library
  int threads = 1;
  bool videos = false;  // eval cells: film the first and the worst episode

  // The named output of the first input of this stage (and kind), as a path; "" when there is none.
  std::string input_output(Stage stage, const std::string& kind, const std::string& name) const;
};

nlohmann::json to_document(const CellRun& run);
// Throws std::runtime_error naming the missing or mistyped field.
CellRun run_from_document(const nlohmann::json& document);

// Content key of a canonical JSON document (two FNV-1a-64 hashes: 128 bits).
std::string content_key(const nlohmann::json& canonical);

}  // namespace equivbench
