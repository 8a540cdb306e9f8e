// `geomloss train` as a user runs it: --help, a short run's files, the refusal to overwrite a
// run, --resume, and readable errors.
#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "trainer_test_support.h"
#include "geomloss/testing/command.h"
#include "geomloss/trainers/train_options.h"

namespace geomloss::trainers {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

struct Result {
  int status = -1;
  std::string output;  // stdout and stderr
};

Result run(const std::string& args) {
  const auto r = geomloss::testing::run_command(std::string(GEOMLOSS_BINARY) + " " + args);
  return {r.exit_code, r.output};
}

TEST(TrainCli, HelpExplainsEveryOptionWithItsDefault) {
  const Result r = run("train --help");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* opt : {"--data", "--out", "--loss", "--beta", "--norm", "--init", "--two-step", "--backbone",
                          "--pretrained", "--batch", "--lr", "--iterations", "--epochs", "--resize", "--crop",
                          "--threads", "--device", "--seed", "--resume"}) {
    EXPECT_THAT(r.output, HasSubstr(opt));
  }
  EXPECT_THAT(r.output, HasSubstr("=500"));   // --beta default
  EXPECT_THAT(r.output, HasSubstr("=64"));    // --batch
  EXPECT_THAT(r.output, HasSubstr("=0.0001"));  // --lr
  EXPECT_THAT(r.output, HasSubstr("=256"));   // --resize
  EXPECT_THAT(r.output, HasSubstr("=224"));   // --crop
}

// Experiment plans check their training options against train_options.h: it must name
// exactly the options --help lists, in its order.
TEST(TrainCli, TheOptionListOfPlansIsTheHelpsList) {
  const Result r = run("train --help");
  ASSERT_EQ(r.status, 0) << r.output;
  std::vector<std::string> listed;
  std::istringstream lines(r.output);
  for (std::string line; std::getline(lines, line);) {
    const auto at = line.find("  --");
    if (at != 0) continue;
    std::string name = line.substr(4, line.find_first_of(" ,", 4) - 4);
    listed.push_back(name);
  }
  EXPECT_EQ(listed, geomloss::trainers::train_option_names());
}

TEST(TrainCli, ShortRunResumeAndErrors) {
  TempDir tmp("train_cli");
  const auto data = tmp.path() / "data";
  testing::write_small_street(data, 16, 4, 64, 48);
  const auto out = tmp.path() / "run";
  const std::string common = "train --data " + data.string() + " --out " + out.string() +
                             " --backbone compact --batch 4 --resize 40 --crop 32 --lr 1e-3 --log-every 2";
  Result r = run(common + " --loss sigma --iterations 6 --checkpoint-every 3");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("sigma: finished after 6 iterations"));
  EXPECT_THAT(r.output, HasSubstr("per epoch"));
  std::ifstream log(out / "log.jsonl");
  std::vector<nlohmann::json> lines;
  for (std::string line; std::getline(log, line);) lines.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(lines.size(), 3u);
  for (const char* key : {"iteration", "loss", "loss_x", "loss_q", "s_x", "s_q", "lr", "images_per_s"}) {
    EXPECT_TRUE(lines.back().contains(key)) << key;
  }
  EXPECT_TRUE(std::filesystem::exists(out / "summary.json"));
  EXPECT_TRUE(std::filesystem::exists(out / "settings.json"));

  r = run(common + " --loss sigma --iterations 6");
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("already holds a run"));

  r = run("train --data " + data.string() + " --out " + out.string() + " --resume --iterations 10 --batch 8");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("resuming"));
  EXPECT_THAT(r.output, HasSubstr("--batch is ignored with --resume"));
  EXPECT_THAT(r.output, HasSubstr("after 10 iterations"));

  r = run("train --data " + (tmp.path() / "nowhere").string() + " --out " + (tmp.path() / "r2").string() +
          " --iterations 2");
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("nowhere"));

  r = run(common + "x --loss magic --iterations 2");
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("--loss"));
}

// The data-parallel options refuse what cannot work before anything starts, saying why.
TEST(TrainCli, DataParallelOptionsAreCheckedUpFront) {
  const std::string base = "train --data nowhere --out nowhere --iterations 1";
  const std::vector<std::pair<std::string, std::string>> refused = {
      {" --rank 1 --world-size 2", "--rank and --world-size go with --dist-url"},
      {" --dist-url tcp://127.0.0.1:1 --rank 0", "--dist-url needs --rank and --world-size"},
      {" --dist-url udp://host:1 --rank 0 --world-size 2", "expected tcp://HOST:PORT"},
      {" --dist-url tcp://127.0.0.1:1 --rank 2 --world-size 2", "rank 2 is outside [0, 2)"},
      // Debian's LibTorch has no CUDA, hence no NCCL.
      {" --dist-url tcp://127.0.0.1:1 --rank 0 --world-size 2 --dist-backend nccl",
       "--dist-backend nccl: this LibTorch has no CUDA and NCCL"},
  };
  for (const auto& [options, why] : refused) {
    const Result r = run(base + options);
    EXPECT_NE(r.status, 0) << options;
    EXPECT_THAT(r.output, HasSubstr(why)) << options;
  }
  // torchrun's variables, malformed.
  const auto env = geomloss::testing::run_command("WORLD_SIZE=2 RANK=x " + std::string(GEOMLOSS_BINARY) + " " + base);
  EXPECT_NE(env.exit_code, 0);
  EXPECT_THAT(env.output, HasSubstr("environment variable RANK is 'x'"));
}

TEST(TrainCli, LaunchRunsOnlyTrainAndListsItsOptions) {
  Result r = run("--help");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("launch"));
  r = run("launch --help");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* opt : {"--nproc", "--threads-per-proc", "--master-port", "--grace"}) {
    EXPECT_THAT(r.output, HasSubstr(opt));
  }
  r = run("launch --nproc 2 eval --run x");
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("launch starts the ranks of `train`"));
  r = run("launch --nproc 2");
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("launch starts the ranks of `train`"));
}

// Two ranks that fail the same way (a dataset that is not there) both exit with the reason,
// and `geomloss launch` reports the first as the failure.
TEST(TrainCli, LaunchReportsARankThatFails) {
  TempDir tmp("launch_cli");
  const Result r = run("launch --nproc 2 --threads-per-proc 1 train --data " + (tmp.path() / "nowhere").string() +
                       " --out " + (tmp.path() / "run").string() + " --iterations 2");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("launch: 2 ranks of `train` on this machine, 1 thread each"));
  EXPECT_THAT(r.output, HasSubstr("nowhere"));
  EXPECT_THAT(r.output, HasSubstr("exited with status 1"));
  EXPECT_THAT(r.output, HasSubstr("--resume to continue"));
}

}  // namespace
}  // namespace geomloss::trainers
