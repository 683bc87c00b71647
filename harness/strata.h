// `equivbench strata RESULTS --by KEY[/KEY] --cuts C,...`: a results store's evaluation episodes split by
// a property of their scene (one recorded scene value, the ratio of two, e.g. a cloth's length along the
// fold over its width, or with angle:KEY an angle's distance from 0 in degrees, e.g. how far a Rot scene
// is turned), and each part's mean reward with its bootstrap interval. A setup's mean
// mixes easy and hard scenes in the proportions its draw happened to give; this shows the mix.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace equivbench {

class ResultsStore;

struct StratumRow {
  std::string backend, task, method, setup;
  int bin = 0;  // index into Strata::labels
  int seeds = 0, episodes = 0;
  double mean = 0, lo = 0, hi = 0;  // the mean over seeds of the mean over episodes, 95% interval
};

struct Strata {
  std::string by;                   // "KEY", "KEY/KEY" or "angle:KEY" as given
  std::vector<double> cuts;         // ascending
  std::vector<std::string> labels;  // one per bin: "< c1", "[c1, c2)", ..., ">= cn"
  std::vector<StratumRow> rows;     // in (backend, task, method, setup, bin) order; empty bins left out
  int without_value = 0;            // scored episodes whose scene lacks a key (or has a zero denominator)
};

// One scored evaluation episode and its recorded scene values (as the tasks write them, exact text).
struct StrataEpisode {
  std::string backend, task, method, setup;
  int seed = 0;
  double reward = 0;
  std::map<std::string, std::string> scene;
};

// Throws on a malformed `by` or unsorted cuts.
Strata strata_of(const std::vector<StrataEpisode>& episodes, const std::string& by, std::vector<double> cuts);
// The same over a store's evaluation cells; `task` and `method`, when not empty, keep only those cells.
Strata strata_of(const ResultsStore& store, const std::string& by, std::vector<double> cuts,
                 const std::string& task = "", const std::string& method = "");
std::string strata_text(const Strata& s);
nlohmann::json strata_json(const Strata& s);

}  // namespace equivbench
