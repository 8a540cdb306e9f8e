// `geomloss demo --quick` end to end: the report opens with the headline tables (methods x
// scenes, ranges over seeds) and puts the steps last, folded; its paths are relative; every
// finding obeys the rule over seeds, checked against a signed-rank test computed here from the
// per-image errors; every trained method ran on every seed; a second run reuses every step.
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "geomloss/testing/command.h"
#include "geomloss/testing/files.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(read_text(p)); }

// image -> error, from an evaluation directory's per_image.csv (column by its header name).
std::map<std::string, double> per_image_errors(const fs::path& eval_dir, const std::string& column) {
  std::ifstream in(eval_dir / "per_image.csv");
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  for (std::stringstream ss(line); std::getline(ss, line, ',');) header.push_back(line);
  const auto col = std::find(header.begin(), header.end(), column) - header.begin();
  EXPECT_LT(col, static_cast<long>(header.size())) << eval_dir << ": no column " << column;
  std::map<std::string, double> errors;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    for (std::stringstream ss(line); std::getline(ss, line, ',');) cells.push_back(line);
    errors[cells.at(0)] = std::stod(cells.at(col));
  }
  return errors;
}

// One-sided p of "a smaller than b" by the normal approximation of Wilcoxon's signed-rank
// statistic (mean ranks for ties, zero differences dropped, continuity correction): a second,
// independent computation to hold the report's exact test against.
double signed_rank_p_normal(const std::map<std::string, double>& a, const std::map<std::string, double>& b) {
  std::vector<double> d;
  for (const auto& [image, ea] : a) {
    const double diff = b.at(image) - ea;
    if (diff != 0 && !std::isnan(diff)) d.push_back(diff);
  }
  const std::size_t n = d.size();
  if (n == 0) return 1;
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) { return std::abs(d[i]) < std::abs(d[j]); });
  double w_plus = 0, tie_term = 0;
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i;
    while (j + 1 < n && std::abs(d[order[j + 1]]) == std::abs(d[order[i]])) ++j;
    const double rank = (i + j + 2) / 2.0;
    const double t = static_cast<double>(j - i + 1);
    tie_term += t * t * t - t;
    for (std::size_t k = i; k <= j; ++k) w_plus += d[order[k]] > 0 ? rank : 0;
    i = j + 1;
  }
  const double mean = n * (n + 1) / 4.0;
  const double var = n * (n + 1) * (2 * n + 1) / 24.0 - tie_term / 48.0;
  const double z = (w_plus - mean - 0.5) / std::sqrt(var);
  return 0.5 * std::erfc(z / std::sqrt(2.0));
}

// The median of the values (mean of the middle two; +inf sorts last).
double median_of(const std::map<std::string, double>& errors) {
  std::vector<double> v;
  for (const auto& [image, e] : errors) v.push_back(e);
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : (v[m - 1] == v[m] ? v[m] : v[m - 1] + (v[m] - v[m - 1]) / 2);
}

TEST(DemoQuick, ReportStructureAndTheRuleOverSeeds) {
  geomloss::testing::TempDir tmp("demo_e2e");
  const fs::path out = tmp.path() / "demo";
  const std::string cmd = std::string(GEOMLOSS_BINARY) + " demo --quick --out " + out.string();
  geomloss::testing::CommandResult r = geomloss::testing::run_command(cmd);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("[1/")) << "progress counters";

  for (const char* f : {"index.md", "index.html", "experiment.json", "headline_errors.md", "headline_errors.csv",
                        "headline_accuracy.md"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  const auto record = read_json(out / "experiment.json");
  const std::vector<std::string> scenes = {"synthetic-street", "synthetic-room"};
  const std::vector<std::string> methods = {"mean-pose", "retrieval", "baseline", "beta", "sigma",
                                            "sigma-control", "reprojection", "sigma+reprojection"};
  ASSERT_EQ(record["seeds"].size(), 2u) << "two seeds in --quick";

  // The report opens with the answer and ends with the steps, folded; its paths are relative.
  const std::string index = read_text(out / "index.md");
  const std::string html = read_text(out / "index.html");
  const auto headline_at = index.find("Median position, rotation and reprojection error");
  const auto steps_at = index.find("Steps, commands and timings");
  ASSERT_NE(headline_at, std::string::npos);
  ASSERT_NE(steps_at, std::string::npos);
  EXPECT_LT(headline_at, index.find("Findings"));
  EXPECT_LT(index.find("Findings"), steps_at);
  EXPECT_LT(headline_at, index.find("$ geomloss")) << "no command line before the headline";
  EXPECT_THAT(html, HasSubstr("<details"));
  EXPECT_LT(html.find("<details"), html.find("Steps, commands and timings"));
  EXPECT_THAT(index, Not(HasSubstr(tmp.path().string())));
  EXPECT_THAT(html, Not(HasSubstr(tmp.path().string())));
  EXPECT_THAT(index, HasSubstr("nearest training camera"));
  EXPECT_THAT(index, HasSubstr("Schedules"));
  EXPECT_THAT(index, HasSubstr("Did the learned weighting learn"));

  // The headline table: one row per method, a cell per scene with the range over seeds.
  const std::string headline = read_text(out / "headline_errors.md");
  for (const std::string& scene : scenes) EXPECT_THAT(headline, HasSubstr(scene));
  for (const std::string& scene : scenes) {
    SCOPED_TRACE(scene);
    const auto& per_method = record["datasets"][scene]["methods"];
    for (const std::string& m : methods) {
      ASSERT_TRUE(per_method.contains(m)) << m;
      const auto& a = per_method[m];
      EXPECT_THAT(headline, HasSubstr(a["label"].get<std::string>()));
      const bool trained = m != "mean-pose" && m != "retrieval" && m != "baseline";
      EXPECT_EQ(a["per_seed"].size(), trained ? 2u : 1u) << m;
      EXPECT_LE(a["min_position_m"].get<double>(), a["median_position_m"].get<double>()) << m;
      EXPECT_LE(a["median_position_m"].get<double>(), a["max_position_m"].get<double>()) << m;
      // Every image of the synthetic scenes observes points: the reprojection error is a number
      // (or "inf", for the mean pose in the room, which looks away from most of them).
      EXPECT_TRUE(a["median_reprojection_px"].is_number() || a["median_reprojection_px"] == "inf") << m;
      for (const auto& s : a["per_seed"]) {
        const fs::path dir = out / s["eval_dir"].get<std::string>();
        EXPECT_TRUE(fs::exists(dir / "summary.json")) << dir;
        EXPECT_NEAR(read_json(dir / "summary.json")["median_position_m"].get<double>(),
                    s["median_position_m"].get<double>(), 1e-9);
      }
    }
  }

  // Every finding follows the rule, by a second computation from the per-image errors: with 2
  // seeds, "A beats B" needs the test to favour A and A's median to be the smaller, in every seed,
  // in position, rotation and reprojection error alike. Verdicts are checked where
  // the normal approximation is far from the threshold (the report's test is exact for n <= 40).
  ASSERT_FALSE(record["comparisons"].empty());
  std::size_t checked = 0;
  for (const auto& c : record["comparisons"]) {
    const std::string scene = c["dataset"], a = c["a"], b = c["b"], what = c["error"];
    SCOPED_TRACE(scene + ": " + a + " vs " + b + ", " + what);
    const std::string column = what == "position"   ? "position_error_m"
                               : what == "rotation" ? "rotation_error_deg"
                                                    : "reprojection_median_px";
    ASSERT_TRUE(what == "position" || what == "rotation" || what == "reprojection error") << what;
    const auto& sa = record["datasets"][scene]["methods"][a]["per_seed"];
    const auto& sb = record["datasets"][scene]["methods"][b]["per_seed"];
    const std::size_t seeds = std::max(sa.size(), sb.size());
    ASSERT_EQ(c["p"].size(), seeds);
    bool all_a = true, all_b = true, any_unclear_a = false, any_unclear_b = false;
    for (std::size_t s = 0; s < seeds; ++s) {
      const auto ea = per_image_errors(out / sa[sa.size() == 1 ? 0 : s]["eval_dir"].get<std::string>(), column);
      const auto eb = per_image_errors(out / sb[sb.size() == 1 ? 0 : s]["eval_dir"].get<std::string>(), column);
      ASSERT_EQ(ea.size(), eb.size());
      const double pa = signed_rank_p_normal(ea, eb), pb = signed_rank_p_normal(eb, ea);
      EXPECT_NEAR(c["p"][s].get<double>(), pa, 0.03);
      EXPECT_NEAR(c["p_reverse"][s].get<double>(), pb, 0.03);
      // With fewer than 6 seeds the test must agree with the medians within every seed.
      const double ma = median_of(ea), mb = median_of(eb);
      all_a = all_a && pa < 0.03 && ma < mb;
      all_b = all_b && pb < 0.03 && mb < ma;
      any_unclear_a = any_unclear_a || pa > 0.08 || ma >= mb;
      any_unclear_b = any_unclear_b || pb > 0.08 || mb >= ma;
    }
    const std::string verdict = c["verdict"];
    if (all_a) {
      EXPECT_EQ(verdict, a);
      ++checked;
    }
    if (all_b) {
      EXPECT_EQ(verdict, b);
      ++checked;
    }
    if (any_unclear_a && any_unclear_b) {
      EXPECT_EQ(verdict, "no clear difference");
      ++checked;
    }
    if (any_unclear_a) {
      EXPECT_NE(verdict, a);
    }
    if (any_unclear_b) {
      EXPECT_NE(verdict, b);
    }
  }
  EXPECT_GT(checked, 0u);
  for (const auto& f : record["findings"]) EXPECT_THAT(index, HasSubstr(f.get<std::string>().substr(0, 40)));

  // The learned weighting is checked for every sigma run and every seed.
  EXPECT_EQ(record["learned_weighting"].size(), scenes.size() * 2 /* sigma, control */ * 2 /* seeds */);

  // A second demo reuses every step.
  r = geomloss::testing::run_command(cmd);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("[cached]"));
  EXPECT_THAT(r.output, Not(HasSubstr("$ geomloss train")));
}

}  // namespace
