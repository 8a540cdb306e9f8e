#include "geomloss/experiments/experiment_steps.h"

#include <algorithm>

#include <fmt/format.h>

#include "geomloss/experiments/run_length.h"

namespace geomloss::experiments {

namespace fs = std::filesystem;

namespace {

std::string seed_folder(std::uint64_t seed) { return "seed-" + std::to_string(seed); }

std::string join(const std::vector<std::string>& args) {
  std::string s;
  for (const auto& a : args) s += (s.empty() ? "" : " ") + a;
  return s;
}

ExperimentStep command_step(std::string name, std::vector<std::string> args, fs::path out, fs::path done) {
  ExperimentStep s;
  s.name = std::move(name);
  s.head = std::move(args);
  s.out = std::move(out);
  s.done = std::move(done);
  return s;
}

ExperimentStep training_step(std::string name, std::vector<std::string> head, TrainOptions train,
                             const std::string& threads, const fs::path& run) {
  ExperimentStep s = command_step(std::move(name), std::move(head), run, run / "summary.json");
  s.train = std::move(train);
  s.tail = {"--threads", threads, "--quiet", "--out", run.string()};
  s.kind = StepKind::kTraining;
  return s;
}

}  // namespace

fs::path ExperimentLayout::data(const std::string& dataset) const { return root / "data" / dataset; }
fs::path ExperimentLayout::pretraining(const std::string& name) const { return root / "pretraining" / name; }
fs::path ExperimentLayout::run(const std::string& dataset, std::uint64_t seed, const std::string& method) const {
  return root / "runs" / dataset / seed_folder(seed) / method;
}
fs::path ExperimentLayout::eval(const std::string& dataset, const PlanMethod& m, std::uint64_t seed) const {
  return m.uses_seed() ? root / "evals" / dataset / seed_folder(seed) / m.name : root / "evals" / dataset / m.name;
}
fs::path ExperimentLayout::train_eval(const std::string& dataset, const PlanMethod& m, std::uint64_t seed) const {
  return root / "evals-train" / dataset / seed_folder(seed) / m.name;
}
BetaSweepFolders ExperimentLayout::figure2() const { return {root / "figure2"}; }

fs::path dataset_dir(const PlanDataset& d, const ExperimentLayout& at) {
  return d.dir ? fs::absolute(*d.dir).lexically_normal() : at.data(d.name);
}

std::vector<std::string> ExperimentStep::args() const {
  TrainOptions options = train;
  if (!iterations_of.empty()) options.set("iterations", iterations_run(iterations_of));
  std::vector<std::string> a = head;
  const std::vector<std::string> t = options.args();
  a.insert(a.end(), t.begin(), t.end());
  a.insert(a.end(), tail.begin(), tail.end());
  return a;
}

std::string ExperimentStep::preview() const {
  std::vector<std::string> t = train.args();
  if (!iterations_of.empty()) {
    // In its place when the plan's options hold one (GivenTrainOptions::set keeps it), else last.
    const std::string unknown = "<as many as " + iterations_of.string() + " took>";
    const auto it = std::find(t.begin(), t.end(), "--iterations");
    if (it != t.end()) *(it + 1) = unknown;
    else t.insert(t.end(), {"--iterations", unknown});
  }
  std::vector<std::string> a = head;
  a.insert(a.end(), t.begin(), t.end());
  a.insert(a.end(), tail.begin(), tail.end());
  return "geomloss " + join(a);
}

std::vector<ExperimentStep> experiment_steps(const Plan& plan, const ExperimentLayout& at, int threads_count) {
  const std::string threads = std::to_string(threads_count);
  std::vector<ExperimentStep> steps;

  // 1. Datasets.
  for (const PlanDataset& d : plan.datasets) {
    if (!d.synth) continue;
    const fs::path dir = at.data(d.name);
    std::vector<std::string> args = {"synth"};
    args.insert(args.end(), d.synth->args.begin(), d.synth->args.end());
    args.insert(args.end(), {"--out", dir.string(), "--preview", "--overwrite", "--threads", threads, "--quiet"});
    steps.push_back(command_step(d.name + ": synthesise", args, dir, dir / "metadata.json"));
  }

  // 2. Pretrained backbones: each job's scenes, then the pretraining on all of them.
  for (const PlanPretraining& p : plan.pretraining) {
    std::vector<std::string> args = {"pretrain"};
    for (std::size_t k = 0; k < p.datasets.size(); ++k) {
      const fs::path dir = at.pretraining(p.name) / ("data-" + std::to_string(k + 1));
      std::vector<std::string> synth = {"synth"};
      synth.insert(synth.end(), p.datasets[k].args.begin(), p.datasets[k].args.end());
      synth.insert(synth.end(), {"--out", dir.string(), "--overwrite", "--threads", threads, "--quiet"});
      steps.push_back(command_step("pretraining " + p.name + ": synthesise scene " + std::to_string(k + 1), synth, dir,
                                   dir / "metadata.json"));
      args.insert(args.end(), {"--data", dir.string()});
    }
    const fs::path file = at.pretraining(p.name) / "weights" / "weights.pt";
    ExperimentStep s = command_step("pretraining " + p.name, args, file.parent_path(), file);
    s.train = p.train;
    s.tail = {"--out", file.string(), "--threads", threads, "--quiet"};
    steps.push_back(std::move(s));
  }

  // 3. Methods, seed by seed.
  const bool train_split = std::find(plan.splits.begin(), plan.splits.end(), "train") != plan.splits.end();
  for (const PlanDataset& d : plan.datasets) {
    const std::string data_dir = dataset_dir(d, at).string();
    for (const PlanMethod& m : plan.methods) {
      if (!m.uses_seed()) {
        const fs::path eval = at.eval(d.name, m, 0);
        std::vector<std::string> args;
        if (m.kind == MethodKind::kMeanPose) args = {"eval", "--data", data_dir, "--mean-pose"};
        else if (m.kind == MethodKind::kRetrieval) args = {"localize", "--retrieval", "--data", data_dir};
        else args = {"localize", "--data", data_dir, "--threads", threads, "--quiet"};
        args.insert(args.end(), {"--out", eval.string(), "--scene", d.name});
        steps.push_back(command_step(d.name + ": " + m.name, args, eval, eval / "summary.json"));
        continue;
      }
      for (std::uint64_t seed : plan.seeds) {
        const fs::path run = at.run(d.name, seed, m.name);
        std::vector<std::string> head = {"train", "--data", data_dir, "--loss", m.loss, "--seed", std::to_string(seed)};
        if (!m.init.empty()) head.insert(head.end(), {"--init", at.run(d.name, seed, m.init).string()});
        if (!m.pretrained.empty()) {
          head.insert(head.end(), {"--pretrained", (at.pretraining(m.pretrained) / "weights" / "weights.pt").string()});
        }
        const std::string tag = fmt::format("{}: {} (seed {})", d.name, m.name, seed);
        ExperimentStep train = training_step(tag + ": train", head, plan.train_options(m), threads, run);
        // The equal-budget control of a run until converged: as long as that run of this seed took.
        if (!m.iterations_of.empty()) train.iterations_of = at.run(d.name, seed, m.iterations_of);
        steps.push_back(std::move(train));
        // The run evaluated on a split (none for the test split: its command line, the cache key, has no --split).
        const auto evaluate = [&](const std::string& step, const std::string& split, const fs::path& out) {
          std::vector<std::string> args = {"eval", "--data", data_dir, "--run", run.string()};
          if (!split.empty()) args.insert(args.end(), {"--split", split});
          args.insert(args.end(), {"--out", out.string(), "--scene", d.name, "--label", m.label, "--threads", threads,
                                   "--quiet"});
          steps.push_back(command_step(tag + ": " + step, args, out, out / "summary.json"));
        };
        evaluate("eval", "", at.eval(d.name, m, seed));
        if (train_split) evaluate("eval on the training images", "train", at.train_eval(d.name, m, seed));
      }
    }
  }

  // 4. Figure 2: one beta run per beta on one dataset, the first seed.
  if (plan.figure2) {
    const PlanFigure2& f = *plan.figure2;
    const auto d = std::find_if(plan.datasets.begin(), plan.datasets.end(),
                                [&](const PlanDataset& pd) { return pd.name == f.dataset; });
    const std::string data_dir = dataset_dir(*d, at).string();
    const TrainOptions options = plan.train.merged(f.train);
    for (double beta : f.betas) {
      const std::string tag = BetaSweepFolders::tag(beta);
      const fs::path run = at.figure2().run(beta), eval = at.figure2().eval(beta);
      // The sweep's beta last, wherever the plan's options had one.
      TrainOptions with_beta = options;
      with_beta.erase("beta");
      with_beta.set("beta", beta);
      std::vector<std::string> head = {"train", "--data", data_dir, "--loss", "beta", "--seed",
                                       std::to_string(plan.seeds.front())};
      steps.push_back(training_step("figure 2: " + tag + ": train", head, with_beta, threads, run));
      steps.push_back(command_step("figure 2: " + tag + ": eval",
                                   {"eval", "--data", data_dir, "--run", run.string(), "--out", eval.string(), "--scene",
                                    f.dataset, "--threads", threads, "--quiet"},
                                   eval, eval / "summary.json"));
    }
  }
  return steps;
}

}  // namespace geomloss::experiments
