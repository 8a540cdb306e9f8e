#include "geomloss/experiments/beta_sweep.h"

#include <algorithm>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include "geomloss/experiments/step_runner.h"

namespace geomloss::experiments {

namespace fs = std::filesystem;
namespace ev = geomloss::evaluation;

std::string BetaSweepFolders::tag(double beta) { return fmt::format("beta-{:g}", beta); }
fs::path BetaSweepFolders::run(double beta) const { return root / "runs" / tag(beta); }
fs::path BetaSweepFolders::eval(double beta) const { return root / "evals" / tag(beta); }

BetaSweepPoints read_beta_sweep_points(const BetaSweepFolders& folders, const std::vector<double>& betas) {
  BetaSweepPoints out;
  for (double beta : betas) {
    const ev::EvalRecord e = ev::read_eval_dir(folders.eval(beta));
    out.unit = e.info.length_unit();
    out.points.emplace_back(beta, ev::summarize(e.results));
  }
  return out;
}

std::vector<double> parse_betas(const std::string& text) {
  std::vector<double> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    std::size_t used = 0;
    double b = 0;
    try {
      b = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || !(b > 0)) {
      throw std::invalid_argument("--betas: '" + item + "' is not a positive number (expected e.g. 100,250,500)");
    }
    out.push_back(b);
  }
  if (out.empty()) throw std::invalid_argument("--betas: no value");
  return out;
}

namespace {

bool has(const std::vector<std::string>& args, const std::string& name) {
  return std::find(args.begin(), args.end(), name) != args.end();
}

}  // namespace

BetaSweepResult run_beta_sweep(const BetaSweepOptions& o) {
  if (!has(o.train_args, "--iterations") && !has(o.train_args, "--epochs")) {
    throw std::invalid_argument("give --iterations N or --epochs N");
  }
  for (const char* taken : {"--data", "--out", "--loss", "--beta"}) {
    if (has(o.train_args, taken)) {
      throw std::invalid_argument(std::string("sweep-beta sets ") + taken + " of its runs itself");
    }
  }
  // The evaluation runs the network where training did.
  std::vector<std::string> eval_args;
  for (std::size_t i = 0; i + 1 < o.train_args.size(); ++i) {
    if (o.train_args[i] == "--threads" || o.train_args[i] == "--device") {
      eval_args.insert(eval_args.end(), {o.train_args[i], o.train_args[i + 1]});
    }
  }
  StepRunner steps(o.geomloss, o.force);
  const BetaSweepFolders at{o.out};
  const std::string data = o.data.string();
  for (double beta : o.betas) {
    const std::string tag = BetaSweepFolders::tag(beta);
    const fs::path run = at.run(beta), eval = at.eval(beta);
    std::vector<std::string> train = {"train", "--data", data, "--out", run.string(), "--loss", "beta", "--beta",
                                      fmt::format("{:g}", beta)};
    train.insert(train.end(), o.train_args.begin(), o.train_args.end());
    steps.run("train " + tag, train, run, run / "summary.json");
    std::vector<std::string> evaluate = {"eval", "--data", data, "--run", run.string(), "--out", eval.string()};
    evaluate.insert(evaluate.end(), eval_args.begin(), eval_args.end());
    evaluate.push_back("--quiet");
    steps.run("eval " + tag, evaluate, eval, eval / "summary.json");
  }
  BetaSweepPoints read = read_beta_sweep_points(at, o.betas);
  BetaSweepResult result;
  result.points = std::move(read.points);
  result.unit = read.unit;
  result.plot = ev::plot_beta_sweep(result.points, "median error against beta", o.out / "beta_sweep", {}, result.unit);
  return result;
}

}  // namespace geomloss::experiments
