// Seeds and streams are fixed functions of their inputs (docs/design/tasks.md 2.6).
#include <gtest/gtest.h>

#include <set>

#include "equivbench/random.h"

using namespace equivbench;

TEST(Random, Fnv1aMatchesPublishedVectors) {
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(fnv1a64("foobar"), 0x85944171f73967e8ULL);
}

TEST(Random, SplitMix64MatchesTheReferenceSequence) {
  // reference: the first output of SplitMix64 seeded with 0 is splitmix64(0)
  EXPECT_EQ(splitmix64(0), 0xe220a8397b1dcdafULL);
}

TEST(Random, EpisodeSeedsDependOnEveryPartAndNothingElse) {
  const uint64_t a = episode_seed(0, "cloth_fold", "eval", "rot", "3");
  EXPECT_EQ(a, episode_seed(0, "cloth_fold", "eval", "rot", "3"));
  std::set<uint64_t> seen = {a,
                             episode_seed(1, "cloth_fold", "eval", "rot", "3"),
                             episode_seed(0, "box_close", "eval", "rot", "3"),
                             episode_seed(0, "cloth_fold", "demo", "rot", "3"),
                             episode_seed(0, "cloth_fold", "eval", "scale", "3"),
                             episode_seed(0, "cloth_fold", "eval", "rot", "4")};
  EXPECT_EQ(seen.size(), 6u);
  EXPECT_EQ(a, splitmix64(fnv1a64("0/cloth_fold/eval/rot/3")));
}

TEST(Random, StreamsAreIndependentAndReproducible) {
  Rng a(42, "scene"), b(42, "scene"), c(42, "points");
  for (int i = 0; i < 100; ++i) {
    const double x = a.uniform();
    EXPECT_EQ(x, b.uniform());
    EXPECT_GE(x, 0.0);
    EXPECT_LT(x, 1.0);
  }
  EXPECT_NE(Rng(42, "scene").next(), c.next());
}

TEST(Random, NormalHasUnitMomentsAndUniformIntegersStayInRange) {
  Rng r(7, "noise");
  double sum = 0, sq = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal();
    sum += x;
    sq += x * x;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sq / n, 1.0, 0.02);
  for (int i = 0; i < 1000; ++i) EXPECT_LT(r.below(7), 7u);
}
