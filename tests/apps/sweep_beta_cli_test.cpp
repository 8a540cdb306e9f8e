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
  const std::string args = "sweep-beta --data " + data.string() + " --out " + out.string() +
                           " --betas 100,1000 --iterations 4 --batch 4 --resize 40 --crop 32 --lr 1e-3";
  auto [status, output] = run(args);
  ASSERT_EQ(status, 0) << output;
  for (const char* beta : {"100", "1000"}) {
    EXPECT_TRUE(fs::exists(out / "runs" / (std::string("beta-") + beta) / "checkpoints" / "final.pt")) << beta;
    std::ifstream summary(out / "evals" / (std::string("beta-") + beta) / "summary.json");
    const auto j = nlohmann::json::parse(summary);
    EXPECT_EQ(j["settings"]["beta"].get<double>(), std::stod(beta));
    EXPECT_EQ(j["count"], 4);
  }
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
}

}  // namespace
