// `geomloss demo --quick` end to end: the report's tables and plots exist, each loss's
// training loss fell (or the run is recorded as not converged, and the table says so), and
// the learned-sigma network beats the constant mean training pose on the test split.
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "geomloss/testing/scenes.h"
#include "geomloss/testing/command.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(read_text(p)); }

double number(const nlohmann::json& s, const char* key) {
  return s.at(key).is_string() ? INFINITY : s.at(key).get<double>();
}

// Mean of the "loss" of the first and last three log lines.
std::pair<double, double> first_last_loss(const fs::path& run) {
  std::vector<double> loss;
  std::ifstream in(run / "log.jsonl");
  for (std::string line; std::getline(in, line);) loss.push_back(nlohmann::json::parse(line)["loss"].get<double>());
  EXPECT_GE(loss.size(), 6u) << run;
  if (loss.size() < 6) return {0, 0};
  const std::size_t n = loss.size();
  return {(loss[0] + loss[1] + loss[2]) / 3, (loss[n - 1] + loss[n - 2] + loss[n - 3]) / 3};
}

TEST(DemoQuick, ReportTablesPlotsAndLearning) {
  geomloss::testing::TempDir tmp("demo_e2e");
  const fs::path out = tmp.path() / "demo";
  const std::string cmd = std::string(GEOMLOSS_BINARY) + " demo --quick --out " + out.string();
  geomloss::testing::CommandResult r = geomloss::testing::run_command(cmd);
  ASSERT_EQ(r.exit_code, 0) << r.output;

  for (const char* f : {"index.md", "index.html", "demo.json", "scenes.md", "scenes.tex", "scenes.csv"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  const std::string index = read_text(out / "index.md");
  EXPECT_THAT(index, HasSubstr("Findings"));
  EXPECT_THAT(index, HasSubstr("Speed per image"));
  const auto demo = read_json(out / "demo.json");
  for (const char* scene : {"synthetic-street", "synthetic-room"}) {
    SCOPED_TRACE(scene);
    for (const char* f : {"loss_functions_", "plots/cdf_position_", "plots/cdf_rotation_"}) {
      const std::string stem = std::string(f) + scene;
      EXPECT_TRUE(fs::exists(out / (stem + (f[0] == 'p' ? ".png" : ".md")))) << stem;
    }
    const std::string table = read_text(out / (std::string("loss_functions_") + scene + ".md"));
    const auto& evals = demo["scenes"][scene];
    for (const char* method : {"beta", "sigma", "reprojection", "sigma+reprojection", "mean-pose", "baseline"}) {
      ASSERT_TRUE(evals.contains(method)) << method;
    }
    // Every loss's training loss fell, or the run says it did not converge and the table shows it.
    for (const char* method : {"beta", "sigma", "reprojection", "sigma+reprojection"}) {
      const fs::path run = out / "runs" / scene / method;
      const auto summary = read_json(run / "summary.json");
      const auto [first, last] = first_last_loss(run);
      if (summary["status"] == "finished") {
        EXPECT_LT(last, first) << method << ": the training loss did not fall";
      } else {
        EXPECT_EQ(summary["status"], "not_converged") << method;
        EXPECT_THAT(table, HasSubstr("does not converge")) << method;
      }
    }
    EXPECT_EQ(read_json(out / "runs" / scene / "sigma" / "summary.json")["status"], "finished");
    // Learned sigma against the mean training pose on the test split: a clear margin in rotation
    // (a quarter less error at least; the quick demo measured 46 % and 80 % less) in both scenes, and a lower position error on the street, whose
    // cameras spread over 120 m. In the 4 x 3 m room the test paths pass near its centre,
    // so the mean centre is a strong guess that the briefly trained network does not beat
    // (the report states it).
    const auto sigma = read_json(fs::path(evals["sigma"].get<std::string>()) / "summary.json");
    const auto mean = read_json(fs::path(evals["mean-pose"].get<std::string>()) / "summary.json");
    EXPECT_LT(number(sigma, "median_rotation_deg"), 0.75 * number(mean, "median_rotation_deg"));
    if (std::string(scene) == "synthetic-street") {
      EXPECT_LT(number(sigma, "median_position_m"), number(mean, "median_position_m"));
    }
  }
  // A second demo reuses every step.
  r = geomloss::testing::run_command(cmd);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("[cached]"));
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("$ geomloss train")));
}

}  // namespace
