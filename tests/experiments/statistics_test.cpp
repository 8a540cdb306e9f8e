// The Wilcoxon signed-rank test and the rule over seeds against hand-computed values.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "geomloss/experiments/statistics.h"

namespace geomloss::experiments {
namespace {

// a is better (smaller) by the given differences d = b - a.
SignedRankTest test_of(const std::vector<double>& d) {
  std::vector<double> a(d.size(), 10.0), b;
  for (double v : d) b.push_back(10.0 + v);
  return signed_rank_test(a, b);
}

TEST(experiments_statistics, ExactTailsByHand) {
  // All n differences favour a: W+ = n(n+1)/2, reached by 1 of the 2^n sign patterns.
  EXPECT_DOUBLE_EQ(test_of({1, 2, 3, 4}).p_one_sided, 1.0 / 16);
  EXPECT_DOUBLE_EQ(test_of({1, 2, 3, 4, 5}).p_one_sided, 1.0 / 32);
  EXPECT_DOUBLE_EQ(test_of({1, 2, 3, 4, 5, 6}).p_one_sided, 1.0 / 64);
  // d = {1, 2, -3}: ranks 1, 2, 3, W+ = 3. The 8 patterns give W+ = 0, 1, 2, 3, 3, 4, 5, 6,
  // so P(W+ >= 3) = 5 / 8.
  const SignedRankTest t = test_of({1, 2, -3});
  EXPECT_EQ(t.n, 3u);
  EXPECT_DOUBLE_EQ(t.w_plus, 3);
  EXPECT_DOUBLE_EQ(t.p_one_sided, 5.0 / 8);
  EXPECT_TRUE(t.exact);
}

TEST(experiments_statistics, TiesZerosAndFailedImages) {
  // |d| = 1, 1, 2: mean ranks 1.5, 1.5, 3; all positive, W+ = 6 = the maximum: p = 1/8.
  const SignedRankTest ties = test_of({1, 1, 2});
  EXPECT_DOUBLE_EQ(ties.w_plus, 6);
  EXPECT_DOUBLE_EQ(ties.p_one_sided, 1.0 / 8);
  // Ties of opposite sign: d = {1, -1}: ranks 1.5 each, W+ = 1.5; patterns give 0, 1.5, 1.5, 3.
  EXPECT_DOUBLE_EQ(test_of({1, -1}).p_one_sided, 3.0 / 4);
  // Zero differences are dropped.
  const SignedRankTest zeros = test_of({0, 0, 1, 2, 3, 4});
  EXPECT_EQ(zeros.n, 4u);
  EXPECT_DOUBLE_EQ(zeros.p_one_sided, 1.0 / 16);
  // A failed image (inf) of b against a finite a is the largest difference; inf on both sides a tie.
  const double inf = std::numeric_limits<double>::infinity();
  const SignedRankTest failed = signed_rank_test({1, 1, 1, inf}, {2, 3, 4, inf});
  EXPECT_EQ(failed.n, 3u);
  EXPECT_DOUBLE_EQ(failed.p_one_sided, 1.0 / 8);
  EXPECT_THROW(signed_rank_test({1, 2}, {1}), std::invalid_argument);
  EXPECT_THROW(signed_rank_test({std::nan("")}, {1}), std::invalid_argument);
}

TEST(experiments_statistics, NormalApproximationForManyPairs) {
  // 50 differences d_i = i, all positive: z is about 6.1, p far below 1e-6; one sign flipped on
  // the smallest changes W+ by 1 only.
  std::vector<double> d;
  for (int i = 1; i <= 50; ++i) d.push_back(i);
  const SignedRankTest t = test_of(d);
  EXPECT_FALSE(t.exact);
  EXPECT_DOUBLE_EQ(t.w_plus, 1275);
  EXPECT_LT(t.p_one_sided, 1e-6);
  // Half the signs flipped alternately: W+ near its mean n(n+1)/4 = 637.5, p near 1/2.
  for (int i = 0; i < 50; i += 2) d[i] = -d[i];
  const SignedRankTest half = test_of(d);
  EXPECT_NEAR(half.p_one_sided, 0.5, 0.1);
}

TEST(experiments_statistics, TheRuleOverSeeds) {
  // Fewer than 6 seeds: the paired test within every seed. Six images a better by 1..6 each:
  // p = 1/64 per seed, so a beats b; with one seed of four images (p = 1/16) it does not.
  const std::vector<double> a6 = {1, 1, 1, 1, 1, 1}, b6 = {2, 3, 4, 5, 6, 7};
  SeedComparison c = compare_over_seeds({a6, a6, a6}, {b6, b6, b6});
  EXPECT_EQ(c.verdict, SeedComparison::Verdict::kABetter);
  ASSERT_EQ(c.p.size(), 3u);
  EXPECT_DOUBLE_EQ(c.p[0], 1.0 / 64);
  const std::vector<double> a4 = {1, 1, 1, 1}, b4 = {2, 3, 4, 5};
  c = compare_over_seeds({a6, a4, a6}, {b6, b4, b6});
  EXPECT_EQ(c.verdict, SeedComparison::Verdict::kNoClearDifference);
  EXPECT_DOUBLE_EQ(c.p[1], 1.0 / 16);
  // b better within every seed: the reverse verdict.
  c = compare_over_seeds({b6, b6}, {a6, a6});
  EXPECT_EQ(c.verdict, SeedComparison::Verdict::kBBetter);
  // 6 or more seeds: smaller median error on every seed, however close.
  std::vector<std::vector<double>> a(6, {1.0, 2.0, 3.0}), b(6, {1.0, 2.1, 3.0});
  c = compare_over_seeds(a, b);
  EXPECT_EQ(c.verdict, SeedComparison::Verdict::kABetter);
  EXPECT_TRUE(c.p.empty());
  b[4] = {1.0, 1.9, 3.0};  // one seed the other way
  EXPECT_EQ(compare_over_seeds(a, b).verdict, SeedComparison::Verdict::kNoClearDifference);
  EXPECT_THROW(compare_over_seeds({a6}, {b6, b6}), std::invalid_argument);
}

TEST(experiments_statistics, FewSeedsTheTestAndTheMediansMustAgree) {
  // Retrieval against sigma in the street: retrieval (b) is 1 better on 16 of 30 images and 90
  // worse on 14 (it picks a view of another stretch). The signed-rank test favours a (W+ = 17 +
  // ... + 30 = 329 of 465; p about 0.02), yet b's median (9) is the smaller on every seed, so the
  // sentence must not say that a beats b.
  std::vector<double> a(30, 10.0), b(16, 9.0);
  b.insert(b.end(), 14, 100.0);
  const SignedRankTest t = signed_rank_test(a, b);
  EXPECT_DOUBLE_EQ(t.w_plus, 329);
  ASSERT_LT(t.p_one_sided, kSignificance);
  const SeedComparison c = compare_over_seeds({a, a, a}, {b, b, b});
  EXPECT_EQ(c.verdict, SeedComparison::Verdict::kNoClearDifference);
  ASSERT_EQ(c.median_a.size(), 3u);
  EXPECT_DOUBLE_EQ(c.median_a[0], 10);
  EXPECT_DOUBLE_EQ(c.median_b[0], 9);
  const std::string s = describe(c, "sigma", "retrieval", "position");
  EXPECT_NE(s.find("no clear difference between sigma and retrieval in position over 3 seeds"), std::string::npos) << s;
  EXPECT_NE(s.find("medians 10, 10, 10 for sigma, 9, 9, 9 for retrieval"), std::string::npos) << s;
  // With the medians on its side too, the same test gives the verdict.
  std::vector<double> b_worse(16, 11.0);
  b_worse.insert(b_worse.end(), 14, 100.0);
  EXPECT_EQ(compare_over_seeds({a, a, a}, {b_worse, b_worse, b_worse}).verdict, SeedComparison::Verdict::kABetter);
}

TEST(experiments_statistics, Sentences) {
  const std::vector<double> a6 = {1, 1, 1, 1, 1, 1}, b6 = {2, 3, 4, 5, 6, 7};
  const std::string yes = describe(compare_over_seeds({a6, a6}, {b6, b6}), "sigma", "beta", "position");
  EXPECT_EQ(yes.rfind("sigma beats beta in position (Wilcoxon signed-rank test", 0), 0u) << yes;
  const std::string no = describe(compare_over_seeds({a6, b6}, {b6, a6}), "sigma", "beta", "rotation");
  EXPECT_EQ(no.rfind("no clear difference between sigma and beta in rotation over 2 seeds", 0), 0u) << no;
  // 6 seeds, one the other way: the sentence gives the rule and the medians it saw, by hand.
  std::vector<std::vector<double>> a(6, {1.0, 2.0, 3.0}), b(6, {1.0, 2.5, 3.0});
  b[4] = {1.0, 1.5, 3.0};
  EXPECT_EQ(describe(compare_over_seeds(a, b), "sigma", "beta", "rotation"),
            "no clear difference between sigma and beta in rotation over 6 seeds (the rule: a smaller median error "
            "on every one of 6 seeds; medians 2, 2, 2, 2, 2, 2 for sigma, 2.5, 2.5, 2.5, 2.5, 1.5, 2.5 for beta)");
}

}  // namespace
}  // namespace geomloss::experiments
