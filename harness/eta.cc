#include "eta.h"

#include <algorithm>

#include "progress_display.h"

namespace equivbench {

namespace {
constexpr double kMinFraction = 0.05;  // below this a cell's own progress says too little
}

void EtaEstimator::add(Times* t, const EtaCell& c, double seconds) {
  auto& s = t->stage[c.stage];
  s.first += seconds, s.second += 1;
  if (c.kind.empty()) return;
  auto& k = t->kind[{c.stage, c.kind}];
  k.first += seconds, k.second += 1;
}

double EtaEstimator::mean(const EtaCell& c, const std::vector<RunningCell>& running) const {
  // what the matching running cells will take at their present pace
  auto running_pace = [&](bool same_kind) {
    double total = 0;
    int n = 0;
    for (const auto& r : running)
      if (r.stage == c.stage && (!same_kind || r.kind == c.kind) && r.fraction >= kMinFraction)
        total += r.elapsed_s / r.fraction, ++n;
    return n > 0 ? total / n : -1.0;
  };
  auto of = [](const auto& times, const auto& key) {
    auto it = times.find(key);
    return it != times.end() && it->second.second > 0 ? it->second.first / it->second.second : -1.0;
  };
  if (!c.kind.empty()) {
    const std::pair<Stage, std::string> key{c.stage, c.kind};
    if (const double m = of(this_run_.kind, key); m >= 0) return m;
    if (const double m = running_pace(true); m >= 0) return m;
    if (const double m = of(earlier_.kind, key); m >= 0) return m;
  }
  if (const double m = of(this_run_.stage, c.stage); m >= 0) return m;
  if (const double m = of(earlier_.stage, c.stage); m >= 0) return m;
  return running_pace(false);  // nothing finished yet
}

EtaEstimator::Estimate EtaEstimator::remaining(const std::vector<EtaCell>& pending,
                                               const std::vector<RunningCell>& running, int jobs) const {
  Estimate e;
  auto untimed = [&e](Stage s) {
    if (std::find(e.untimed.begin(), e.untimed.end(), s) == e.untimed.end()) e.untimed.push_back(s);
  };
  double work = 0;
  for (const auto& r : running) {
    if (r.fraction >= kMinFraction) {
      work += r.elapsed_s * (1 - std::min(1.0, r.fraction)) / r.fraction;
    } else if (const double m = mean({r.stage, r.kind}, running); m >= 0) {
      work += std::max(0.0, m - r.elapsed_s);
    } else {
      untimed(r.stage);
    }
  }
  for (const EtaCell& c : pending) {
    if (const double m = mean(c, running); m >= 0)
      work += m;
    else
      untimed(c.stage);
  }
  std::sort(e.untimed.begin(), e.untimed.end());
  e.seconds = work / std::max(1, jobs);
  return e;
}

std::string EtaEstimator::Estimate::text() const {
  if (untimed.empty()) return format_duration(seconds);
  std::string stages;
  for (Stage s : untimed) stages += (stages.empty() ? "" : ", ") + std::string(stage_name(s));
  return (seconds > 0 ? "> " + format_duration(seconds) : std::string("?")) + ", untimed: " + stages;
}

}  // namespace equivbench
