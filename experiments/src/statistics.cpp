#include "geomloss/experiments/statistics.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include <fmt/format.h>

namespace geomloss::experiments {
namespace {

// The ranks (1-based, ties averaged) of the values, in their order.
std::vector<double> ranks_of(const std::vector<double>& v) {
  std::vector<std::size_t> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) { return v[i] < v[j]; });
  std::vector<double> rank(v.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    const double mean_rank = (static_cast<double>(i) + static_cast<double>(j)) / 2 + 1;
    for (std::size_t k = i; k <= j; ++k) rank[order[k]] = mean_rank;
    i = j + 1;
  }
  return rank;
}

// P(W+ >= w) when each rank carries a + sign with probability 1/2: ranks doubled to
// integers (mean ranks of ties are multiples of 0.5), then a subset-sum count.
double exact_upper_tail(const std::vector<double>& ranks, double w) {
  std::vector<long long> twice;
  long long total = 0;
  for (double r : ranks) {
    twice.push_back(std::llround(2 * r));
    total += twice.back();
  }
  std::vector<double> count(static_cast<std::size_t>(total) + 1, 0.0);
  count[0] = 1;
  for (long long r : twice) {
    for (long long s = total; s >= r; --s) count[static_cast<std::size_t>(s)] += count[static_cast<std::size_t>(s - r)];
  }
  const long long target = std::llround(2 * w);
  double tail = 0;
  for (long long s = target; s <= total; ++s) tail += count[static_cast<std::size_t>(s)];
  return tail / std::ldexp(1.0, static_cast<int>(ranks.size()));
}

}  // namespace

SignedRankTest signed_rank_test(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) {
    throw std::invalid_argument(fmt::format("signed_rank_test: {} and {} values are not pairs", a.size(), b.size()));
  }
  std::vector<double> magnitude;
  std::vector<bool> positive;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(a[i]) || std::isnan(b[i])) throw std::invalid_argument("signed_rank_test: NaN error");
    if (a[i] == b[i]) continue;  // also inf == inf
    const double d = b[i] - a[i];
    magnitude.push_back(std::abs(d));
    positive.push_back(d > 0);
  }
  SignedRankTest t;
  t.n = magnitude.size();
  if (t.n == 0) return t;
  const std::vector<double> rank = ranks_of(magnitude);
  for (std::size_t i = 0; i < t.n; ++i) {
    if (positive[i]) t.w_plus += rank[i];
  }
  if (t.n <= kExactLimit) {
    t.p_one_sided = exact_upper_tail(rank, t.w_plus);
    t.exact = true;
    return t;
  }
  const double n = static_cast<double>(t.n);
  double tie_term = 0;  // sum over tie groups of (t^3 - t) / 48
  std::vector<double> sorted = rank;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t i = 0; i < sorted.size();) {
    std::size_t j = i;
    while (j + 1 < sorted.size() && sorted[j + 1] == sorted[i]) ++j;
    const double g = static_cast<double>(j - i + 1);
    tie_term += (g * g * g - g) / 48;
    i = j + 1;
  }
  const double mean = n * (n + 1) / 4;
  const double sd = std::sqrt(n * (n + 1) * (2 * n + 1) / 24 - tie_term);
  const double z = (t.w_plus - 0.5 - mean) / sd;
  t.p_one_sided = 0.5 * std::erfc(z / std::sqrt(2.0));
  t.exact = false;
  return t;
}

SeedComparison compare_over_seeds(const std::vector<std::vector<double>>& a_per_seed,
                                  const std::vector<std::vector<double>>& b_per_seed) {
  if (a_per_seed.size() != b_per_seed.size() || a_per_seed.empty()) {
    throw std::invalid_argument("compare_over_seeds: both methods need the same, non-zero number of seeds");
  }
  SeedComparison c;
  c.seeds = a_per_seed.size();
  auto median = [](std::vector<double> v) {
    if (v.empty()) throw std::invalid_argument("compare_over_seeds: a seed has no images");
    std::sort(v.begin(), v.end());
    const std::size_t m = v.size() / 2;
    return v.size() % 2 ? v[m] : (v[m - 1] + v[m]) / 2;
  };
  if (c.seeds >= kSeedsForSignRule) {
    c.test = fmt::format("the rule: a smaller median error on every one of {} seeds", c.seeds);
    bool a_all = true, b_all = true;
    for (std::size_t s = 0; s < c.seeds; ++s) {
      const double ma = median(a_per_seed[s]), mb = median(b_per_seed[s]);
      c.median_a.push_back(ma);
      c.median_b.push_back(mb);
      a_all = a_all && ma < mb;
      b_all = b_all && mb < ma;
    }
    c.verdict = a_all ? SeedComparison::Verdict::kABetter
                      : b_all ? SeedComparison::Verdict::kBBetter : SeedComparison::Verdict::kNoClearDifference;
    return c;
  }
  // The test alone could favour A while B has the smaller median on every seed (it weighs B's
  // large failures), and a sentence must not contradict the table: the medians must agree too.
  c.test = fmt::format("Wilcoxon signed-rank test on the per-image errors, one-sided p < {:g}, and a smaller "
                       "median error, within each of {} seeds",
                       kSignificance, c.seeds);
  bool a_all = true, b_all = true;
  for (std::size_t s = 0; s < c.seeds; ++s) {
    const SignedRankTest ab = signed_rank_test(a_per_seed[s], b_per_seed[s]);
    const SignedRankTest ba = signed_rank_test(b_per_seed[s], a_per_seed[s]);
    const double ma = median(a_per_seed[s]), mb = median(b_per_seed[s]);
    c.p.push_back(ab.p_one_sided);
    c.p_reverse.push_back(ba.p_one_sided);
    c.median_a.push_back(ma);
    c.median_b.push_back(mb);
    a_all = a_all && ab.p_one_sided < kSignificance && ma < mb;
    b_all = b_all && ba.p_one_sided < kSignificance && mb < ma;
  }
  c.verdict = a_all ? SeedComparison::Verdict::kABetter
                    : b_all ? SeedComparison::Verdict::kBBetter : SeedComparison::Verdict::kNoClearDifference;
  return c;
}

std::string describe(const SeedComparison& c, const std::string& a, const std::string& b, const std::string& what) {
  auto p_list = [](const std::vector<double>& p) {
    std::string s;
    for (double v : p) s += (s.empty() ? "" : ", ") + fmt::format("{:.2g}", v);
    return s;
  };
  // The rule applied, then what it saw: the per-seed p-values or medians.
  std::string detail = c.test;
  if (!c.p.empty()) detail += "; p = " + p_list(c.p) + " for " + a + ", " + p_list(c.p_reverse) + " for " + b;
  if (!c.median_a.empty()) {
    detail += "; medians " + p_list(c.median_a) + " for " + a + ", " + p_list(c.median_b) + " for " + b;
  }
  switch (c.verdict) {
    case SeedComparison::Verdict::kABetter: return fmt::format("{} beats {} in {} ({})", a, b, what, detail);
    case SeedComparison::Verdict::kBBetter: return fmt::format("{} beats {} in {} ({})", b, a, what, detail);
    case SeedComparison::Verdict::kNoClearDifference: break;
  }
  return fmt::format("no clear difference between {} and {} in {} over {} seeds ({})", a, b, what, c.seeds, detail);
}

}  // namespace geomloss::experiments
