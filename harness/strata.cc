#include "strata.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "stats.h"
#include "store.h"

namespace equivbench {
namespace {

// A recorded scene value: the tasks write them as exact text (EpisodeScene::info).
std::optional<double> scene_number(const std::map<std::string, std::string>& scene, const std::string& key) {
  auto it = scene.find(key);
  if (it == scene.end()) return std::nullopt;
  const std::string& text = it->second;
  size_t used = 0;
  try {
    const double x = std::stod(text, &used);
    if (used == text.size()) return x;
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

std::string cut_text(double c) { return fmt::format("{:g}", c); }

}  // namespace

Strata strata_of(const std::vector<StrataEpisode>& episodes, const std::string& by, std::vector<double> cuts) {
  // angle:KEY is an angle in radians read as its distance from 0 in degrees, 0-180: a Rot scene's yaw as
  // how far the scene is turned from the demonstrations' view, whichever way
  static const std::string kAngle = "angle:";
  const bool angle = by.rfind(kAngle, 0) == 0;
  const std::string value_key = angle ? by.substr(kAngle.size()) : by;
  const auto slash = value_key.find('/');
  const std::string num = value_key.substr(0, slash),
                    den = slash == std::string::npos ? "" : value_key.substr(slash + 1);
  if (num.empty() || (slash != std::string::npos && (angle || den.empty() || den.find('/') != std::string::npos)))
    throw std::runtime_error("--by " + by +
                             ": expected a scene key, KEY/KEY (e.g. scale_cloth_y/scale_cloth_x) or angle:KEY (e.g. "
                             "angle:psi)");
  if (cuts.empty()) throw std::runtime_error("--cuts: give at least one cut point");
  for (double c : cuts)
    if (!std::isfinite(c)) throw std::runtime_error("--cuts: every cut point must be a finite number");
  if (!std::is_sorted(cuts.begin(), cuts.end()) || std::adjacent_find(cuts.begin(), cuts.end()) != cuts.end())
    throw std::runtime_error("--cuts: cut points must be strictly ascending");

  Strata out;
  out.by = by;
  out.cuts = cuts;
  out.labels.push_back("< " + cut_text(cuts.front()));
  for (size_t i = 0; i + 1 < cuts.size(); ++i)
    out.labels.push_back(fmt::format("[{}, {})", cut_text(cuts[i]), cut_text(cuts[i + 1])));
  out.labels.push_back(">= " + cut_text(cuts.back()));

  // (backend, task, method, setup, bin) -> seed -> scored rewards
  using Id = std::tuple<std::string, std::string, std::string, std::string, int>;
  std::map<Id, std::map<int, stats::Group>> groups;
  for (const auto& e : episodes) {
    const auto a = scene_number(e.scene, num);
    const auto b = den.empty() ? std::optional<double>(1.0) : scene_number(e.scene, den);
    if (!a || !b || *b == 0) {
      ++out.without_value;
      continue;
    }
    const double value = angle ? std::abs(std::remainder(*a, 2 * M_PI)) * 180 / M_PI : *a / *b;
    const int bin = static_cast<int>(std::upper_bound(cuts.begin(), cuts.end(), value) - cuts.begin());
    groups[{e.backend, e.task, e.method, e.setup, bin}][e.seed].push_back(e.reward);
  }
  for (const auto& [id, by_seed] : groups) {
    StratumRow r;
    std::tie(r.backend, r.task, r.method, r.setup, r.bin) = id;
    stats::Stratum stratum;
    for (const auto& [seed, g] : by_seed) {
      stratum.push_back(g);
      r.episodes += static_cast<int>(g.size());
    }
    r.seeds = static_cast<int>(stratum.size());
    const stats::Distribution d = stats::bootstrap_mean({stratum});
    const stats::Interval ci = d.percentile();
    r.mean = d.estimate;
    r.lo = ci.lo;
    r.hi = ci.hi;
    out.rows.push_back(std::move(r));
  }
  return out;
}

Strata strata_of(const ResultsStore& store, const std::string& by, std::vector<double> cuts, const std::string& task,
                 const std::string& method) {
  std::vector<StrataEpisode> episodes;
  for (const auto& c : store.cells()) {
    if (c.stage != "eval" || (!task.empty() && c.task != task) || (!method.empty() && c.method != method)) continue;
    for (const auto& e : store.episodes(c.key)) {
      if (!e.reward) continue;  // only scored episodes are counted
      episodes.push_back({c.spec.backend.name, c.task, c.method, c.setup, c.seed, *e.reward, e.scene()});
    }
  }
  return strata_of(episodes, by, std::move(cuts));
}

std::string strata_text(const Strata& s) {
  std::set<std::string> backends;
  for (const auto& r : s.rows) backends.insert(r.backend);
  const bool show_backend = backends.size() > 1;
  size_t label_width = 7;
  for (const auto& l : s.labels) label_width = std::max(label_width, l.size());
  std::ostringstream o;
  o << fmt::format(
      "scored evaluation episodes by the scene's {}; the mean over seeds of the mean over episodes,\n"
      "with its 95% bootstrap interval (seeds, then episodes within a seed)\n",
      s.by);
  o << fmt::format("{}{:<14} {:<24} {:<15} {:<{}} {:>5} {:>8} {:>7} {:>16}\n", show_backend ? "backend   " : "", "task",
                   "method", "setup", "stratum", label_width, "seeds", "episodes", "mean", "95% interval");
  for (const auto& r : s.rows)
    o << fmt::format("{}{:<14} {:<24} {:<15} {:<{}} {:>5} {:>8} {:>7.3f} {:>16}\n",
                     show_backend ? fmt::format("{:<10}", r.backend) : "", r.task, r.method, r.setup, s.labels[r.bin],
                     label_width, r.seeds, r.episodes, r.mean, fmt::format("[{:.3f}, {:.3f}]", r.lo, r.hi));
  if (s.rows.empty()) o << "no scored evaluation episode records this value\n";
  if (s.without_value)
    o << s.without_value << " scored episodes do not record it (other tasks or setups) and are left out\n";
  return o.str();
}

nlohmann::json strata_json(const Strata& s) {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& r : s.rows)
    rows.push_back({{"backend", r.backend},
                    {"task", r.task},
                    {"method", r.method},
                    {"setup", r.setup},
                    {"stratum", s.labels[r.bin]},
                    {"seeds", r.seeds},
                    {"episodes", r.episodes},
                    {"mean", r.mean},
                    {"ci", {r.lo, r.hi}}});
  return {{"by", s.by}, {"cuts", s.cuts}, {"rows", rows}, {"without_value", s.without_value}};
}

}  // namespace equivbench
