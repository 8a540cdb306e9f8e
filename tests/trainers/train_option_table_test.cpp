// The one table of train's options (train_option_table.h): settings.json's keys and values as
// written by hand, a round trip, the resume rule, the ranks' local settings, the plans' checks.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "geomloss/trainers/train_option_table.h"
#include "geomloss/trainers/train_settings.h"

namespace geomloss::trainers {
namespace {

// settings.json's keys, as runs have written them since the weighted loss (and read back by
// every later version): the format must not change by accident.
const std::set<std::string> kSettingsKeys = {
    "data", "out", "loss", "beta", "norm", "init", "two_step", "finetune_iterations", "backbone", "pretrained",
    "batch", "lr", "s_lr", "lr_drop", "iterations", "epochs", "until_converged", "patience", "min_improvement",
    "resize", "crop", "color_jitter", "threads", "workers", "device", "seed", "s_x_init", "s_q_init", "s_g_init",
    "points_per_image", "identity_intrinsics", "margin", "reprojection_clip", "reprojection_bounds",
    "reprojection_mean", "freeze_batch_norm", "log_every", "checkpoint_every", "cache_mib", "dataset_fingerprint"};

TEST(trainers_option_table, SettingsJsonHasTheKeysAndTypesRunsWrite) {
  const nlohmann::json j = TrainSettings{}.to_json();
  std::set<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.insert(k);
  EXPECT_EQ(keys, kSettingsKeys);
  // Defaults, by hand: the paper's lr and initial log variances, nulls for what is not set.
  EXPECT_EQ(j["loss"], "sigma");
  EXPECT_EQ(j["lr"].get<double>(), 1e-4);
  EXPECT_EQ(j["s_q_init"].get<double>(), -3.0);
  EXPECT_TRUE(j["init"].is_null());
  EXPECT_TRUE(j["pretrained"].is_null());
  EXPECT_TRUE(j["s_g_init"].is_null());
  EXPECT_TRUE(j["batch"].is_number_integer());
  EXPECT_TRUE(j["seed"].is_number_unsigned());
  EXPECT_TRUE(j["two_step"].is_boolean());
  EXPECT_EQ(j["data"], "");
}

TEST(trainers_option_table, RoundTripAndOlderFiles) {
  TrainSettings s;
  s.data = "some/data";
  s.loss = LossKind::kWeightedReprojection;
  s.init = "runs/sigma";
  s.batch = 16;
  s.s_lr = 0.05;
  s.seed = 12345678901234ull;
  s.s_g_init = 2.5;
  s.points_per_image = 0;
  s.until_converged = true;
  s.reprojection_clip = "both";
  s.dataset_fingerprint = "abc";
  s.allow_other_dataset = true;  // how this process runs: not stored
  const nlohmann::json j = s.to_json();
  EXPECT_FALSE(j.contains("allow_other_dataset"));
  const TrainSettings back = TrainSettings::from_json(j);
  EXPECT_EQ(back.to_json(), j);
  EXPECT_EQ(back.data, "some/data");
  EXPECT_EQ(back.loss, LossKind::kWeightedReprojection);
  EXPECT_EQ(back.seed, 12345678901234ull);
  EXPECT_EQ(back.s_g_init, 2.5);
  EXPECT_FALSE(back.allow_other_dataset);
  // A file written before an option existed keeps its default; a wrong type is an error.
  const TrainSettings old = TrainSettings::from_json({{"loss", "beta"}, {"batch", 8}, {"init", nullptr}});
  EXPECT_EQ(old.batch, 8);
  EXPECT_EQ(old.reprojection_mean, "used");
  EXPECT_TRUE(std::isnan(old.s_g_init));
  EXPECT_TRUE(old.init.empty());
  EXPECT_THROW(TrainSettings::from_json({{"loss", "beta"}, {"batch", "eight"}}), nlohmann::json::exception);
  EXPECT_THROW(TrainSettings::from_json({{"batch", 8}}), nlohmann::json::exception);
}

TEST(trainers_option_table, ResumeMayChangeOnlyTheBudgetThreadsAndDevice) {
  TrainSettings stored;
  stored.data = "data";
  stored.out = "run";
  stored.batch = 4;
  TrainSettings given = stored;
  given.batch = 8;
  given.s_lr = 0.1;
  given.threads = 3;
  given.iterations = 900;
  given.device = "cuda:1";
  given.data = "./data/";  // the same folder, written otherwise
  const auto conflicts = resume_conflicts(given, stored, {"batch", "s-lr", "threads", "iterations", "device", "data"});
  ASSERT_EQ(conflicts.size(), 2u) << ::testing::PrintToString(conflicts);
  EXPECT_EQ(conflicts[0], "--batch 8 (the run has 4)");
  EXPECT_EQ(conflicts[1], "--s-lr 0.1 (the run has 0.0)");
  // Only options given on the command line count: the defaults of the others do not.
  EXPECT_TRUE(resume_conflicts(given, stored, {"threads"}).empty());
  given = stored;
  given.data = "other-data";
  EXPECT_EQ(resume_conflicts(given, stored, {"data"}).at(0), "--data other-data (the run has data)");
  given = stored;
  given.loss = LossKind::kBeta;
  EXPECT_EQ(resume_conflicts(given, stored, {"loss"}).at(0), "--loss beta (the run has sigma)");
}

TEST(trainers_option_table, KindsScopesAndRankLocalSettings) {
  EXPECT_TRUE(is_train_flag("two-step"));
  EXPECT_TRUE(is_train_flag("resume"));
  EXPECT_FALSE(is_train_flag("batch"));
  EXPECT_TRUE(is_train_number("batch"));
  EXPECT_TRUE(is_train_number("dist-timeout"));
  EXPECT_FALSE(is_train_number("norm"));
  EXPECT_FALSE(is_train_number("margin")) << "stored only, not an option";
  std::set<std::string> local, may_change;
  for (const TrainOption& o : train_option_table()) {
    if (o.rank_local) local.insert(o.name);
    if (o.resume_may_change) may_change.insert(o.name);
    EXPECT_EQ(o.scope == TrainOption::Scope::kProcess, std::holds_alternative<std::monostate>(o.member)) << o.name;
    if (o.scope != TrainOption::Scope::kProcess && o.scope != TrainOption::Scope::kStoredOnly) {
      EXPECT_FALSE(o.help.empty()) << o.name;
    }
  }
  EXPECT_EQ(local, (std::set<std::string>{"data", "out", "threads", "workers", "device", "allow-other-dataset"}));
  EXPECT_EQ(may_change, (std::set<std::string>{"out", "iterations", "epochs", "threads", "workers", "device",
                                               "allow-other-dataset"}));
  EXPECT_EQ(find_train_option("s_lr"), find_train_option("s-lr"));
  EXPECT_EQ(find_train_option("nope"), nullptr);
}

}  // namespace
}  // namespace geomloss::trainers
