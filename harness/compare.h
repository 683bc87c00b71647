// `equivbench compare A B`: the evaluation cells two results stores share, the difference of their
// rewards with a paired bootstrap interval (the same episode index is the same scene when both runs
// used the same study seed), and the cells whose difference survives Holm's correction. A
// behavioural regression gate between two revisions, engines or library versions.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace equivbench {

class ResultsStore;

struct CellComparison {
  std::string task, method, setup, backend_a, backend_b;
  int seeds = 0, episodes = 0;  // seeds both stores have; scored episodes compared
  bool paired = false;          // per-episode differences of the same scenes
  double mean_a = 0, mean_b = 0;
  double diff = 0, lo = 0, hi = 0;  // mean(B) - mean(A) and its 95% bootstrap interval
  double p = 1, p_holm = 1;
  bool significant = false;
};

struct Comparison {
  std::string path_a, path_b;
  double alpha = 0.05;
  double tolerance = 0.01;                  // differences of at most this much reward are not counted
  std::vector<CellComparison> cells;        // in (task, method, setup) order
  std::vector<std::string> only_a, only_b;  // "task/method/setup seed N"
  bool match_backends = true;               // false: each store has one backend and they differ
  int significant() const;
};

// The results store of a results directory (`results/<study>`) or the file itself; throws with the
// path when there is none (a store is never created by looking for one).
std::string find_results_store(const std::string& path);
// `same_method` pairs methods of different names: B's method (value) is compared as A's (key), e.g. two
// variants of one method in two investigation studies.
Comparison compare_stores(const ResultsStore& a, const ResultsStore& b, double alpha = 0.05, double tolerance = 0.01,
                          const std::map<std::string, std::string>& same_method = {});
std::string comparison_text(const Comparison& c);
nlohmann::json comparison_json(const Comparison& c);

}  // namespace equivbench
