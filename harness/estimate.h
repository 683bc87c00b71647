// What a study will cost before it runs (`equivbench plan STUDY --estimate`, docs/performance.md).
//
// Nothing here is a model of FLOPs: a miniature of the study runs for real, through the same runner and
// plugins, and each kind of cell is priced from what it measured. The miniature keeps every kind of cell
// the plan holds (task, data kind, recipe, method, backend) with one training seed and the first setup of
// each artefact, and runs each kind at small sizes in the unit the cell repeats: episodes or snapshots
// for data cells, steps for pre-training and training (the plugins' declared `pretrain.steps` and
// `policy.steps`), episodes for evaluation. Two sizes give each kind a cost per unit (from the cells'
// loops, the span between their first and last progress report, so that set-up noise stays out) and a
// fixed cost (process, plugins, data loading, feature caching); a third, at three times the data, gives
// the part of the fixed cost that grows with the data the cell reads. The plan's cells are priced at
// their full sizes.
// The miniature's cells are cached in their own results root, so a second estimate is instant.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "plan.h"
#include "results_layout.h"
#include "study.h"

namespace equivbench {

class PluginRegistry;

// One kind of cell's cost at one thread: fixed + per_unit x units + per_data_unit x data units seconds,
// where the data units are the items of the datasets the cell reads (its set-up grows with them).
struct CostFit {
  double fixed_s = 0, per_unit_s = 0, per_data_unit_s = 0;
  bool measured = false;  // false: the miniature did not finish a cell of this kind
  double seconds(double units, double data_units) const {
    return fixed_s + per_unit_s * units + per_data_unit_s * data_units;
  }
};

struct StageCost {
  Stage stage = Stage::data;
  int cells = 0, to_run = 0;  // in the plan; not done yet
  int unmeasured = 0;         // cells to run whose kind the miniature could not price
  double units_to_run = 0;    // episodes, snapshots or steps of the cells to run
  double core_s = 0;          // predicted compute of the cells to run, one thread each
  double per_unit_min = 0, per_unit_max = 0, fixed_min = 0, fixed_max = 0;  // over the stage's kinds
};

// One kind of cell: what the miniature measured of it, and what the plan's cells of it will cost.
struct KindCost {
  Stage stage = Stage::data;
  std::string label;  // e.g. "train cloth_fold/equivact", "pretrain box_close/vn_psi"
  CostFit fit;
  int samples = 0;                                             // miniature cells that measured it
  int to_run = 0;                                              // plan cells of this kind not done
  double units_to_run = 0, data_units_to_run = 0, core_s = 0;  // their units and predicted compute
};

struct StudyEstimate {
  std::vector<StageCost> stages;  // data, pretrain, train, eval
  std::vector<KindCost> kinds;    // in plan order of their first cell
  std::string probe_root;         // where the miniature's cells are cached
  int probe_cells = 0, probe_cells_ran = 0, probe_cells_failed = 0;
  double probe_wall_s = 0;
  double core_s() const;
};

struct EstimateOptions {
  std::string probe_root;  // results root of the miniature (default: <study folder>/estimate)
  int jobs = 0;            // miniature cells at once, one thread each (0 = number of cores)
  bool progress_tty = false;
};

// The unit a cell of this stage repeats, and how many of them the cell runs (1 when its plugin declares
// no count: the cell is then priced as a whole).
double cell_units(const Cell& cell, const PluginRegistry& registry);
// The miniature: the study with one seed and one setup per artefact, its data counts at `data_size` and
// its steps and episodes at `work_size` (0 small, 1 large).
Study miniature_study(const Study& study, const PluginRegistry& registry, int data_size, int work_size);

StudyEstimate estimate_study(const Study& study, const Plan& plan, const PluginRegistry& registry,
                             const RunPaths& paths, const EstimateOptions& options);

// The table `plan --estimate` prints, with `cores` for the wall time of one machine.
std::string estimate_text(const Study& study, const StudyEstimate& estimate, int cores);
// The same as JSON (`plan --estimate --json FILE`): stages and kinds, seconds at one thread.
nlohmann::json estimate_json(const Study& study, const StudyEstimate& estimate, int cores);

}  // namespace equivbench
