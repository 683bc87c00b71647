// The report's statistics against values computed by hand (or by scipy / statsmodels, as noted) and
// against the properties they exist for: intervals inside the reward's range, the training run as the
// unit of replication, the coverage they promise, pairing that pays off.
#include <gtest/gtest.h>

#include "equivbench/random.h"
#include "stats.h"

using namespace equivbench;
using namespace equivbench::stats;

namespace {

Group bernoulli(int n, double p, Rng& rng) {
  Group g(n);
  for (auto& v : g) v = rng.uniform() < p ? 1.0 : 0.0;
  return g;
}

}  // namespace

TEST(Stats, WilsonMatchesTheClosedForm) {
  // statsmodels.stats.proportion.proportion_confint(k, n, method="wilson")
  const Interval none = wilson(0, 10), half = wilson(5, 10), all = wilson(10, 10);
  EXPECT_NEAR(none.lo, 0.0, 1e-12);
  EXPECT_NEAR(none.hi, 0.27753, 1e-4);
  EXPECT_NEAR(half.lo, 0.23659, 1e-4);
  EXPECT_NEAR(half.hi, 0.76341, 1e-4);
  EXPECT_NEAR(all.lo, 0.72247, 1e-4);
  EXPECT_NEAR(all.hi, 1.0, 1e-12);
  const Interval empty = wilson(0, 0);
  EXPECT_EQ(empty.lo, 0.0);
  EXPECT_EQ(empty.hi, 1.0);
}

TEST(Stats, InterquartileMeanCutsAQuarterAtEachEndAsScipyDoes) {
  EXPECT_DOUBLE_EQ(iqm({8, 1, 7, 2, 6, 3, 5, 4}), 4.5);            // cuts 2 and 2: mean of 3..6
  EXPECT_DOUBLE_EQ(iqm({0, 0, 1, 1, 1, 1, 1, 1, 100, 100}), 1.0);  // cuts 2 and 2
  EXPECT_DOUBLE_EQ(iqm({1, 2, 3}), 2.0);                           // n < 4: nothing cut
  EXPECT_DOUBLE_EQ(iqm({10, 0, 0, 0, 0}), 0.0);                    // cuts 1 and 1
}

TEST(Stats, BootstrapIntervalsStayInsideTheRangeOfTheData) {
  // the Student-t interval of 2 successes in 10 is [-0.10, 0.50]; a reward cannot be negative
  const Group g = {1, 1, 0, 0, 0, 0, 0, 0, 0, 0};
  const Distribution d = bootstrap_mean({{g}});
  const Interval ci = d.percentile();
  EXPECT_DOUBLE_EQ(d.estimate, 0.2);
  EXPECT_GE(ci.lo, 0.0);
  EXPECT_LE(ci.hi, 1.0);
  EXPECT_LT(ci.lo, 0.2);
  EXPECT_GT(ci.hi, 0.2);
  EXPECT_NEAR(ci.lo, 0.0, 1e-12);  // 10 draws of a 0.2 coin all miss with probability 0.107 > 0.025
  EXPECT_NEAR(ci.hi, 0.5, 0.101);
}

TEST(Stats, WithSeveralSeedsTheTrainingRunIsTheUnitOfReplication) {
  // Two training runs, one that always fails and one that always succeeds: 20 episodes in all, but
  // only two independent runs. The two-level interval must span what two runs can tell.
  const Group bad(10, 0.0), good(10, 1.0);
  const Interval nested = bootstrap_mean({{bad, good}}).percentile();
  Group pooled = bad;
  pooled.insert(pooled.end(), good.begin(), good.end());
  const Interval flat = bootstrap_mean({{pooled}}).percentile();
  EXPECT_DOUBLE_EQ(nested.lo, 0.0);
  EXPECT_DOUBLE_EQ(nested.hi, 1.0);
  EXPECT_GT(flat.lo, 0.25);  // treating the episodes as the unit pretends to know far more
  EXPECT_LT(flat.hi, 0.75);
}

TEST(Stats, NinetyFivePercentIntervalsCoverAboutNinetyFivePercent) {
  Rng rng(7);
  int covered = 0;
  const int trials = 300;
  for (int t = 0; t < trials; ++t) {
    const Group g = bernoulli(40, 0.7, rng);
    const Interval ci = bootstrap_mean({{g}}, 1000, 100 + t).percentile();
    covered += ci.lo <= 0.7 && 0.7 <= ci.hi;
  }
  // the percentile bootstrap undercovers slightly at n = 40; a 0.95 interval of 300 trials lies in
  // [0.92, 0.97] with probability 0.98 when its true coverage is 0.945
  EXPECT_GE(covered, static_cast<int>(0.90 * trials));
  EXPECT_LE(covered, static_cast<int>(0.985 * trials));
  int wilson_covered = 0;
  Rng rng2(8);
  for (int t = 0; t < trials; ++t) {
    const Group g = bernoulli(40, 0.7, rng2);
    int k = 0;
    for (double v : g) k += v > 0.5;
    const Interval ci = wilson(k, 40);
    wilson_covered += ci.lo <= 0.7 && 0.7 <= ci.hi;
  }
  EXPECT_GE(wilson_covered, static_cast<int>(0.91 * trials));
}

TEST(Stats, PairingTheEpisodesNarrowsTheIntervalOfADifference) {
  // Two methods on the same 30 scenes: the scene explains most of the reward, the method adds 0.1.
  Rng rng(3);
  Group a, b, diff;
  for (int i = 0; i < 30; ++i) {
    const double scene = rng.uniform();
    a.push_back(std::min(1.0, scene + 0.1 + 0.02 * rng.normal()));
    b.push_back(scene);
    diff.push_back(a.back() - b.back());
  }
  const Distribution paired = bootstrap_mean({{diff}});
  const Distribution independent = bootstrap_difference({{a}}, {{b}});
  EXPECT_NEAR(paired.estimate, independent.estimate, 1e-12);
  const Interval p = paired.percentile(), u = independent.percentile();
  EXPECT_LT(p.hi - p.lo, 0.3 * (u.hi - u.lo));
  EXPECT_GT(p.lo, 0.0);  // the paired test sees the effect
  EXPECT_LT(u.lo, 0.0);  // the unpaired one cannot
  EXPECT_LT(paired.p_nonzero(), 0.001);
  EXPECT_GT(independent.p_nonzero(), 0.05);
}

TEST(Stats, IdenticalRunsDifferByNothingAndAreNeverSignificant) {
  const Group same = {0.2, 0.9, 0.4, 1.0};
  Group zero(4, 0.0);
  const Distribution d = bootstrap_mean({{zero}});
  EXPECT_EQ(d.p_nonzero(), 1.0);
  const Distribution u = bootstrap_difference({{same}}, {{same}});
  EXPECT_EQ(u.estimate, 0.0);
  EXPECT_GT(u.p_nonzero(), 0.5);
}

TEST(Stats, OneSidedPValuesTestTheStatedSide) {
  const Distribution d = bootstrap_mean({{Group(20, 0.9)}, {Group{0.8, 0.85, 0.9, 0.95, 1.0}}});
  EXPECT_NEAR(d.estimate, 0.9, 1e-12);  // the mean of two strata, each weighted alike
  EXPECT_LT(d.p_above(0.6), 0.001);
  EXPECT_GT(d.p_below(0.6), 0.999);
}

TEST(Stats, BootstrapIsDeterministicAndIgnoresEmptyParts) {
  const Sample s = {{{0.1, 0.5, 0.9}, {}}, {}, {{1.0, 0.0}}};
  const Distribution a = bootstrap_mean(s), b = bootstrap_mean(s);
  EXPECT_EQ(a.draws, b.draws);
  EXPECT_DOUBLE_EQ(a.estimate, (0.5 + 0.5) / 2);
  EXPECT_TRUE(bootstrap_mean({{}, {{}}}).draws.empty());
}

TEST(Stats, ProbabilityOfImprovementCountsWinsAndHalfTies) {
  EXPECT_DOUBLE_EQ(probability_of_improvement({{2, 3}}, {{0, 1}}), 1.0);
  EXPECT_DOUBLE_EQ(probability_of_improvement({{1, 1}}, {{1, 1}}), 0.5);
  EXPECT_DOUBLE_EQ(probability_of_improvement({{1, 2}}, {{1.5}}), 0.5);
  // averaged over strata, not pooled: a stratum with many runs weighs as much as one with few
  EXPECT_DOUBLE_EQ(probability_of_improvement({{1}, {0, 0, 0}}, {{0}, {1, 1, 1}}), 0.5);
  const Distribution d = bootstrap_probability_of_improvement({{0.9, 0.8, 1.0}, {0.7, 0.9}}, {{0.1, 0.3}, {0.2}});
  EXPECT_DOUBLE_EQ(d.estimate, 1.0);
  EXPECT_DOUBLE_EQ(d.percentile().lo, 1.0);
}

TEST(Stats, StratifiedIqmIntervalContainsItsEstimate) {
  const Distribution d = bootstrap_iqm({{0.1, 0.2, 0.3, 0.9}, {0.5, 0.6, 0.7, 0.8}});
  EXPECT_DOUBLE_EQ(d.estimate, iqm({0.1, 0.2, 0.3, 0.9, 0.5, 0.6, 0.7, 0.8}));
  const Interval ci = d.percentile();
  EXPECT_LE(ci.lo, d.estimate);
  EXPECT_GE(ci.hi, d.estimate);
  EXPECT_GE(ci.lo, 0.1);
  EXPECT_LE(ci.hi, 0.9);
}

TEST(Stats, HolmAdjustsStepDownAndKeepsTheInputOrder) {
  // sorted: 0.005 x 4 = 0.02, 0.01 x 3 = 0.03, 0.03 x 2 = 0.06, 0.04 x 1 = 0.04 -> raised to 0.06
  const std::vector<double> adjusted = holm({0.01, 0.04, 0.03, 0.005});
  ASSERT_EQ(adjusted.size(), 4u);
  EXPECT_NEAR(adjusted[0], 0.03, 1e-12);
  EXPECT_NEAR(adjusted[1], 0.06, 1e-12);
  EXPECT_NEAR(adjusted[2], 0.06, 1e-12);
  EXPECT_NEAR(adjusted[3], 0.02, 1e-12);
  EXPECT_EQ(holm({0.6, 0.9})[1], 1.0);  // capped at 1
  EXPECT_TRUE(holm({}).empty());
}
