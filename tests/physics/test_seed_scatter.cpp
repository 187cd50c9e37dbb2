// The ranking of noisy crawl speeds that paper_checks crawl --seeds reports (validation/seed_scatter.h).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "validation/seed_scatter.h"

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

TEST(SeedScatter, StudentTailMatchesItsClosedForms) {
  for (double t : {0.0, 0.3, 1.0, 2.5, 7.0, 40.0}) {
    EXPECT_NEAR(student_t_tail(t, 1), 0.5 - std::atan(t) / std::numbers::pi, 1e-12) << t;  // Cauchy
    EXPECT_NEAR(student_t_tail(t, 2), 0.5 * (1 - t / std::sqrt(2 + t * t)), 1e-12) << t;
    EXPECT_NEAR(student_t_tail(-t, 3) + student_t_tail(t, 3), 1.0, 1e-12) << t;
  }
  EXPECT_NEAR(student_t_tail(2.228139, 10), 0.025, 1e-6);      // the tables' t(0.975, 10)
  EXPECT_NEAR(student_t_tail(12.7062, 1), 0.025, 1e-6);         // t(0.975, 1)
  EXPECT_NEAR(student_t_tail(1.959964, 1e8), 0.025, 1e-6);      // many dof: the normal's
  EXPECT_NEAR(student_t_tail(2.0, 10), 0.036694, 1e-6);
}

TEST(SeedScatter, FasterOnlyBelowTheOneSidedProbabilityAsked) {
  // Each side: sd 0.0707, standard error 0.05; the gap's standard error is sqrt(2) * 0.05, so a
  // gap of 0.10 is t = 1.414 with 2 degrees of freedom: one-sided p = (1 - 1.414 / 2) / 2 = 0.146.
  const Scatter a = scatter({1.15, 1.25}), b = scatter({1.05, 1.15});
  const Ranking r = rank(a, b);
  EXPECT_NEAR(r.gap, 0.10, 1e-12);
  EXPECT_NEAR(r.se, 0.05 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(r.dof, 2.0, 1e-12);
  EXPECT_NEAR(r.p, 0.5 * (1 - std::sqrt(2.0) / 2), 1e-12);
  EXPECT_EQ(r.verdict, Ranking::kWithinScatter);
  EXPECT_EQ(rank(a, b, 0.14).verdict, Ranking::kWithinScatter);
  EXPECT_EQ(rank(a, b, 0.15).verdict, Ranking::kFaster);
  EXPECT_EQ(rank(b, a, 0.15).verdict, Ranking::kSlower);
}

TEST(SeedScatter, FewRunsNeedAWiderGapThanTwoStandardErrors) {
  // The same gap of 2.2 standard errors: decided with 30 runs a side, not with 2 (where the
  // standard errors themselves are guesses) nor with 5.
  auto side = [](int n, double mean) { return Scatter{n, mean, 0.1 * std::sqrt(double(n))}; };  // se 0.1
  const double gap = 2.2 * 0.1 * std::sqrt(2.0);
  EXPECT_EQ(rank(side(30, 1.0 + gap), side(30, 1.0)).verdict, Ranking::kFaster);
  EXPECT_EQ(rank(side(5, 1.0 + gap), side(5, 1.0)).verdict, Ranking::kWithinScatter);
  EXPECT_EQ(rank(side(2, 1.0 + gap), side(2, 1.0)).verdict, Ranking::kWithinScatter);
  const Ranking few = rank(side(2, 1.0 + gap), side(2, 1.0));
  EXPECT_NEAR(few.t(), 2.2, 1e-12);
  EXPECT_NEAR(few.dof, 2.0, 1e-12);
  EXPECT_GT(few.p, 0.05);
  // Unequal variances: the degrees of freedom follow the noisier side (Welch-Satterthwaite).
  const Ranking unequal = rank(Scatter{7, 1.204, 0.107}, Scatter{2, 0.847, 0.124});
  EXPECT_GT(unequal.dof, 1.0);
  EXPECT_LT(unequal.dof, 2.0);
}

TEST(SeedScatter, IdenticalRunsOnBothSidesDecideAnyGap) {
  const Ranking r = rank(scatter({1.2, 1.2}), scatter({1.1, 1.1}));
  EXPECT_TRUE(r.scatter_measured());
  EXPECT_EQ(r.verdict, Ranking::kFaster);
  EXPECT_EQ(rank(scatter({1.1, 1.1}), scatter({1.1, 1.1})).verdict, Ranking::kWithinScatter);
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

namespace metachron::paper {
namespace {
// Two-sided Welch test on the signed means (same_mean): equal samples, a textbook case (t = -1
// on 8 degrees of freedom: P(|T| > 1) = 0.3466), and too few runs.
TEST(SeedScatter, SameMeanIsAWelchTestOnTheSignedMeans) {
  const SameMean equal = same_mean(scatter({1, 2, 3}), scatter({1, 2, 3}));
  EXPECT_EQ(equal.gap, 0);
  EXPECT_NEAR(equal.p, 1.0, 1e-12);
  const SameMean r = same_mean(scatter({1, 2, 3, 4, 5}), scatter({2, 3, 4, 5, 6}));
  EXPECT_NEAR(r.gap, -1.0, 1e-12);
  EXPECT_NEAR(r.se, 1.0, 1e-12);
  EXPECT_NEAR(r.dof, 8.0, 1e-12);
  EXPECT_NEAR(r.p, 0.3466, 1e-4);
  const SameMean apart = same_mean(scatter({-1.0, -1.1, -0.9}), scatter({1.0, 1.1, 0.9}));
  EXPECT_LT(apart.p, 1e-4);  // opposite signs: |means| equal but the means are not
  EXPECT_TRUE(std::isnan(same_mean(scatter({1}), scatter({1, 2})).p));
}
// The Fig. 5b verdict: none without another preset (a ranking against nothing), PASS only when
// anti-6d beats every other preset beyond the scatter, and a subset says it is one.
TEST(SeedScatter, Anti6dFastestNeedsSomethingToBeat) {
  const Scatter fast{8, 1.20, 0.10}, slow{8, 0.85, 0.09}, close{8, 1.15, 0.10};
  EXPECT_FALSE(anti6d_fastest({{"crawl-anti-6d", fast}}).has_value());
  EXPECT_FALSE(anti6d_fastest({{"crawl-sym-6d", slow}, {"crawl-anti-10d", close}}).has_value());
  const auto two = anti6d_fastest({{"crawl-anti-6d", fast}, {"crawl-sym-6d", slow}});
  ASSERT_TRUE(two.has_value());
  EXPECT_TRUE(two->pass);
  EXPECT_NE(two->what.find("of the 2 presets run (not all seven)"), std::string::npos) << two->what;
  ASSERT_EQ(two->rankings.size(), 1u);
  EXPECT_EQ(two->rankings[0].first, "crawl-sym-6d");
  const auto undecided = anti6d_fastest({{"crawl-anti-6d", fast}, {"crawl-sym-6d", slow}, {"crawl-anti-10d", close}});
  ASSERT_TRUE(undecided.has_value());
  EXPECT_FALSE(undecided->pass);
  EXPECT_NE(undecided->what.find("not told apart from crawl-anti-10d"), std::string::npos) << undecided->what;
  std::map<std::string, Scatter> seven;
  for (const char* name : {"crawl-anti-0d", "crawl-anti-10d", "crawl-anti-20d", "crawl-sym-6d", "crawl-sym-10d",
                           "crawl-sym-20d"})
    seven[name] = slow;
  seven["crawl-anti-6d"] = fast;
  const auto all = anti6d_fastest(seven);
  ASSERT_TRUE(all.has_value());
  EXPECT_TRUE(all->pass);
  EXPECT_EQ(all->what.find("not all seven"), std::string::npos) << all->what;
  EXPECT_EQ(all->rankings.size(), 6u);
}

}  // namespace
}  // namespace metachron::paper
