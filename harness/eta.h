// The remaining time of a run, from what is known of each kind of cell. In order of trust: a running
// cell's own progress (elapsed / fraction, once it is 5 % done); then, for a cell still to run, cells of
// its own kind (the same method, recipe or kind of data: an EquivAct training cell costs several times a
// PointNet one), this run's finished ones, its running ones at their present pace, then those earlier
// runs computed (the `compute_s` their done.json records); then the same three for its stage as a whole.
// A stage none of these times is untimed: the estimate is then a lower bound that says which stages it
// leaves out, instead of no estimate at all until every stage has finished a cell.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "cell_spec.h"

namespace equivbench {

// A cell as the estimate sees it: its stage and, within the stage, its kind (empty: the stage alone).
struct EtaCell {
  EtaCell(Stage s, std::string k = {}) : stage(s), kind(std::move(k)) {}  // NOLINT: a Stage is a cell of no kind
  Stage stage;
  std::string kind;
};

class EtaEstimator {
 public:
  void finished(const EtaCell& cell, double seconds) { add(&this_run_, cell, seconds); }
  void computed_earlier(const EtaCell& cell, double seconds) { add(&earlier_, cell, seconds); }

  struct RunningCell {
    Stage stage;
    double elapsed_s = 0, fraction = 0;
    std::string kind;
  };
  struct Estimate {
    double seconds = 0;          // of wall time with `jobs` cells at once
    std::vector<Stage> untimed;  // stages whose cells are not in `seconds`
    std::string text() const;    // "12m05s", "> 12m05s, untimed: eval", "?, untimed: train, eval"
  };
  // Cells still to run (one entry per cell), and the running ones.
  Estimate remaining(const std::vector<EtaCell>& pending, const std::vector<RunningCell>& running, int jobs) const;

 private:
  struct Times {
    std::map<Stage, std::pair<double, int>> stage;                         // total seconds, cells
    std::map<std::pair<Stage, std::string>, std::pair<double, int>> kind;  // the same by kind
  };
  static void add(Times* t, const EtaCell& c, double seconds);
  // the mean time of a cell like `c`, or < 0 when nothing times its stage
  double mean(const EtaCell& c, const std::vector<RunningCell>& running) const;

  Times this_run_, earlier_;
};

}  // namespace equivbench
