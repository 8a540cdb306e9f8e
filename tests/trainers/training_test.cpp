// The training loop (trainers/training.h) on a small synthetic street: each loss falls, s_x
// and s_q move the way the residual scales say, a resumed run equals an uninterrupted one
// bit for bit, a NaN stops the run and keeps the last good checkpoint, and the
// reprojection loss from scratch is recorded as not converged.
#include <cmath>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <torch/cuda.h>

#include "geomloss/trainers/checkpoint.h"
#include "geomloss/trainers/prediction.h"
#include "geomloss/trainers/training.h"
#include "trainer_test_support.h"

namespace geomloss::trainers {
namespace {

using testing::TempDir;

std::vector<nlohmann::json> read_log(const std::filesystem::path& run) {
  std::vector<nlohmann::json> out;
  std::ifstream in(run / "log.jsonl");
  for (std::string line; std::getline(in, line);) out.push_back(nlohmann::json::parse(line));
  return out;
}

double mean_loss(const std::vector<nlohmann::json>& log, std::size_t begin, std::size_t end,
                 const char* key = "loss") {
  double s = 0;
  for (std::size_t i = begin; i < end; ++i) s += log[i][key].get<double>();
  return s / static_cast<double>(end - begin);
}

class Training : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("trainers_training");
    testing::write_small_street(data());
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::filesystem::path data() { return dir_->path() / "data"; }

  static TrainSettings settings(const std::string& run, LossKind loss, std::int64_t iterations) {
    TrainSettings s;
    s.data = data();
    s.out = dir_->path() / run;
    s.loss = loss;
    s.backbone = "compact";
    s.batch = 16;
    s.resize = 72;
    s.crop = 64;
    s.lr = 1e-3;  // the paper's 1e-4 needs far more steps than a unit test has
    s.iterations = iterations;
    s.threads = 0;  // OMP_NUM_THREADS: ctest runs this test on one thread, beside another
    s.workers = 2;
    s.log_every = 5;
    s.checkpoint_every = 20;
    s.points_per_image = 128;
    return s;
  }
  // A sigma run shared by the tests that need a trained initialisation.
  static const std::filesystem::path& sigma_run() {
    static const std::filesystem::path run = [] {
      const TrainSettings s = settings("sigma", LossKind::kSigma, 120);
      train(s);
      return s.out;
    }();
    return run;
  }

  static TempDir* dir_;
};
TempDir* Training::dir_ = nullptr;

TEST_F(Training, BetaLossFallsByAClearFactor) {
  const TrainSettings s = settings("beta", LossKind::kBeta, 160);
  const TrainResult r = train(s);
  EXPECT_EQ(r.status, RunStatus::kFinished);
  const auto log = read_log(s.out);
  ASSERT_EQ(log.size(), 32u);
  for (const char* key : {"iteration", "loss", "loss_x", "loss_q", "lr", "images_per_s"}) {
    EXPECT_TRUE(log.back().contains(key)) << key;
  }
  EXPECT_FALSE(log.back().contains("s_x"));
  // loss = L_x + 500 L_q, each logged term consistent with it.
  EXPECT_NEAR(log.front()["loss"].get<double>(),
              log.front()["loss_x"].get<double>() + 500 * log.front()["loss_q"].get<double>(),
              1e-3 * log.front()["loss"].get<double>());
  EXPECT_LT(mean_loss(log, 29, 32), 0.5 * mean_loss(log, 0, 3));
  EXPECT_TRUE(std::filesystem::exists(s.out / "checkpoints" / "final.pt"));
  const auto summary = nlohmann::json::parse(std::ifstream(s.out / "summary.json"));
  EXPECT_EQ(summary["status"], "finished");
  EXPECT_EQ(summary["settings"]["loss"], "beta");
  EXPECT_GT(summary["stages"][0]["seconds_per_epoch"].get<double>(), 0.0);
}

TEST_F(Training, SigmaLossFallsAndTheLogVariancesMoveTowardTheResiduals) {
  const auto log = read_log(sigma_run());
  ASSERT_EQ(log.size(), 24u);
  EXPECT_LT(mean_loss(log, 21, 24), 0.5 * mean_loss(log, 0, 3));
  // The optimum of L e^-s + s is s = log L: s_x (from 0) and s_q (from -3) must move toward the
  // log of their residuals. Here L_x is metres (~ tens) and L_q ~ 1, both above e^s at the start.
  const double lx0 = log.front()["loss_x"].get<double>(), lq0 = log.front()["loss_q"].get<double>();
  ASSERT_GT(std::log(lx0), 0.0);
  ASSERT_GT(std::log(lq0), -3.0);
  EXPECT_GT(log.back()["s_x"].get<double>(), 0.01);
  EXPECT_GT(log.back()["s_q"].get<double>(), -3.0 + 0.01);
  // And they stay below their targets (Adam moves them ~lr per step).
  EXPECT_LT(log.back()["s_x"].get<double>(), std::log(lx0));
  // The checkpoint keeps them.
  LoadedRun run = load_run(sigma_run());
  EXPECT_NEAR(run.s_x, log.back()["s_x"].get<double>(), 1e-6);
}

TEST_F(Training, ReprojectionFineTuningFromSigmaFalls) {
  TrainSettings s = settings("reprojection_ft", LossKind::kReprojection, 100);
  s.init = sigma_run().string();
  s.lr = 1e-4;
  const TrainResult r = train(s);
  const auto log = read_log(s.out);
  ASSERT_EQ(log.size(), 20u);
  EXPECT_TRUE(log.back().contains("loss_reprojection"));
  EXPECT_LT(mean_loss(log, 17, 20), 0.85 * mean_loss(log, 0, 3));
  EXPECT_GT(log.back()["points_used"].get<double>(), 0.2);
  // Its pixel loss falls; whether it finished depends on L_x over the first and last tenths of
  // the log (2 lines each), recomputed here: on this small street it rises (12.28 -> 12.33 on the
  // development machine, the same in every run there), and the run says so. The rise is small,
  // so the test follows the log rather than assuming its sign on every platform.
  ASSERT_FALSE(r.stages.empty());
  const bool position_rose = mean_loss(log, 18, 20, "loss_x") > mean_loss(log, 0, 2, "loss_x");
  if (position_rose) {
    EXPECT_EQ(r.status, RunStatus::kNotConverged);
    EXPECT_THAT(r.stages[0].message, ::testing::HasSubstr("made the position residual worse"));
  } else {
    EXPECT_EQ(r.status, RunStatus::kFinished) << r.stages[0].message;
  }
}

// The learned weighting of all three terms: s_g starts at the log of the first batch's L_g
// (where L_g e^-s_g + s_g is smallest), is logged and learned, and a resume carries it on.
TEST_F(Training, WeightedReprojectionLearnsItsThirdWeight) {
  TrainSettings s = settings("weighted", LossKind::kWeightedReprojection, 40);
  s.init = sigma_run().string();
  s.lr = 1e-4;
  s.s_lr = 0.05;
  s.log_every = 1;
  std::string started;
  TrainHooks hooks;
  hooks.message = [&](const std::string& m) {
    if (m.rfind("s_g starts at ", 0) == 0) started = m;
  };
  hooks.stop_after = 20;
  train(s, false, hooks);
  ASSERT_FALSE(started.empty());
  const double s_g0 = std::stod(started.substr(std::string("s_g starts at ").size()));
  auto log = read_log(s.out);
  ASSERT_EQ(log.size(), 20u);
  // The first step's L_g is the first line's (a one-step window): s_g0 = log L_g, to the
  // 6 digits the note prints.
  EXPECT_NEAR(s_g0, std::log(log[0]["loss_reprojection"].get<double>()), 1e-5);
  ASSERT_TRUE(log[0].contains("s_g") && log[0].contains("s_x") && log[0].contains("points_used"));
  // Adam at --s-lr 0.05 moves s_g by about 0.05 a step.
  EXPECT_GT(std::abs(log[19]["s_g"].get<double>() - s_g0), 0.2);
  // Resumed from the checkpoint of iteration 20: s_g goes on from there, not from a new start.
  const double s_g20 = log[19]["s_g"].get<double>();
  started.clear();
  hooks.stop_after = 0;
  const TrainResult r = train(s, true, hooks);
  EXPECT_TRUE(started.empty()) << started;
  log = read_log(s.out);
  ASSERT_EQ(log.size(), 40u);
  EXPECT_LT(std::abs(log[20]["s_g"].get<double>() - s_g20), 0.1);
  ASSERT_FALSE(r.stages.empty());
  EXPECT_EQ(r.stages[0].loss, "weighted-reprojection");
}

TEST_F(Training, ReprojectionFromScratchIsRecordedAsNotConverged) {
  TrainSettings s = settings("reprojection_scratch", LossKind::kReprojection, 40);
  s.lr = 1e-4;  // the paper's rate
  const TrainResult r = train(s);
  std::string log_text;
  for (const auto& e : read_log(s.out)) log_text += e.dump() + "\n";
  EXPECT_EQ(r.status, RunStatus::kNotConverged) << log_text;
  const auto summary = nlohmann::json::parse(std::ifstream(s.out / "summary.json"));
  EXPECT_EQ(summary["status"], "not_converged");
  EXPECT_THAT(summary["stages"][0]["message"].get<std::string>(),
              ::testing::AnyOf(::testing::HasSubstr("did not fall"), ::testing::HasSubstr("points"),
                                              ::testing::HasSubstr("position residual did not")));
}

TEST_F(Training, TwoStepRecordsBothStages) {
  TrainSettings s = settings("two_step", LossKind::kReprojection, 10);
  s.two_step = true;
  const TrainResult r = train(s);
  ASSERT_EQ(r.stages.size(), 2u);
  EXPECT_EQ(r.stages[0].loss, "sigma");
  EXPECT_EQ(r.stages[1].loss, "reprojection");
  const auto log = read_log(s.out);
  ASSERT_EQ(log.size(), 4u);
  EXPECT_EQ(log[1]["stage"], "sigma");
  EXPECT_EQ(log[2]["stage"], "reprojection");
  EXPECT_EQ(log[3]["iteration"], 20);
  EXPECT_TRUE(std::filesystem::exists(s.out / "checkpoints" / "stage1-sigma.pt"));
}

// N steps, a stop (as a kill after the checkpoint), a resume to 2N: the same weights as 2N
// uninterrupted steps, with one thread so the arithmetic order is fixed.
TEST_F(Training, ResumeGivesTheSameWeightsAsAnUninterruptedRun) {
  for (LossKind loss : {LossKind::kSigma, LossKind::kReprojection, LossKind::kWeightedReprojection}) {
    const std::string tag = loss_name(loss);
    TrainSettings whole = settings("whole_" + tag, loss, 12);
    whole.threads = 1;
    whole.checkpoint_every = 6;
    whole.log_every = 3;  // a log line averages the steps since the previous one: align them
    if (loss != LossKind::kSigma) whole.init = sigma_run().string();
    train(whole);

    TrainSettings part = whole;
    part.out = data().parent_path() / ("part_" + tag);
    TrainHooks stop;
    stop.stop_after = 8;  // killed 2 steps after the checkpoint at 6: those 2 are lost
    EXPECT_EQ(train(part, false, stop).status, RunStatus::kStopped);
    EXPECT_FALSE(std::filesystem::exists(part.out / "checkpoints" / "final.pt"));
    TrainSettings again;
    again.out = part.out;
    again.threads = 1;
    again.workers = 3;  // the data order must not depend on it
    train(again, true);

    PoseNet a(Backbone::kCompact), b(Backbone::kCompact);
    const auto sa = load_checkpoint(whole.out / "checkpoints" / "final.pt", *a, nullptr, false);
    const auto sb = load_checkpoint(part.out / "checkpoints" / "final.pt", *b, nullptr, false);
    EXPECT_EQ(sa.iteration, 12);
    EXPECT_EQ(sb.iteration, 12);
    EXPECT_EQ(sa.s_x, sb.s_x) << tag;
    if (loss == LossKind::kWeightedReprojection) {
      EXPECT_TRUE(std::isfinite(sa.s_g)) << tag;
      EXPECT_EQ(sa.s_g, sb.s_g) << tag;
    } else {
      EXPECT_TRUE(std::isnan(sa.s_g)) << tag;  // only the weighted loss has one
    }
    const auto pa = a->named_parameters(), pb = b->named_parameters();
    for (const auto& p : pa) EXPECT_TRUE(torch::equal(p.value(), pb[p.key()])) << tag << " " << p.key();
    const auto ba = a->named_buffers(), bb = b->named_buffers();
    for (const auto& p : ba) EXPECT_TRUE(torch::equal(p.value(), bb[p.key()])) << tag << " " << p.key();
    // The log reads as one run: the line at 3 and 6 kept, the lost run's line at 9 replaced
    // by the resumed run's.
    const auto la = read_log(whole.out), lb = read_log(part.out);
    ASSERT_EQ(la.size(), lb.size()) << tag;
    for (std::size_t i = 0; i < la.size(); ++i) {
      EXPECT_EQ(la[i]["iteration"], lb[i]["iteration"]);
      EXPECT_DOUBLE_EQ(la[i]["loss"].get<double>(), lb[i]["loss"].get<double>()) << tag << " line " << i;
    }
  }
}

TEST_F(Training, NanStopsTheRunAndKeepsTheLastGoodCheckpoint) {
  TrainSettings s = settings("nan", LossKind::kBeta, 30);
  s.checkpoint_every = 10;
  TrainHooks hooks;
  hooks.poison_iteration = 15;
  const TrainResult r = train(s, false, hooks);
  EXPECT_EQ(r.status, RunStatus::kDiverged);
  ASSERT_EQ(r.stages.size(), 1u);
  EXPECT_THAT(r.stages[0].message, ::testing::HasSubstr("iteration 15"));
  EXPECT_FALSE(std::filesystem::exists(s.out / "checkpoints" / "final.pt"));
  PoseNet net(Backbone::kCompact);
  EXPECT_EQ(load_checkpoint(s.out / "checkpoints" / "latest.pt", *net, nullptr, false).iteration, 10);
  const auto summary = nlohmann::json::parse(std::ifstream(s.out / "summary.json"));
  EXPECT_EQ(summary["status"], "diverged");
}

TEST_F(Training, PredictionsAreUnitQuaternionsForEveryTestImage) {
  LoadedRun run = load_run(sigma_run());
  const datasets::Dataset ds = datasets::read_dataset(data());
  PredictOptions po;
  po.batch = 4;
  const auto preds = predict(run, ds, po);
  ASSERT_EQ(preds.size(), ds.test.size());
  for (std::size_t i = 0; i < preds.size(); ++i) {
    EXPECT_EQ(preds[i].image_id, ds.test[i]);
    EXPECT_NEAR(preds[i].q.norm(), 1.0, 1e-6);
    EXPECT_GE(preds[i].q[0], 0.0);
    EXPECT_GT(preds[i].inference_ms, 0.0);
  }
}

// --finetune-iterations sets the second stage's length independently of the first.
TEST_F(Training, TwoStepStagesHaveTheirOwnLengths) {
  TrainSettings s = settings("two_step_lengths", LossKind::kReprojection, 10);
  s.two_step = true;
  s.finetune_iterations = 15;
  const TrainResult r = train(s);
  ASSERT_EQ(r.stages.size(), 2u);
  EXPECT_EQ(r.stages[0].iterations, 10);
  EXPECT_EQ(r.stages[1].iterations, 15);
  const auto log = read_log(s.out);
  EXPECT_EQ(log.back()["iteration"], 25);
  EXPECT_EQ(log.back()["stage"], "reprojection");
  TrainSettings bad = settings("finetune_without_two_step", LossKind::kSigma, 5);
  bad.finetune_iterations = 5;
  EXPECT_THROW(train(bad), std::invalid_argument);
}

// Adam moves a parameter by about its rate per step: s_x, s_q at a separate --s-lr of 0.05
// travel much farther in 30 steps than at the network's 1e-3 (at most 0.03 there).
TEST_F(Training, LogVariancesFollowTheirOwnRate) {
  TrainSettings shared = settings("s_lr_shared", LossKind::kSigma, 30);
  TrainSettings own = settings("s_lr_own", LossKind::kSigma, 30);
  own.s_lr = 0.05;
  train(shared);
  train(own);
  const auto a = read_log(shared.out).back(), b = read_log(own.out).back();
  EXPECT_LE(std::abs(a["s_x"].get<double>() - 0.0), 30 * 1e-3 * 1.05);
  EXPECT_LE(std::abs(a["s_q"].get<double>() + 3.0), 30 * 1e-3 * 1.05);
  EXPECT_GT(std::abs(b["s_x"].get<double>() - 0.0) + std::abs(b["s_q"].get<double>() + 3.0), 0.3);
  EXPECT_LE(std::abs(b["s_x"].get<double>()), 30 * 0.05 * 1.05);
  EXPECT_EQ(TrainSettings::from_json(nlohmann::json::parse(std::ifstream(own.out / "settings.json"))).s_lr, 0.05);
}

// --lr-drop 0.25 of 20 steps: the log shows lr 1e-3 up to step 15 and 1e-4 after, and the
// weights move about a tenth as far in those last 5 steps as a run at a constant rate does
// (Adam moves each parameter by about its rate per step); the first 15 steps are the
// constant-rate run's, so that run at 15 steps is the common start.
TEST_F(Training, LrDropRunsTheLastStepsAtATenth) {
  TrainSettings start = settings("lr_drop_start", LossKind::kBeta, 15);
  TrainSettings constant = settings("lr_drop_constant", LossKind::kBeta, 20);
  TrainSettings dropped = settings("lr_drop_dropped", LossKind::kBeta, 20);
  for (TrainSettings* s : {&start, &constant, &dropped}) s->threads = 1;
  dropped.lr_drop = 0.25;
  train(start);
  train(constant);
  train(dropped);
  const auto log = read_log(dropped.out);
  ASSERT_EQ(log.size(), 4u);
  EXPECT_DOUBLE_EQ(log[2]["lr"].get<double>(), 1e-3);  // steps 11-15
  EXPECT_DOUBLE_EQ(log[3]["lr"].get<double>(), 1e-4);  // steps 16-20
  auto weights = [](const TrainSettings& s) {
    PoseNet net(Backbone::kCompact);
    load_checkpoint(s.out / "checkpoints" / "final.pt", *net, nullptr, false);
    std::vector<torch::Tensor> w;
    for (const auto& p : net->parameters()) w.push_back(p.detach().flatten());
    return torch::cat(w);
  };
  const torch::Tensor w0 = weights(start);
  const double moved_constant = (weights(constant) - w0).abs().mean().item<double>();
  const double moved_dropped = (weights(dropped) - w0).abs().mean().item<double>();
  EXPECT_GT(moved_constant, 0);
  EXPECT_LT(moved_dropped, 0.3 * moved_constant);
  EXPECT_GT(moved_dropped, 0.02 * moved_constant);
  TrainSettings bad = settings("lr_drop_until_converged", LossKind::kBeta, 20);
  bad.lr_drop = 0.2;
  bad.until_converged = true;
  EXPECT_THROW(train(bad), std::invalid_argument);
}

// --until-converged stops a stage once the smoothed loss has not improved for `patience`
// iterations; an impossible improvement (99 %) stops it after the first patience window,
// and the cap holds otherwise.
TEST_F(Training, UntilConvergedStopsAtAPlateauWithinTheCap) {
  TrainSettings s = settings("until_converged", LossKind::kBeta, 200);
  s.until_converged = true;
  s.patience = 20;
  s.min_improvement = 0.99;
  const TrainResult r = train(s);
  ASSERT_EQ(r.stages.size(), 1u);
  EXPECT_EQ(r.status, RunStatus::kFinished);
  // The first log line (iteration 5) sets the best; nothing improves by 99 %, so the stage
  // stops at the first log line 20 iterations later.
  EXPECT_EQ(r.stages[0].iterations, 25);
  EXPECT_THAT(r.stages[0].message, ::testing::HasSubstr("converged"));
  EXPECT_TRUE(std::filesystem::exists(s.out / "checkpoints" / "final.pt"));
  TrainSettings capped = settings("until_converged_cap", LossKind::kBeta, 30);
  capped.until_converged = true;
  capped.patience = 1000;
  const TrainResult c = train(capped);
  EXPECT_EQ(c.stages[0].iterations, 30);
  EXPECT_THAT(c.stages[0].message, ::testing::HasSubstr("cap of 30 iterations"));
}

// A network knows the dataset it was trained on: fine-tuning or resuming it on another is
// refused, naming both fingerprints, unless allowed.
TEST_F(Training, AnotherDatasetIsRefusedUnlessAllowed) {
  TempDir other("trainers_other_dataset");
  testing::write_small_street(other.path() / "data", 64, 16, 96, 72, /*seed=*/7);
  TrainSettings s = settings("other_dataset", LossKind::kReprojection, 5);
  s.data = other.path() / "data";
  s.init = sigma_run().string();
  try {
    train(s);
    FAIL() << "fine-tuned on another dataset";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("fingerprint"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("--allow-other-dataset"));
  }
  std::filesystem::remove_all(s.out);
  s.allow_other_dataset = true;
  EXPECT_EQ(train(s).status, RunStatus::kFinished);
  // The run records its own dataset's fingerprint.
  const TrainSettings stored = read_run_settings(s.out);
  EXPECT_EQ(stored.dataset_fingerprint, datasets::dataset_fingerprint(datasets::read_dataset(other.path() / "data")));
  EXPECT_NE(stored.dataset_fingerprint, read_run_settings(sigma_run()).dataset_fingerprint);
}

// The log of a stage: n lines whose loss and L_x go linearly from the first to the last value.
std::vector<nlohmann::json> straight_log(int n, double loss0, double loss1, double x0, double x1) {
  std::vector<nlohmann::json> log;
  for (int i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / (n - 1);
    log.push_back({{"iteration", 10 * (i + 1)}, {"loss", loss0 + t * (loss1 - loss0)},
                   {"loss_x", x0 + t * (x1 - x0)}, {"points_used", 0.5}});
  }
  return log;
}

TEST(TrainersConvergence, AFineTuneThatRaisedThePositionResidualIsNotFinished) {
  // 20 lines: the first and last tenths are 2 lines each. The room run: the pixel loss
  // 16.9 -> 11.6 while L_x 0.46 -> 0.52.
  const std::string worse = convergence_problem(straight_log(20, 16.9, 11.6, 0.46, 0.52), true, true);
  EXPECT_THAT(worse, ::testing::HasSubstr("the fine-tune made the position residual worse")) << worse;
  EXPECT_THAT(worse, ::testing::HasSubstr("0.46")) << worse;  // 0.46 + 0.5 * 0.06 / 19 rounds to 0.4616
  // L_x held or fell: finished.
  EXPECT_EQ(convergence_problem(straight_log(20, 16.9, 11.6, 0.46, 0.40), true, true), "");
  EXPECT_EQ(convergence_problem(straight_log(20, 16.9, 11.6, 0.46, 0.46), true, true), "");
  // A sigma fine-tune is not judged by L_x alone (its loss weighs both terms).
  EXPECT_EQ(convergence_problem(straight_log(20, 1.0, 0.9, 0.46, 0.52), true, false), "");
  // From scratch the rule stays: L_x must fall by 10 %.
  EXPECT_THAT(convergence_problem(straight_log(20, 16.9, 11.6, 0.46, 0.43), false, true),
              ::testing::HasSubstr("the position residual did not"));
  EXPECT_EQ(convergence_problem(straight_log(20, 16.9, 11.6, 0.46, 0.40), false, true), "");
}

TEST_F(Training, BadSettingsAreRejected) {
  TrainSettings s = settings("bad", LossKind::kBeta, 0);
  EXPECT_THROW(train(s), std::invalid_argument);  // neither iterations nor epochs
  s.iterations = 5;
  s.crop = 100;
  EXPECT_THROW(train(s), std::invalid_argument);  // crop > resize
  s.crop = 64;
  s.two_step = true;
  EXPECT_THROW(train(s), std::invalid_argument);  // two-step needs --loss reprojection
  s.two_step = false;
  s.reprojection_clip = "predicted";
  EXPECT_THROW(train(s), std::invalid_argument);  // prediction, label or both
  s.reprojection_clip = "label";
  s.reprojection_mean = "mean";
  EXPECT_THROW(train(s), std::invalid_argument);  // used or visible
  s.reprojection_mean = "used";
  s.device = "cuda";
  if (!torch::cuda::is_available()) {
    try {
      train(s);
      FAIL();
    } catch (const std::runtime_error& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr("CUDA"));
    }
  }
}

}  // namespace
}  // namespace geomloss::trainers
