// The remaining time of a run, from what is known of each stage's cells. In order of trust: a running
// cell's own progress (elapsed / fraction, once it is 5 % done), the mean time of the stage's cells this
// run finished, then the mean of the stage's cells earlier runs computed (the `compute_s` their
// done.json records). A stage none of these times is untimed: the estimate is then a lower bound that
// says which stages it leaves out, instead of no estimate at all until every stage has finished a cell.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "cell_spec.h"

namespace equivbench {

class EtaEstimator {
 public:
  void finished(Stage stage, double seconds) { add(&this_run_, stage, seconds); }
  void computed_earlier(Stage stage, double seconds) { add(&earlier_, stage, seconds); }

  struct RunningCell {
    Stage stage;
    double elapsed_s = 0, fraction = 0;
  };
  struct Estimate {
    double seconds = 0;          // of wall time with `jobs` cells at once
    std::vector<Stage> untimed;  // stages whose cells are not in `seconds`
    std::string text() const;    // "12m05s", "> 12m05s, untimed: eval", "?, untimed: train, eval"
  };
  // Cells still to run, by stage (one entry per cell), and the running ones.
  Estimate remaining(const std::vector<Stage>& pending, const std::vector<RunningCell>& running, int jobs) const;

 private:
  using Times = std::map<Stage, std::pair<double, int>>;  // total seconds, cells
  static void add(Times* t, Stage s, double seconds) {
    (*t)[s].first += seconds;
    (*t)[s].second += 1;
  }
  // the stage's mean cell time, or < 0 when nothing times it
  double mean(Stage s, const std::vector<RunningCell>& running) const;

  Times this_run_, earlier_;
};

}  // namespace equivbench
