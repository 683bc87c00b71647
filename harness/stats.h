// The report's statistics (docs/results.md, "Statistics", gives each formula and its reference).
// Everything is a resampling estimate over a fixed seed, so a report is reproducible from its store.
//
// A sample is nested the way the study is designed: strata (tasks, or task x setup pairs), each holding
// groups (training seeds), each holding values (episode rewards). The statistic of a sample is the
// mean over strata of the mean over groups of the mean over values; its bootstrap resamples groups
// within each stratum, then values within each drawn group, so the training run is the unit of
// replication when there are several, and the episodes when there is one.
#pragma once

#include <cstdint>
#include <vector>

namespace equivbench::stats {

using Group = std::vector<double>;
using Stratum = std::vector<Group>;
using Sample = std::vector<Stratum>;

struct Interval {
  double lo = 0, hi = 0;
};

// A bootstrap distribution of a statistic, with its point estimate.
struct Distribution {
  double estimate = 0;
  std::vector<double> draws;  // sorted

  Interval percentile(double level = 0.95) const;
  // One-sided bootstrap p of "the statistic is above `threshold`" (the share of draws at or below it),
  // and of "below" (the share at or above). A claim is tested as the side it states.
  double p_above(double threshold) const;
  double p_below(double threshold) const;
  // Two-sided p of "the statistic is not 0": twice the smaller tail, at most 1.
  double p_nonzero() const { return p_beyond(0.0); }
  // Two-sided p of "the statistic is outside [-tolerance, tolerance]" (an effect too small to matter
  // is not a difference, however sure the bootstrap is of it).
  double p_beyond(double tolerance) const;
};

constexpr int kResamples = 4000;
constexpr uint64_t kSeed = 0x5eed5eedULL;

// Empty strata, and empty groups inside a stratum, are ignored; a sample with nothing left has an
// empty distribution (estimate 0, no draws).
double nested_mean(const Sample& s);
Distribution bootstrap_mean(const Sample& s, int resamples = kResamples, uint64_t seed = kSeed);
// Independent samples: the distribution of mean(a) - mean(b) from independent resamples of each.
Distribution bootstrap_difference(const Sample& a, const Sample& b, int resamples = kResamples, uint64_t seed = kSeed);

// Wilson score interval of a binomial proportion (Wilson 1927), z for the two-sided level.
Interval wilson(int successes, int n, double z = 1.959963984540054);

// Interquartile mean: the mean of the values left after cutting floor(n / 4) from each end of the
// sorted list, as scipy.stats.trim_mean(values, 0.25) computes it (the IQM of Agarwal et al. 2021).
double iqm(std::vector<double> values);
// IQM of all scores pooled over strata (each stratum's scores are runs), with a stratified bootstrap.
Distribution bootstrap_iqm(const std::vector<Group>& strata, int resamples = kResamples, uint64_t seed = kSeed);
// Probability of improvement P(X > Y) (Agarwal et al. 2021): per stratum the Mann-Whitney share of
// pairs (x, y) with x > y, ties counted half; averaged over strata; stratified bootstrap.
double probability_of_improvement(const std::vector<Group>& x, const std::vector<Group>& y);
Distribution bootstrap_probability_of_improvement(const std::vector<Group>& x, const std::vector<Group>& y,
                                                  int resamples = kResamples, uint64_t seed = kSeed);

// Holm's step-down adjustment (Holm 1979): adjusted p-values in the input order, each at most 1.
std::vector<double> holm(const std::vector<double>& p);

}  // namespace equivbench::stats
