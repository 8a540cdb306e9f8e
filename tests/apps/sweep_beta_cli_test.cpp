// `geomloss sweep-beta`: one run and one evaluation per beta, the Figure 2 plot, and the
// cache (a second sweep with the same settings trains nothing).
#include <array>
#include <cstdio>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../trainers/trainer_test_support.h"
#include "geomloss/testing/command.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::pair<int, std::string> run(const std::string& args) {
  const auto r = geomloss::testing::run_command(std::string(GEOMLOSS_BINARY) + " " + args);
  return {r.exit_code, r.output};
}

TEST(SweepBetaCli, OneRunPerBetaAndThePlot) {
  geomloss::testing::TempDir tmp("sweep_beta");
  const fs::path data = tmp.path() / "data", out = tmp.path() / "sweep";
  geomloss::trainers::testing::write_small_street(data, 16, 4, 64, 48);
  // Train options beyond the usual ones reach every run as typed.
  const std::string args = "sweep-beta --data " + data.string() + " --out " + out.string() +
                           " --betas 100,1000 --iterations 4 --batch 4 --resize 40 --crop 32 --lr 1e-3 --device cpu"
                           " --workers 1 --seed 7 --norm l2 --log-every 2";
  auto [status, output] = run(args);
  ASSERT_EQ(status, 0) << output;
  for (const char* beta : {"100", "1000"}) {
    EXPECT_TRUE(fs::exists(out / "runs" / (std::string("beta-") + beta) / "checkpoints" / "final.pt")) << beta;
    std::ifstream summary(out / "evals" / (std::string("beta-") + beta) / "summary.json");
    const auto j = nlohmann::json::parse(summary);
    EXPECT_EQ(j["settings"]["beta"].get<double>(), std::stod(beta));
    EXPECT_EQ(j["count"], 4);
    std::ifstream settings(out / "runs" / (std::string("beta-") + beta) / "settings.json");
    const auto t = nlohmann::json::parse(settings);
    EXPECT_EQ(t["seed"], 7);
    EXPECT_EQ(t["workers"], 1);
    EXPECT_EQ(t["norm"], "l2");
    EXPECT_EQ(t["device"], "cpu");
    EXPECT_EQ(t["log_every"], 2);
  }
  // As typed, in train's order of options.
  EXPECT_THAT(output, HasSubstr("--loss beta --beta 100 --norm l2 --batch 4 --lr 1e-3 --iterations 4 --resize 40 "
                                "--crop 32 --workers 1 --device cpu --seed 7 --log-every 2\n"));
  EXPECT_GT(fs::file_size(out / "beta_sweep.png"), 1000u);
  EXPECT_TRUE(fs::exists(out / "beta_sweep.svg"));
  EXPECT_THAT(output, HasSubstr("1000"));
  std::tie(status, output) = run(args);
  ASSERT_EQ(status, 0) << output;
  EXPECT_THAT(output, HasSubstr("[cached] geomloss train"));
  EXPECT_THAT(output, ::testing::Not(HasSubstr("$ geomloss train")));
  std::tie(status, output) = run("sweep-beta --data " + data.string() + " --out " + out.string() +
                                 " --betas 100,-5 --iterations 4");
  EXPECT_NE(status, 0);
  EXPECT_THAT(output, HasSubstr("-5"));
  // A train option's own check applies; a budget is required.
  std::tie(status, output) = run("sweep-beta --data " + data.string() + " --out " + out.string() + " --backbone vgg");
  EXPECT_NE(status, 0);
  EXPECT_THAT(output, HasSubstr("--backbone"));
  std::tie(status, output) = run("sweep-beta --data " + data.string() + " --out " + out.string() + " --batch 4");
  EXPECT_NE(status, 0);
  EXPECT_THAT(output, HasSubstr("give --iterations N or --epochs N"));
}

}  // namespace
