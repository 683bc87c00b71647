#include "stats.h"

#include <algorithm>
#include <cmath>

#include "equivbench/random.h"

namespace equivbench::stats {

namespace {

// The non-empty groups of each stratum that has any.
Sample trimmed(const Sample& s) {
  Sample out;
  for (const auto& stratum : s) {
    Stratum kept;
    for (const auto& g : stratum)
      if (!g.empty()) kept.push_back(g);
    if (!kept.empty()) out.push_back(std::move(kept));
  }
  return out;
}

std::vector<Group> nonempty(const std::vector<Group>& strata) {
  std::vector<Group> out;
  for (const auto& g : strata)
    if (!g.empty()) out.push_back(g);
  return out;
}

double mean_of(const Group& g) {
  double sum = 0;
  for (double v : g) sum += v;
  return g.empty() ? 0.0 : sum / g.size();
}

double resampled_mean(const Group& g, Rng& rng) {
  double sum = 0;
  for (size_t i = 0; i < g.size(); ++i) sum += g[rng.below(g.size())];
  return sum / g.size();
}

Group resampled(const Group& g, Rng& rng) {
  Group out(g.size());
  for (auto& v : out) v = g[rng.below(g.size())];
  return out;
}

// One bootstrap draw of the nested mean of a trimmed sample.
double draw_nested_mean(const Sample& s, Rng& rng) {
  double total = 0;
  for (const auto& stratum : s) {
    double sum = 0;
    for (size_t i = 0; i < stratum.size(); ++i) sum += resampled_mean(stratum[rng.below(stratum.size())], rng);
    total += sum / stratum.size();
  }
  return total / s.size();
}

Distribution finish(double estimate, std::vector<double> draws) {
  std::sort(draws.begin(), draws.end());
  return {estimate, std::move(draws)};
}

// Type-7 quantile of sorted values.
double quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0.0;
  const double h = q * (sorted.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(h));
  const size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - lo) * (sorted[hi] - sorted[lo]);
}

double share_at_or_below(const std::vector<double>& sorted, double t) {
  if (sorted.empty()) return 1.0;
  return static_cast<double>(std::upper_bound(sorted.begin(), sorted.end(), t) - sorted.begin()) / sorted.size();
}

double share_at_or_above(const std::vector<double>& sorted, double t) {
  if (sorted.empty()) return 1.0;
  return static_cast<double>(sorted.end() - std::lower_bound(sorted.begin(), sorted.end(), t)) / sorted.size();
}

}  // namespace

Interval Distribution::percentile(double level) const {
  const double tail = (1.0 - level) / 2;
  if (draws.empty()) return {estimate, estimate};
  return {quantile(draws, tail), quantile(draws, 1.0 - tail)};
}

double Distribution::p_above(double threshold) const { return share_at_or_below(draws, threshold); }
double Distribution::p_below(double threshold) const { return share_at_or_above(draws, threshold); }
double Distribution::p_beyond(double tolerance) const {
  return std::min(1.0, 2 * std::min(p_above(tolerance), p_below(-tolerance)));
}

double nested_mean(const Sample& raw) {
  const Sample s = trimmed(raw);
  if (s.empty()) return 0.0;
  double total = 0;
  for (const auto& stratum : s) {
    double sum = 0;
    for (const auto& g : stratum) sum += mean_of(g);
    total += sum / stratum.size();
  }
  return total / s.size();
}

Distribution bootstrap_mean(const Sample& raw, int resamples, uint64_t seed) {
  const Sample s = trimmed(raw);
  if (s.empty()) return {};
  Rng rng(seed);
  std::vector<double> draws(resamples);
  for (auto& d : draws) d = draw_nested_mean(s, rng);
  return finish(nested_mean(s), std::move(draws));
}

Distribution bootstrap_difference(const Sample& raw_a, const Sample& raw_b, int resamples, uint64_t seed) {
  const Sample a = trimmed(raw_a), b = trimmed(raw_b);
  if (a.empty() || b.empty()) return {};
  Rng ra(seed, "a"), rb(seed, "b");
  std::vector<double> draws(resamples);
  for (auto& d : draws) d = draw_nested_mean(a, ra) - draw_nested_mean(b, rb);
  return finish(nested_mean(a) - nested_mean(b), std::move(draws));
}

Interval wilson(int successes, int n, double z) {
  if (n <= 0) return {0.0, 1.0};
  const double p = static_cast<double>(successes) / n, z2 = z * z;
  const double centre = (p + z2 / (2.0 * n)) / (1 + z2 / n);
  const double half = z / (1 + z2 / n) * std::sqrt(p * (1 - p) / n + z2 / (4.0 * n * n));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

double iqm(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t cut = v.size() / 4;
  double sum = 0;
  for (size_t i = cut; i < v.size() - cut; ++i) sum += v[i];
  return sum / (v.size() - 2 * cut);
}

Distribution bootstrap_iqm(const std::vector<Group>& raw, int resamples, uint64_t seed) {
  const auto strata = nonempty(raw);
  if (strata.empty()) return {};
  std::vector<double> pooled;
  for (const auto& g : strata) pooled.insert(pooled.end(), g.begin(), g.end());
  Rng rng(seed);
  std::vector<double> draws(resamples);
  for (auto& d : draws) {
    std::vector<double> scores;
    scores.reserve(pooled.size());
    for (const auto& g : strata)
      for (size_t i = 0; i < g.size(); ++i) scores.push_back(g[rng.below(g.size())]);
    d = iqm(std::move(scores));
  }
  return finish(iqm(pooled), std::move(draws));
}

double probability_of_improvement(const std::vector<Group>& x, const std::vector<Group>& y) {
  double total = 0;
  int strata = 0;
  for (size_t m = 0; m < std::min(x.size(), y.size()); ++m) {
    if (x[m].empty() || y[m].empty()) continue;
    double wins = 0;
    for (double a : x[m])
      for (double b : y[m]) wins += a > b ? 1.0 : a == b ? 0.5 : 0.0;
    total += wins / (x[m].size() * y[m].size());
    ++strata;
  }
  return strata ? total / strata : 0.5;
}

Distribution bootstrap_probability_of_improvement(const std::vector<Group>& x, const std::vector<Group>& y,
                                                  int resamples, uint64_t seed) {
  std::vector<Group> xs, ys;  // the strata both sides have
  for (size_t m = 0; m < std::min(x.size(), y.size()); ++m)
    if (!x[m].empty() && !y[m].empty()) {
      xs.push_back(x[m]);
      ys.push_back(y[m]);
    }
  if (xs.empty()) return {};
  Rng rng(seed);
  std::vector<double> draws(resamples);
  for (auto& d : draws) {
    std::vector<Group> rx, ry;
    for (size_t m = 0; m < xs.size(); ++m) {
      rx.push_back(resampled(xs[m], rng));
      ry.push_back(resampled(ys[m], rng));
    }
    d = probability_of_improvement(rx, ry);
  }
  return finish(probability_of_improvement(xs, ys), std::move(draws));
}

std::vector<double> holm(const std::vector<double>& p) {
  std::vector<size_t> order(p.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return p[a] < p[b]; });
  std::vector<double> adjusted(p.size());
  double running = 0;
  for (size_t k = 0; k < order.size(); ++k) {
    running = std::max(running, std::min(1.0, (p.size() - k) * p[order[k]]));
    adjusted[order[k]] = running;
  }
  return adjusted;
}

}  // namespace equivbench::stats
