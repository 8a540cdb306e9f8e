// The statistics behind a sentence "A beats B": the Wilcoxon signed-rank test on paired
// per-image errors, and the rule over seeds the reports apply (docs/reproducing.md, "How a
// comparison earns a sentence").
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace geomloss::experiments {

// Wilcoxon's signed-rank test of paired differences d_i = b_i - a_i (positive: a is smaller,
// i.e. better), one-sided for "a is smaller". Zero differences are dropped (Wilcoxon's
// convention); tied |d| get their mean rank. The p-value is exact (the distribution of W+
// over all 2^n sign patterns of the ranks, ties included) for n <= kExactLimit, else the
// normal approximation with the tie correction of the variance and a continuity correction.
struct SignedRankTest {
  std::size_t n = 0;        // non-zero differences used
  double w_plus = 0;        // sum of the ranks of the positive differences
  double p_one_sided = 1;   // P(W+ >= observed) under "no difference"
  bool exact = true;
};
inline constexpr std::size_t kExactLimit = 40;

// std::invalid_argument when the lengths differ or a value is NaN. Infinite errors (failed
// images) take part: inf - finite is +inf (the largest |d|), inf - inf is dropped as a tie.
SignedRankTest signed_rank_test(const std::vector<double>& a, const std::vector<double>& b);

// The rule for "A beats B" in one error (position, rotation or reprojection) over seeds: with 6 or more
// seeds, A's median error is smaller on every seed; with fewer, the signed-rank test on the
// per-image errors favours A at p < 0.05 within every seed AND A's median error is the smaller
// on every seed (the test alone weighs B's large failures and could say "A beats B" beside a
// table where B's medians are smaller). Each seed's a[i], b[i] are the
// per-image errors of that seed's two runs on the same images, in the same order.
struct SeedComparison {
  enum class Verdict { kABetter, kBBetter, kNoClearDifference };
  Verdict verdict = Verdict::kNoClearDifference;
  std::size_t seeds = 0;
  std::string test;         // what was applied, for the report
  std::vector<double> p;    // per seed (the fewer-than-6 rule), for A and for B better
  std::vector<double> p_reverse;
  std::vector<double> median_a, median_b;  // per seed (both rules)
};
inline constexpr std::size_t kSeedsForSignRule = 6;
inline constexpr double kSignificance = 0.05;

SeedComparison compare_over_seeds(const std::vector<std::vector<double>>& a_per_seed,
                                  const std::vector<std::vector<double>>& b_per_seed);

// "A beats B in position (...)" / "no clear difference over n seeds (...)" for a report.
std::string describe(const SeedComparison& c, const std::string& a, const std::string& b, const std::string& what);

}  // namespace geomloss::experiments
