#include "eta.h"

#include <algorithm>

#include "progress_display.h"

namespace equivbench {

namespace {
constexpr double kMinFraction = 0.05;  // below this a cell's own progress says too little
}

double EtaEstimator::mean(Stage s, const std::vector<RunningCell>& running) const {
  for (const Times* t : {&this_run_, &earlier_}) {
    auto it = t->find(s);
    if (it != t->end() && it->second.second > 0) return it->second.first / it->second.second;
  }
  // nothing finished yet: what the stage's running cells will take at their present pace
  double total = 0;
  int n = 0;
  for (const auto& r : running)
    if (r.stage == s && r.fraction >= kMinFraction) total += r.elapsed_s / r.fraction, ++n;
  return n > 0 ? total / n : -1;
}

EtaEstimator::Estimate EtaEstimator::remaining(const std::vector<Stage>& pending,
                                               const std::vector<RunningCell>& running, int jobs) const {
  Estimate e;
  auto untimed = [&e](Stage s) {
    if (std::find(e.untimed.begin(), e.untimed.end(), s) == e.untimed.end()) e.untimed.push_back(s);
  };
  double work = 0;
  for (const auto& r : running) {
    if (r.fraction >= kMinFraction) {
      work += r.elapsed_s * (1 - std::min(1.0, r.fraction)) / r.fraction;
    } else if (const double m = mean(r.stage, running); m >= 0) {
      work += std::max(0.0, m - r.elapsed_s);
    } else {
      untimed(r.stage);
    }
  }
  for (Stage s : pending) {
    if (const double m = mean(s, running); m >= 0)
      work += m;
    else
      untimed(s);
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
