// The ranking of noisy crawl speeds that paper_checks crawl --seeds reports (bench/seed_scatter.h).
#include <gtest/gtest.h>

#include "bench/seed_scatter.h"

namespace metachron::paper {
namespace {

TEST(SeedScatter, MeanAndSampleDeviation) {
  const Scatter s = scatter({1.0, 2.0, 3.0, 6.0});
  EXPECT_EQ(s.n, 4);
  EXPECT_DOUBLE_EQ(s.mean, 3.0);
  EXPECT_DOUBLE_EQ(s.sd, std::sqrt(14.0 / 3.0));  // (4 + 1 + 0 + 9) / (n - 1)
  EXPECT_DOUBLE_EQ(s.se(), std::sqrt(14.0 / 3.0) / 2.0);
  const Scatter one = scatter({1.5});
  EXPECT_EQ(one.n, 1);
  EXPECT_DOUBLE_EQ(one.mean, 1.5);
  EXPECT_TRUE(std::isnan(one.sd));
  EXPECT_TRUE(std::isnan(one.se()));
}

TEST(SeedScatter, FasterOnlyBeyondTheStandardErrorsAsked) {
  // Each side: sd 0.0707, standard error 0.05; the gap's standard error is sqrt(2) * 0.05, so a
  // gap of 0.10 is 1.414 standard errors: within 2 of them, beyond 1.4.
  const Scatter a = scatter({1.15, 1.25}), b = scatter({1.05, 1.15});
  const Ranking r = rank(a, b);
  EXPECT_NEAR(r.gap, 0.10, 1e-12);
  EXPECT_NEAR(r.se, 0.05 * std::sqrt(2.0), 1e-12);
  EXPECT_EQ(r.verdict, Ranking::kWithinScatter);
  EXPECT_EQ(rank(a, b, 1.5).verdict, Ranking::kWithinScatter);
  EXPECT_EQ(rank(a, b, 1.4).verdict, Ranking::kFaster);
  EXPECT_EQ(rank(b, a, 1.4).verdict, Ranking::kSlower);
}

TEST(SeedScatter, SpeedIsTheMagnitudeWhicheverTheDirection) {
  // A symplectic robot crawling -1.3 mm per cycle is faster than an antiplectic one at +1.1.
  const Scatter anti = scatter({1.10, 1.12, 1.08}), sym = scatter({-1.30, -1.28, -1.32});
  EXPECT_EQ(rank(anti, sym).verdict, Ranking::kSlower);
  EXPECT_EQ(rank(sym, anti).verdict, Ranking::kFaster);
}

TEST(SeedScatter, OneRunComparesPlainlyAndSaysSo) {
  const Ranking r = rank(scatter({1.10}), scatter({1.20, 1.30}));
  EXPECT_FALSE(r.scatter_measured());
  EXPECT_EQ(r.verdict, Ranking::kSlower);
  EXPECT_EQ(rank(scatter({1.3}), scatter({1.2})).verdict, Ranking::kFaster);
}

}  // namespace
}  // namespace metachron::paper
