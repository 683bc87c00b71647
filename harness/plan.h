// A study expanded into a DAG of cells with content keys (docs/design/harness.md section 2).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "cell_spec.h"
#include "study.h"

namespace equivbench {

class PluginRegistry;

// One unit of work. `spec` is what it computes (its stage, its inputs' keys and its own key, a hash of
// the rest with the plugins' names and versions), so equal work shares a key. The other fields label it.
struct Cell {
  CellSpec spec;
  std::string task, method, setup, kind;  // kind: demos | pretrain (data cells)
  std::string backend;                    // data and eval cells, and what they feed
  int seed = 0;
  std::string label() const;  // human-readable, e.g. "train cloth_fold/equivact seed 0"
};

struct Plan {
  std::vector<Cell> cells;  // inputs always before the cells that read them
  std::map<std::string, size_t> index;
  const Cell& at(const std::string& key) const { return cells.at(index.at(key)); }
  size_t count(Stage s) const;
};

Plan make_plan(const Study& study, const PluginRegistry& registry);

}  // namespace equivbench
