#include "compare.h"

#include <fmt/format.h>

#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "stats.h"
#include "store.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace equivbench {

namespace {

// What a store holds for one evaluation cell: its episode rewards and the study seed that chose the scenes.
struct EvalCell {
  std::string backend;
  std::map<int, double> rewards;       // episode index -> reward (scored episodes)
  std::optional<uint64_t> study_seed;  // none for a row whose stored spec did not parse: never paired
};

using CellId = std::tuple<std::string, std::string, std::string>;  // task, method, setup
// (task, method, setup) -> backend -> seed -> cell
using Holdings = std::map<CellId, std::map<std::string, std::map<int, EvalCell>>>;

Holdings holdings_of(const ResultsStore& store, const std::map<std::string, std::string>& rename = {}) {
  std::set<std::string> replaced;  // a store's own cells of a name another method is compared as
  for (const auto& kv : rename) replaced.insert(kv.second);
  Holdings out;
  for (const auto& c : store.cells()) {
    if (c.stage != "eval") continue;
    if (replaced.count(c.method) && !rename.count(c.method)) continue;
    EvalCell e;
    e.backend = c.spec.backend.name;
    if (!c.spec.key.empty()) e.study_seed = c.spec.study_seed;
    for (const auto& ep : store.episodes(c.key))
      if (ep.reward) e.rewards[ep.episode] = *ep.reward;
    auto renamed = rename.find(c.method);
    out[{c.task, renamed == rename.end() ? c.method : renamed->second, c.setup}][e.backend][c.seed] = std::move(e);
  }
  return out;
}

std::set<std::string> backends_of(const Holdings& h) {
  std::set<std::string> out;
  for (const auto& [id, by_backend] : h)
    for (const auto& kv : by_backend) out.insert(kv.first);
  return out;
}

// "task/method/setup seed S (backend)": a cell one store has and the other does not
std::string name_of(const CellId& id, int seed, const std::string& backend) {
  return fmt::format("{}/{}/{} seed {} ({})", std::get<0>(id), std::get<1>(id), std::get<2>(id), seed, backend);
}

double mean_of(const stats::Stratum& s) { return stats::nested_mean({s}); }

}  // namespace

int Comparison::significant() const {
  int n = 0;
  for (const auto& c : cells) n += c.significant;
  return n;
}

std::string find_results_store(const std::string& path) {
  const fs::path p(path);
  if (fs::is_regular_file(p)) return p.string();
  if (fs::is_regular_file(p / "results.sqlite")) return (p / "results.sqlite").string();
  throw std::runtime_error(path +
                           ": no results store (expected a results.sqlite file or a study's results folder "
                           "holding one)");
}

Comparison compare_stores(const ResultsStore& store_a, const ResultsStore& store_b, double alpha, double tolerance,
                          const std::map<std::string, std::string>& same_method) {
  Comparison out;
  out.path_a = store_a.path();
  out.path_b = store_b.path();
  out.alpha = alpha;
  out.tolerance = tolerance;
  std::map<std::string, std::string> b_as_a;  // B's name -> A's
  for (const auto& [name_a, name_b] : same_method) b_as_a[name_b] = name_a;
  Holdings a = holdings_of(store_a), b = holdings_of(store_b, b_as_a);
  // Two methods of one study: a cell compared with itself says nothing and would only dilute Holm's
  // correction, so only the matched methods are compared.
  std::error_code ec;
  if (!same_method.empty() && fs::equivalent(store_a.path(), store_b.path(), ec)) {
    const auto unmatched = [&](const auto& kv) { return !same_method.count(std::get<1>(kv.first)); };
    std::erase_if(a, unmatched);
    std::erase_if(b, unmatched);
  }
  const auto ba = backends_of(a), bb = backends_of(b);
  // two engines: each store ran one backend, and the cells are matched across them
  out.match_backends = ba == bb || ba.size() != 1 || bb.size() != 1;
  auto backend_pairs = [&](const std::map<std::string, std::map<int, EvalCell>>& x,
                           const std::map<std::string, std::map<int, EvalCell>>& y) {
    std::vector<std::pair<std::string, std::string>> pairs;
    if (!out.match_backends) {
      if (!x.empty() && !y.empty()) pairs.push_back({x.begin()->first, y.begin()->first});
      return pairs;
    }
    for (const auto& kv : x)
      if (y.count(kv.first)) pairs.push_back({kv.first, kv.first});
    return pairs;
  };
  std::vector<double> p;
  for (const auto& [id, by_backend_a] : a) {
    auto it = b.find(id);
    if (it == b.end()) {
      for (const auto& [backend, seeds] : by_backend_a)
        for (const auto& kv : seeds) out.only_a.push_back(name_of(id, kv.first, backend));
      continue;
    }
    for (const auto& [backend_a, backend_b] : backend_pairs(by_backend_a, it->second)) {
      const auto &sa = by_backend_a.at(backend_a), &sb = it->second.at(backend_b);
      CellComparison c;
      std::tie(c.task, c.method, c.setup) = id;
      c.backend_a = backend_a;
      c.backend_b = backend_b;
      stats::Stratum ga, gb, diffs;
      c.paired = true;
      for (const auto& [seed, cell_a] : sa) {
        auto cb = sb.find(seed);
        if (cb == sb.end()) {
          out.only_a.push_back(name_of(id, seed, backend_a));
          continue;
        }
        const EvalCell& cell_b = cb->second;
        c.paired &= cell_a.study_seed && cell_a.study_seed == cell_b.study_seed;
        stats::Group xa, xb, d;
        for (const auto& [episode, ra] : cell_a.rewards) {
          xa.push_back(ra);
          if (auto rb = cell_b.rewards.find(episode); rb != cell_b.rewards.end()) d.push_back(rb->second - ra);
        }
        for (const auto& kv : cell_b.rewards) xb.push_back(kv.second);
        if (xa.empty() || xb.empty()) continue;
        ++c.seeds;
        ga.push_back(xa);
        gb.push_back(xb);
        diffs.push_back(d);
      }
      for (const auto& [seed, cell_b] : sb)
        if (!sa.count(seed)) out.only_b.push_back(name_of(id, seed, backend_b));
      if (!c.seeds) continue;
      c.mean_a = mean_of(ga);
      c.mean_b = mean_of(gb);
      const stats::Distribution d = c.paired ? stats::bootstrap_mean({diffs}) : stats::bootstrap_difference({gb}, {ga});
      for (const auto& g : c.paired ? diffs : gb) c.episodes += static_cast<int>(g.size());
      if (d.draws.empty()) continue;
      c.diff = d.estimate;
      const stats::Interval ci = d.percentile(1 - alpha);
      c.lo = ci.lo;
      c.hi = ci.hi;
      c.p = d.p_beyond(tolerance);
      out.cells.push_back(c);
      p.push_back(c.p);
    }
  }
  for (const auto& [id, by_backend] : b)
    if (!a.count(id))
      for (const auto& [backend, seeds] : by_backend)
        for (const auto& kv : seeds) out.only_b.push_back(name_of(id, kv.first, backend));
  const std::vector<double> adjusted = stats::holm(p);
  for (size_t i = 0; i < out.cells.size(); ++i) {
    out.cells[i].p_holm = adjusted[i];
    out.cells[i].significant = adjusted[i] < alpha;
  }
  return out;
}

std::string comparison_text(const Comparison& c) {
  std::ostringstream o;
  o << fmt::format("A: {}\nB: {}\n", c.path_a, c.path_b);
  if (!c.match_backends && !c.cells.empty())
    o << fmt::format("backends differ: A ran {}, B ran {}; cells are matched across them\n", c.cells[0].backend_a,
                     c.cells[0].backend_b);
  o << fmt::format(
      "{} evaluation cells in both; B - A with its {:.0f}% bootstrap interval; p of a difference larger than {} "
      "reward, Holm-corrected over the cells\n\n",
      c.cells.size(), 100 * (1 - c.alpha), c.tolerance);
  o << fmt::format("{:<14} {:<24} {:<10} {:>5} {:>8} {:>7} {:>7} {:>8} {:>18} {:>8}\n", "task", "method", "setup",
                   "seeds", "episodes", "A", "B", "B - A", "interval", "p_Holm");
  for (const auto& x : c.cells)
    o << fmt::format("{:<14} {:<24} {:<10} {:>5} {:>8} {:>7.3f} {:>7.3f} {:>+8.3f} {:>18} {:>8}{}{}\n", x.task,
                     x.method, x.setup, x.seeds, x.episodes, x.mean_a, x.mean_b, x.diff,
                     fmt::format("[{:+.3f}, {:+.3f}]", x.lo, x.hi),
                     x.p_holm < 0.001 ? std::string("<0.001") : fmt::format("{:.3f}", x.p_holm),
                     x.paired ? "" : " unpaired", x.significant ? "  *" : "");
  if (!c.only_a.empty())
    o << "\nonly in A (" << c.only_a.size() << "): " << c.only_a.front() << (c.only_a.size() > 1 ? ", ..." : "")
      << "\n";
  if (!c.only_b.empty())
    o << "\nonly in B (" << c.only_b.size() << "): " << c.only_b.front() << (c.only_b.size() > 1 ? ", ..." : "")
      << "\n";
  const int n = c.significant();
  o << "\n"
    << (n ? fmt::format("{} of {} cells differ beyond noise (marked *)", n, c.cells.size())
          : fmt::format("no cell differs beyond noise ({} compared)", c.cells.size()))
    << "\n";
  return o.str();
}

json comparison_json(const Comparison& c) {
  json cells = json::array();
  for (const auto& x : c.cells)
    cells.push_back({{"task", x.task},
                     {"method", x.method},
                     {"setup", x.setup},
                     {"backend_a", x.backend_a},
                     {"backend_b", x.backend_b},
                     {"seeds", x.seeds},
                     {"episodes", x.episodes},
                     {"paired", x.paired},
                     {"mean_a", x.mean_a},
                     {"mean_b", x.mean_b},
                     {"difference", x.diff},
                     {"ci", {x.lo, x.hi}},
                     {"p", x.p},
                     {"p_holm", x.p_holm},
                     {"significant", x.significant}});
  return {{"a", c.path_a},  {"b", c.path_b},      {"alpha", c.alpha},   {"tolerance", c.tolerance},
          {"cells", cells}, {"only_a", c.only_a}, {"only_b", c.only_b}, {"significant", c.significant()}};
}

}  // namespace equivbench
