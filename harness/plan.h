// A study expanded into a DAG of cells with content keys (docs/design/harness.md section 2).
#pragma once

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "study.h"

namespace equivbench {

class PluginRegistry;

enum class Stage { data, pretrain, train, eval };
const char* stage_name(Stage s);
bool parse_stage(const std::string& text, Stage* s);

// One unit of work. `spec` is everything the child process needs, and the key is a hash of it
// (plus the keys of its inputs and the plugins' names and versions), so equal work shares a key.
struct Cell {
  std::string key;  // 32 hex digits
  Stage stage = Stage::data;
  std::string task, method, setup, kind;  // kind: demos | pretrain (data cells)
  std::string backend;                    // data and eval cells, and what they feed
  int seed = 0;
  std::vector<std::string> inputs;  // keys of the cells this one reads
  nlohmann::json spec;
  std::string label() const;  // human-readable, e.g. "train cloth_fold/equivact seed 0"
};

struct Plan {
  std::vector<Cell> cells;  // inputs always before the cells that read them
  std::map<std::string, size_t> index;
  const Cell& at(const std::string& key) const { return cells.at(index.at(key)); }
  size_t count(Stage s) const;
};

// Content key of a canonical JSON document (two FNV-1a-64 hashes: 128 bits).
std::string content_key(const nlohmann::json& canonical);

Plan make_plan(const Study& study, const PluginRegistry& registry);

}  // namespace equivbench
