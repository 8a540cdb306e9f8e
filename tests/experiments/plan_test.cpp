// Experiment plans: parsing, the errors that name the field, budgets, schedules, and the
// shipped plans.
#include <gtest/gtest.h>

#include <string>

#include <nlohmann/json.hpp>

#include "geomloss/experiments/plan.h"
#include "geomloss/sfm/errors.h"

namespace geomloss::experiments {
namespace {

using json = nlohmann::json;

json minimal() {
  return json::parse(R"({
    "geomloss_plan": 1, "title": "t", "seeds": [1, 2],
    "datasets": [{"name": "street", "synth": {"preset": "street", "train": 20, "test": 4}}],
    "train": {"batch": 8, "iterations": 100},
    "methods": [
      {"name": "mean-pose", "kind": "mean-pose"},
      {"name": "sigma", "kind": "train", "loss": "sigma", "train": {"lr": 0.001, "s_lr": 0.05}},
      {"name": "control", "kind": "train", "loss": "sigma", "init": "sigma", "train": {"iterations": 40}},
      {"name": "two-step", "kind": "train", "loss": "reprojection", "init": "sigma", "train": {"iterations": 40}},
      {"name": "scratch", "kind": "train", "loss": "reprojection", "train": {"iterations": 140}}
    ],
    "comparisons": [["two-step", "control"], ["two-step", "scratch"], ["sigma", "mean-pose"]]
  })");
}

// The message of the FormatError parse_plan throws for `plan`.
std::string error_of(const json& plan) {
  try {
    parse_plan(plan, "plan.json");
  } catch (const sfm::FormatError& e) {
    return e.what();
  }
  return "";
}

TEST(experiments_plan, ParsesMethodsOptionsAndSchedules) {
  const Plan p = parse_plan(minimal(), "plan.json");
  EXPECT_EQ(p.seeds, (std::vector<std::uint64_t>{1, 2}));
  ASSERT_EQ(p.datasets.size(), 1u);
  EXPECT_EQ(p.datasets[0].synth->args,
            (std::vector<std::string>{"--preset", "street", "--test", "4", "--train", "20"}));
  const PlanMethod& sigma = p.method("sigma");
  // The plan's options, then the method's, typed; the command line in that order.
  const TrainOptions o = p.train_options(sigma);
  EXPECT_EQ(o.args(), (std::vector<std::string>{"--batch", "8", "--iterations", "100", "--lr", "0.001", "--s-lr", "0.05"}));
  EXPECT_EQ(o.settings().batch, 8);
  EXPECT_EQ(o.settings().iterations, 100);
  EXPECT_DOUBLE_EQ(o.settings().s_lr, 0.05);
  // Budgets: sigma 100 x 8; its fine-tunes 40 x 8 more; from scratch 140 x 8.
  EXPECT_EQ(p.images_seen(sigma), 800);
  EXPECT_EQ(p.images_seen(p.method("control")), 1120);
  EXPECT_EQ(p.images_seen(p.method("scratch")), 1120);
  EXPECT_EQ(p.images_seen(p.method("mean-pose")), 0);
  EXPECT_EQ(p.method("two-step").label, "learned sigma, then reprojection");
  EXPECT_EQ(p.method("scratch").label, "reprojection from scratch");
  EXPECT_EQ(p.schedule(p.method("control")),
            "sigma 100 iterations x batch 8 at lr 0.001 (s_x, s_q at 0.05), 800 images; then sigma 40 iterations x "
            "batch 8 at lr 0.0001, 1120 images in all");
  EXPECT_EQ(p.comparisons.size(), 3u);
}

TEST(experiments_plan, ErrorsNameTheField) {
  auto with = [](auto edit) {
    json j = minimal();
    edit(j);
    return error_of(j);
  };
  const std::string twice = with([](json& j) { j["seeds"] = json::array({1, 1}); });
  EXPECT_NE(twice.find("seeds[1]: listed twice"), std::string::npos) << twice;
  EXPECT_NE(with([](json& j) { j["methods"][1]["loss"] = "huber"; }).find("methods[1].loss: 'huber' is not beta"),
            std::string::npos);
  EXPECT_NE(with([](json& j) { j["methods"][2]["init"] = "scratch"; }).find("methods[2].init: 'scratch' is not a trained method listed before"),
            std::string::npos);
  EXPECT_NE(with([](json& j) { j["methods"][1]["train"]["learning_rate"] = 1; })
                .find("methods[1].train.learning_rate: not a `geomloss train` option"),
            std::string::npos);
  EXPECT_NE(with([](json& j) { j["methods"][1]["train"]["seed"] = 3; }).find("set by the experiment"), std::string::npos);
  // A pretraining job runs `geomloss pretrain`, which has no --lr-drop (nor most of train's options).
  auto pretraining = [](json train) {
    return [train](json& j) {
      j["pretraining"] = json::parse(R"([{"name": "other", "datasets": [{"synth": {"preset": "room", "seed": 9}}]}])");
      j["pretraining"][0]["train"] = train;
    };
  };
  EXPECT_NE(with(pretraining({{"iterations", 100}, {"lr_drop", 0.2}}))
                .find("pretraining[0].train.lr_drop: not a `geomloss pretrain` option"),
            std::string::npos);
  EXPECT_EQ(with(pretraining({{"iterations", 100}, {"crop", 56}, {"batch", 16}})), "");
  EXPECT_NE(with([](json& j) { j["methods"][1]["kind"] = "posenet"; }).find("methods[1].kind: 'posenet'"), std::string::npos);
  EXPECT_NE(with([](json& j) { j["datasets"][0].erase("synth"); }).find("datasets[0]: give exactly one of 'dir' and 'synth'"),
            std::string::npos);
  EXPECT_NE(with([](json& j) { j["colour"] = 1; }).find("colour: unknown key"), std::string::npos);
  EXPECT_NE(with([](json& j) { j["comparisons"][0] = json::array({"two-step", "nope"}); })
                .find("comparisons[0]: 'nope' is not a method"),
            std::string::npos);
  EXPECT_NE(with([](json& j) { j["methods"][0]["train"] = json::object(); }).find("methods[0]: a mean-pose method takes no"),
            std::string::npos);
  EXPECT_NE(with([](json& j) { j["train"].erase("iterations"); }).find("methods[1]: a training needs 'iterations'"),
            std::string::npos);
  EXPECT_NE(with([](json& j) { j["methods"][1]["train"]["until_converged"] = 1; }).find("a flag: expected true or false"),
            std::string::npos);
  EXPECT_NE(with([](json& j) { j["methods"][1]["train"]["iterations"] = "many"; })
                .find("methods[1].train.iterations: expected a number"),
            std::string::npos);
  EXPECT_EQ(with([](json& j) { j["methods"][1]["train"]["norm"] = "huber:0.5"; }), "") << "a word option takes a word";
  // Typed by train's option table: what `geomloss train` itself would refuse is refused here, when
  // the plan is read, not hours later when the step runs.
  EXPECT_NE(with([](json& j) { j["methods"][1]["train"]["batch"] = 0; }).find("methods[1].train.batch: expected a positive number"),
            std::string::npos);
  EXPECT_NE(with([](json& j) { j["methods"][1]["train"]["iterations"] = 12.5; })
                .find("methods[1].train.iterations: expected an integer"),
            std::string::npos);
  EXPECT_NE(with([](json& j) { j["methods"][1]["train"]["lr_drop"] = 1.5; })
                .find("methods[1].train.lr_drop: expected a number in [0, 0.99]"),
            std::string::npos);
  EXPECT_NE(with([](json& j) { j["methods"][1]["train"]["backbone"] = "vgg"; })
                .find("methods[1].train.backbone: expected one of googlenet, resnet18, resnet34, compact"),
            std::string::npos);
  EXPECT_NE(with([](json& j) { j["methods"][1]["train"]["device"] = 0; }).find("methods[1].train.device: expected a string"),
            std::string::npos);
  EXPECT_NE(with([](json& j) { j["methods"][1]["train"]["rank"] = 1; })
                .find("methods[1].train.rank: an option of one process's command line"),
            std::string::npos);
  // A value %g cannot write would reach the training rounded: refused.
  EXPECT_NE(with([](json& j) { j["methods"][1]["train"]["lr"] = 0.00012345678; })
                .find("methods[1].train.lr: 0.00012345678 has more significant digits"),
            std::string::npos);
  EXPECT_NE(with([](json& j) {
              j["figure2"] = {{"dataset", "street"}, {"betas", {100, 250.1234567}}};
            }).find("figure2.betas[1]: 250.1234567 has more significant digits"),
            std::string::npos);
  EXPECT_NE(with([](json& j) { j["geomloss_plan"] = 2; }).find("geomloss_plan: expected 1"), std::string::npos);
  EXPECT_NE(with([](json& j) { j["methods"][2]["label"] = "learned sigma"; }).find("methods[2].label: 'learned sigma' is also the label of methods[1]"),
            std::string::npos);
}

// A comparison of trained methods with unequal budgets is refused: the two-step run against
// plain sigma saw 320 more images.
TEST(experiments_plan, ComparedTrainingsNeedEqualBudgets) {
  json j = minimal();
  j["comparisons"].push_back(json::array({"two-step", "sigma"}));
  const std::string e = error_of(j);
  EXPECT_NE(e.find("comparisons[3]: 'two-step' sees 1120 training images but 'sigma' sees 800"), std::string::npos) << e;
}

// A method's options over the plan's: a value replaces the plan's in its place (the command line's
// order is the cache key), and a flag the plan sets, the method can turn off.
TEST(experiments_plan, MethodOptionsOverThePlans) {
  json j = minimal();
  j["train"]["until_converged"] = true;
  j["methods"][1]["train"]["until_converged"] = false;
  j["methods"][1]["train"]["batch"] = 4;
  j["comparisons"] = json::array();  // sigma's budget is no longer the others'
  const Plan p = parse_plan(j, "plan.json");
  EXPECT_EQ(p.train_options(p.method("sigma")).args(),
            (std::vector<std::string>{"--batch", "4", "--iterations", "100", "--lr", "0.001", "--s-lr", "0.05"}));
  EXPECT_EQ(p.train_options(p.method("control")).args(),
            (std::vector<std::string>{"--batch", "8", "--iterations", "40", "--until-converged"}));
  EXPECT_EQ(p.schedule(p.method("sigma")),
            "sigma 100 iterations x batch 4 at lr 0.001 (s_x, s_q at 0.05), 400 images");
}

TEST(experiments_plan, SplitsToEvaluate) {
  EXPECT_EQ(parse_plan(minimal(), "plan.json").splits, (std::vector<std::string>{"test"}));
  json j = minimal();
  j["splits"] = json::array({"test", "train"});
  EXPECT_EQ(parse_plan(j, "plan.json").splits, (std::vector<std::string>{"test", "train"}));
  j["splits"] = json::array({"train"});
  EXPECT_NE(error_of(j).find("splits: expected \"test\" first"), std::string::npos) << error_of(j);
  j["splits"] = json::array({"test", "validation"});
  EXPECT_NE(error_of(j).find("splits[1]: expected \"test\" or \"train\""), std::string::npos) << error_of(j);
  j["splits"] = json::array({"test", "test"});
  EXPECT_NE(error_of(j).find("splits[1]: listed twice"), std::string::npos) << error_of(j);
  // The weighted loss is a loss of its own.
  j = minimal();
  j["methods"].push_back({{"name", "weighted"}, {"kind", "train"}, {"loss", "weighted-reprojection"}, {"init", "sigma"}});
  EXPECT_EQ(parse_plan(j, "plan.json").method("weighted").loss, "weighted-reprojection");
  j["methods"].back()["loss"] = "weighted";
  EXPECT_NE(error_of(j).find("is not beta, sigma, reprojection or weighted-reprojection"), std::string::npos);
}

// A fine-tune until converged and its control "as many iterations as that run took": equal
// budgets by construction (the cap's count), so they may be compared; anything that would make
// the two start elsewhere, train at another batch or set a length of its own is refused.
TEST(experiments_plan, IterationsOfAnotherRunIsAnEqualBudget) {
  json j = minimal();
  j["methods"].push_back({{"name", "until"}, {"label", "until converged"}, {"kind", "train"}, {"loss", "reprojection"},
                          {"init", "sigma"},
                          {"train", {{"iterations", 500}, {"until_converged", true}, {"patience", 50}}}});
  j["methods"].push_back({{"name", "as-long"}, {"label", "as long"}, {"kind", "train"}, {"loss", "sigma"}, {"init", "sigma"},
                          {"iterations_of", "until"}, {"train", {{"lr", 0.0001}}}});
  j["comparisons"].push_back(json::array({"until", "as-long"}));
  const Plan p = parse_plan(j, "plan.json");
  EXPECT_EQ(p.method("as-long").iterations_of, "until");
  EXPECT_EQ(p.images_seen(p.method("until")), 800 + 500 * 8);
  EXPECT_EQ(p.images_seen(p.method("as-long")), 800 + 500 * 8);
  EXPECT_EQ(p.schedule(p.method("until")),
            "sigma 100 iterations x batch 8 at lr 0.001 (s_x, s_q at 0.05), 800 images; then reprojection until the "
            "smoothed loss stops falling by 1 % in 50 iterations, at most 500 iterations x batch 8 at lr 0.0001, at "
            "most 4800 images in all");
  EXPECT_EQ(p.schedule(p.method("as-long")),
            "sigma 100 iterations x batch 8 at lr 0.001 (s_x, s_q at 0.05), 800 images; then sigma as many "
            "iterations as 'until' took x batch 8 at lr 0.0001, at most 4800 images in all");

  auto with = [&](auto edit) {
    json k = j;
    edit(k["methods"].back());
    return error_of(k);
  };
  EXPECT_NE(with([](json& m) { m["iterations_of"] = "later"; }).find("methods[6].iterations_of: 'later' is not a trained method listed before"),
            std::string::npos);
  EXPECT_NE(with([](json& m) { m["iterations_of"] = "mean-pose"; }).find("is not a trained method"), std::string::npos);
  EXPECT_NE(with([](json& m) { m.erase("init"); }).find("starts from a different network"), std::string::npos);
  EXPECT_NE(with([](json& m) { m["train"]["batch"] = 16; }).find("'until' trains at batch 8, this method at 16"),
            std::string::npos);
  EXPECT_NE(with([](json& m) { m["train"]["iterations"] = 10; }).find("methods[6].train.iterations: the length comes from 'iterations_of'"),
            std::string::npos);
  EXPECT_NE(with([](json& m) { m["train"]["until_converged"] = true; }).find("'until-converged' (here or in the plan's train options)"),
            std::string::npos);
  // As long as a run of a fixed length is fine too, and its budget is that run's.
  EXPECT_NE(with([](json& m) { m["iterations_of"] = "control"; })
                .find("comparisons[3]: 'until' sees 4800 training images but 'as-long' sees 1120"),
            std::string::npos);
  json chained = j;
  chained["methods"].push_back({{"name", "third"}, {"label", "third"}, {"kind", "train"}, {"loss", "sigma"}, {"init", "sigma"},
                                {"iterations_of", "as-long"}});
  EXPECT_NE(error_of(chained).find("'as-long' takes its length from another method"), std::string::npos);
  json reference = minimal();
  reference["methods"][0]["iterations_of"] = "sigma";
  EXPECT_NE(error_of(reference).find("a mean-pose method takes no"), std::string::npos);
}

TEST(experiments_plan, LengthSeriesForTheFigureAgainstIterations) {
  json j = minimal();
  j["against_iterations"] = json::parse(R"([{"label": "control", "methods": ["sigma", "control"]},
                                            {"label": "fine-tune", "methods": ["two-step", "scratch"]}])");
  const Plan p = parse_plan(j, "plan.json");
  ASSERT_EQ(p.against_iterations.size(), 2u);
  EXPECT_EQ(p.against_iterations[0].label, "control");
  EXPECT_EQ(p.against_iterations[1].methods, (std::vector<std::string>{"two-step", "scratch"}));
  EXPECT_TRUE(parse_plan(minimal(), "plan.json").against_iterations.empty());
  const auto error = [&](const char* series) {
    json k = minimal();
    k["against_iterations"] = json::parse(series);
    return error_of(k);
  };
  EXPECT_NE(error(R"([{"label": "a", "methods": ["sigma"]}])").find("against_iterations[0].methods: expected at least two"),
            std::string::npos);
  EXPECT_NE(error(R"([{"label": "a", "methods": ["sigma", "mean-pose"]}])").find("against_iterations[0].methods[1]: 'mean-pose' is not a trained method"),
            std::string::npos);
  EXPECT_NE(error(R"([{"label": "a", "methods": ["sigma", "sigma"]}])").find("methods[1]: listed twice"), std::string::npos);
  EXPECT_NE(error(R"([{"methods": ["sigma", "control"]}])").find("against_iterations[0]: missing key 'label'"), std::string::npos);
  EXPECT_NE(error(R"([])").find("against_iterations: expected at least one series"), std::string::npos);
}

TEST(experiments_plan, ShippedPlansParse) {
  ASSERT_EQ(shipped_plan_names(), (std::vector<std::string>{"demo", "demo-quick", "demo-extended", "paper-table2",
                                                              "reprojection-study"}));
  for (const std::string& name : shipped_plan_names()) {
    const Plan p = parse_plan(json::parse(*shipped_plan(name)), name);
    EXPECT_FALSE(p.methods.empty()) << name;
  }
  EXPECT_GE(parse_plan(json::parse(*shipped_plan("demo")), "demo").seeds.size(), 3u);
  EXPECT_GE(parse_plan(json::parse(*shipped_plan("demo-quick")), "demo-quick").seeds.size(), 2u);
  EXPECT_FALSE(shipped_plan("nope").has_value());
  // The study's third length: the fine-tune until converged and its control as long.
  const Plan study = parse_plan(json::parse(*shipped_plan("reprojection-study")), "reprojection-study");
  EXPECT_EQ(study.method("control-converged").iterations_of, "reprojection-converged");
  ASSERT_EQ(study.against_iterations.size(), 2u);
  EXPECT_EQ(study.against_iterations[1].methods.back(), "reprojection-converged");
}

}  // namespace
}  // namespace geomloss::experiments
