// Every option of train's table through each place it is written: the command line (train's
// CLI11 options), settings.json, an experiment plan's typed options, and the command line a plan's
// step hands back to train, which must read the same value (the text byte for byte, since it is
// the experiment cache's key).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "geomloss/trainers/given_train_options.h"
#include "geomloss/trainers/train_option_table.h"
#include "geomloss/trainers/train_settings.h"
#include "train_options.h"

namespace geomloss::apps {
namespace {

using trainers::TrainOption;
using trainers::TrainSettings;

// A value of `o` other than its default, as command-line text.
std::string other_value(const TrainOption& o) {
  using Type = TrainOption::Check::Type;
  const auto& c = o.check;
  const nlohmann::json d = o.get(TrainSettings{});
  if (o.kind == TrainOption::Kind::kWord) {
    if (c.type == Type::kMembers) {
      for (const std::string& m : c.members) {
        if (m != d) return m;
      }
    }
    return o.name == "device" ? "cuda:1" : "l2";
  }
  const bool integral = d.is_number_integer();
  if (c.type == Type::kRange) return integral ? std::to_string(static_cast<int>((c.lo + c.hi) / 2)) : "0.25";
  if (integral) return "7";
  return d.is_number() && d.get<double>() == 0.125 ? "0.5" : "0.125";
}

// `args` read by train's CLI11 options of the run scope.
TrainSettings parse(const std::vector<std::string>& args) {
  CLI::App app("round trip");
  TrainSettings s;
  add_train_run_options(&app, s);
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  app.parse(reversed);
  return s;
}

TEST(apps_train_options, EveryRunOptionRoundTripsCliSettingsPlanAndCommandLine) {
  std::size_t checked = 0;
  for (const TrainOption& o : trainers::train_option_table()) {
    if (o.scope != TrainOption::Scope::kRun) continue;
    SCOPED_TRACE(o.name);
    std::vector<std::string> given = {"--" + o.name};
    if (o.kind != TrainOption::Kind::kFlag) given.push_back(other_value(o));
    const TrainSettings cli = parse(given);
    ASSERT_NE(o.get(cli), o.get(TrainSettings{})) << "the value given is the default: the test would not see a loss";
    // settings.json both ways.
    const TrainSettings stored = TrainSettings::from_json(cli.to_json());
    EXPECT_EQ(o.get(stored), o.get(cli));
    // A plan's "train" object holds settings.json's value under either spelling of the key.
    trainers::GivenTrainOptions plan;
    plan.set(o.json_key(), o.get(stored));
    EXPECT_EQ(o.get(plan.settings()), o.get(cli));
    // Its step's command line: the same text, read back to the same setting.
    EXPECT_EQ(plan.args(), given);
    EXPECT_EQ(o.get(parse(plan.args())), o.get(cli));
    ++checked;
  }
  EXPECT_GE(checked, 30u);
}

// The order given is kept when a value is replaced (the cache key), and a later option appends;
// a flag set false is left off the command line.
TEST(apps_train_options, PlanOptionsKeepTheirOrder) {
  trainers::GivenTrainOptions plan;
  plan.set("batch", 16);
  plan.set("lr_drop", 0.2);
  plan.set("until-converged", true);
  trainers::GivenTrainOptions method;
  method.set("lr-drop", 0);
  method.set("until_converged", false);
  method.set("iterations", 2e3);
  const trainers::GivenTrainOptions both = plan.merged(method);
  EXPECT_EQ(both.args(), (std::vector<std::string>{"--batch", "16", "--lr-drop", "0", "--iterations", "2000"}));
  EXPECT_EQ(both.settings().iterations, 2000);
  EXPECT_EQ(both.text("lr"), "0.0001") << "an option not given reads as train's default";
  EXPECT_FALSE(both.flag("until-converged"));
  EXPECT_TRUE(both.has("until_converged"));
}

}  // namespace
}  // namespace geomloss::apps
