#include "geomloss/experiments/beta_sweep.h"

#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include "geomloss/experiments/step_runner.h"

namespace geomloss::experiments {

namespace fs = std::filesystem;
namespace ev = geomloss::evaluation;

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

BetaSweepResult run_beta_sweep(const BetaSweepOptions& o) {
  if (o.iterations.empty() && o.epochs.empty()) throw std::invalid_argument("give --iterations N or --epochs N");
  StepRunner steps(o.geomloss, o.force);
  const fs::path& root = o.out;
  const std::string data = o.data.string();
  BetaSweepResult result;
  for (double beta : o.betas) {
    const std::string tag = fmt::format("beta-{:g}", beta);
    const fs::path run = root / "runs" / tag, eval = root / "evals" / tag;
    std::vector<std::string> args = {"train", "--data", data, "--out", run.string(), "--loss", "beta", "--beta",
                                     fmt::format("{:g}", beta), "--norm", o.norm, "--backbone", o.backbone,
                                     "--batch", o.batch, "--lr", o.lr, "--resize", o.resize, "--crop", o.crop,
                                     "--threads", o.threads, "--seed", o.seed};
    if (!o.iterations.empty()) args.insert(args.end(), {"--iterations", o.iterations});
    else args.insert(args.end(), {"--epochs", o.epochs});
    steps.run("train " + tag, args, run, run / "summary.json");
    steps.run("eval " + tag,
              {"eval", "--data", data, "--run", run.string(), "--out", eval.string(), "--threads", o.threads,
               "--quiet"},
              eval, eval / "summary.json");
    result.points.emplace_back(beta, ev::summarize(ev::read_eval_dir(eval).results));
  }
  result.plot = ev::plot_beta_sweep(result.points, "median error against beta", root / "beta_sweep");
  return result;
}

}  // namespace geomloss::experiments
