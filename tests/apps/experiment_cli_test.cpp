// `geomloss experiment` from the command line: a bad plan is an error naming the file and the
// field, a control takes the length of a run until converged, and an experiment killed in the middle of a training step continues that step with
// --resume when it is run again instead of training from the start.
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "geomloss/testing/command.h"
#include "geomloss/testing/files.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_text(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

std::string experiment(const fs::path& plan, const fs::path& out) {
  return std::string(GEOMLOSS_BINARY) + " experiment --threads 1 --plan " + plan.string() + " --out " + out.string();
}

TEST(ExperimentCli, BadPlanNamesTheFileAndTheField) {
  geomloss::testing::TempDir tmp("experiment_cli_bad");
  const fs::path plan = tmp.path() / "plan.json";
  write_text(plan, R"({"geomloss_plan": 1, "title": "t", "seeds": [1],
    "datasets": [{"name": "s", "synth": {"preset": "street", "seed": 1, "train": 8, "test": 4, "width": 64, "height": 48}}],
    "train": {"batch": 4},
    "methods": [{"name": "b", "kind": "train", "loss": "beta", "train": {"iterations": "many"}}]})");
  auto r = geomloss::testing::run_command(experiment(plan, tmp.path() / "out"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr(plan.string()));
  EXPECT_THAT(r.output, HasSubstr("iterations"));
  EXPECT_FALSE(fs::exists(tmp.path() / "out" / "runs")) << "nothing runs on a bad plan";

  write_text(plan, "{\"geomloss_plan\": 1, \"seeds\": [1,");
  r = geomloss::testing::run_command(experiment(plan, tmp.path() / "out"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr(plan.string()));
}

// The training step's iterations, in the order its log wrote them.
std::vector<int> logged_iterations(const fs::path& run) {
  std::vector<int> it;
  std::ifstream in(run / "log.jsonl");
  for (std::string line; std::getline(in, line);) it.push_back(nlohmann::json::parse(line).at("iteration").get<int>());
  return it;
}

// "splits": ["test", "train"]: each trained run is also evaluated on its training images, in a
// step and a folder of its own, with its own table in the report.
TEST(ExperimentCli, TrainSplitEvaluationsAreStepsOfTheirOwn) {
  geomloss::testing::TempDir tmp("experiment_cli_splits");
  const fs::path plan = tmp.path() / "plan.json";
  const fs::path out = tmp.path() / "out";
  write_text(plan, R"({"geomloss_plan": 1, "title": "splits", "seeds": [1], "splits": ["test", "train"],
    "datasets": [{"name": "tiny", "synth": {"preset": "street", "seed": 3, "train": 24, "test": 6, "width": 96, "height": 72}}],
    "train": {"backbone": "compact", "batch": 4, "resize": 40, "crop": 32, "log_every": 10},
    "methods": [{"name": "mean-pose", "kind": "mean-pose"},
                {"name": "sigma", "kind": "train", "loss": "sigma", "train": {"iterations": 20, "lr": 0.001}}]})");
  const auto r = geomloss::testing::run_command(experiment(plan, out));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--split train --out " + (out / "evals-train" / "tiny" / "seed-1" / "sigma").string()));
  const auto train = nlohmann::json::parse(read_text(out / "evals-train" / "tiny" / "seed-1" / "sigma" / "summary.json"));
  EXPECT_EQ(train["split"], "train");
  EXPECT_EQ(train["count"], 24);
  const auto test = nlohmann::json::parse(read_text(out / "evals" / "tiny" / "seed-1" / "sigma" / "summary.json"));
  EXPECT_EQ(test["split"], "test");
  EXPECT_EQ(test["count"], 6);
  EXPECT_FALSE(fs::exists(out / "evals-train" / "tiny" / "mean-pose")) << "only trained methods";
  const std::string index = read_text(out / "index.md");
  EXPECT_THAT(index, HasSubstr("On the training images (centre crops)"));
  const auto record = nlohmann::json::parse(read_text(out / "experiment.json"));
  EXPECT_EQ(record["datasets"]["tiny"]["methods"]["sigma"]["train_split"]["median_position_m"],
            train["median_position_m"]);
  std::size_t train_steps = 0;
  for (const auto& step : record["steps"]) {
    train_steps += step["name"].get<std::string>() == "tiny: sigma (seed 1): eval on the training images" ? 1 : 0;
  }
  EXPECT_EQ(train_steps, 1u);
}

// A fine-tune until converged stops before its cap; its control ("iterations_of") then trains
// exactly as many iterations, read from the fine-tune's summary.json into its command line; the
// report draws both arms against the iterations each run took.
TEST(ExperimentCli, ControlTrainsAsLongAsTheRunUntilConverged) {
  geomloss::testing::TempDir tmp("experiment_cli_lengths");
  const fs::path plan = tmp.path() / "plan.json";
  const fs::path out = tmp.path() / "out";
  write_text(plan, R"({"geomloss_plan": 1, "title": "lengths", "seeds": [1],
    "datasets": [{"name": "tiny", "synth": {"preset": "street", "seed": 3, "train": 24, "test": 6, "width": 96, "height": 72}}],
    "train": {"backbone": "compact", "batch": 4, "resize": 40, "crop": 32, "log_every": 10},
    "methods": [{"name": "sigma", "kind": "train", "loss": "sigma", "train": {"iterations": 20, "lr": 0.001}},
                {"name": "short", "kind": "train", "loss": "reprojection", "init": "sigma", "train": {"iterations": 10}},
                {"name": "short-control", "label": "sigma 10 more", "kind": "train", "loss": "sigma", "init": "sigma",
                 "train": {"iterations": 10}},
                {"name": "until", "label": "reprojection until converged", "kind": "train", "loss": "reprojection",
                 "init": "sigma", "train": {"iterations": 400, "until_converged": true, "patience": 20,
                 "min_improvement": 0.5}},
                {"name": "as-long", "label": "sigma as long", "kind": "train", "loss": "sigma", "init": "sigma",
                 "iterations_of": "until"}],
    "comparisons": [["until", "as-long"]],
    "against_iterations": [{"label": "control", "methods": ["short-control", "as-long"]},
                           {"label": "fine-tune", "methods": ["short", "until"]}]})");
  const auto r = geomloss::testing::run_command(experiment(plan, out));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const fs::path runs = out / "runs" / "tiny" / "seed-1";
  const auto until = nlohmann::json::parse(read_text(runs / "until" / "summary.json"));
  const int n = until["stages"][0]["iterations"].get<int>();
  EXPECT_GT(n, 0);
  EXPECT_LT(n, 400) << "the plateau test should stop it before its cap";
  EXPECT_THAT(until["stages"][0]["message"].get<std::string>(), HasSubstr("converged"));
  const auto control = nlohmann::json::parse(read_text(runs / "as-long" / "summary.json"));
  EXPECT_EQ(control["stages"][0]["iterations"].get<int>(), n);
  EXPECT_EQ(logged_iterations(runs / "as-long").back(), n);
  EXPECT_THAT(r.output, HasSubstr("--iterations " + std::to_string(n) + " --threads 1 --quiet --out " +
                                  (runs / "as-long").string()));
  const auto record = nlohmann::json::parse(read_text(out / "experiment.json"));
  const auto& curve = record["against_iterations"]["tiny"]["control"];
  ASSERT_EQ(curve.size(), 2u);
  EXPECT_EQ(curve[1]["method"], "as-long");
  EXPECT_EQ(curve[1]["iterations_per_seed"][0].get<double>(), n);
  EXPECT_EQ(record["against_iterations"]["tiny"]["fine-tune"][0]["iterations_per_seed"][0].get<double>(), 10);
  EXPECT_TRUE(fs::exists(out / "plots" / "against_iterations_tiny.png"));
  EXPECT_THAT(read_text(out / "index.md"), HasSubstr("tiny: median test errors against the iterations trained"));
}

TEST(ExperimentCli, KilledTrainingStepResumesWhenRunAgain) {
  geomloss::testing::TempDir tmp("experiment_cli_resume");
  const fs::path plan = tmp.path() / "plan.json";
  const fs::path out = tmp.path() / "out";
  constexpr int kIterations = 1500;
  write_text(plan, R"({"geomloss_plan": 1, "title": "resume", "seeds": [1],
    "datasets": [{"name": "tiny", "synth": {"preset": "street", "seed": 3, "train": 24, "test": 6, "width": 96, "height": 72}}],
    "train": {"backbone": "compact", "batch": 4, "resize": 40, "crop": 32, "log_every": 10, "checkpoint_every": 25},
    "methods": [{"name": "mean-pose", "kind": "mean-pose"},
                {"name": "sigma", "kind": "train", "loss": "sigma", "train": {"iterations": )" +
                       std::to_string(kIterations) + R"(, "lr": 0.001}}]})");
  const fs::path run = out / "runs" / "tiny" / "seed-1" / "sigma";

  // Start it in its own process group, wait for the first checkpoint, kill the group (the
  // runner and its training child) as a power cut would.
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    setpgid(0, 0);
    const std::string log = (tmp.path() / "first.log").string();
    execl("/bin/sh", "sh", "-c", (experiment(plan, out) + " > " + log + " 2>&1").c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  setpgid(pid, pid);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  bool checkpointed = false;
  while (std::chrono::steady_clock::now() < deadline) {
    if (fs::exists(run / "checkpoints" / "latest.pt") && logged_iterations(run).size() >= 3) {
      checkpointed = true;
      break;
    }
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) break;  // ended on its own: the test fails below
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  kill(-pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  ASSERT_TRUE(checkpointed) << read_text(tmp.path() / "first.log");
  ASSERT_FALSE(fs::exists(run / "summary.json")) << "the step finished before it was killed";
  const int killed_at = logged_iterations(run).back();
  ASSERT_LT(killed_at, kIterations);
  std::string first_line;
  std::getline(std::ifstream(run / "log.jsonl") >> std::ws, first_line);

  auto r = geomloss::testing::run_command(experiment(plan, out));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("[cached]")) << "the synthesis and the mean pose are reused";
  EXPECT_THAT(r.output, HasSubstr("[resuming a killed step]"));
  EXPECT_THAT(r.output, HasSubstr("--resume"));

  const auto summary = nlohmann::json::parse(read_text(run / "summary.json"));
  EXPECT_EQ(summary["final"]["iteration"], kIterations);
  // The resumed run continued from its checkpoint: the log goes on in order, and its first line
  // is the one the killed process wrote (a fresh start would have measured another speed).
  const std::vector<int> it = logged_iterations(run);
  ASSERT_FALSE(it.empty());
  EXPECT_EQ(it.back(), kIterations);
  EXPECT_TRUE(std::is_sorted(it.begin(), it.end()) && std::adjacent_find(it.begin(), it.end()) == it.end());
  std::string first_line_after;
  std::getline(std::ifstream(run / "log.jsonl") >> std::ws, first_line_after);
  EXPECT_EQ(first_line_after, first_line) << "training started again from iteration 0";
  const auto record = nlohmann::json::parse(read_text(out / "experiment.json"));
  bool resumed = false;
  for (const auto& step : record["steps"]) resumed = resumed || step["resumed"].get<bool>();
  EXPECT_TRUE(resumed);

  // A third run reuses everything.
  r = geomloss::testing::run_command(experiment(plan, out));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("$ geomloss train")));
}

}  // namespace
