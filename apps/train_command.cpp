// `geomloss train`: trains or fine-tunes PoseNet with the paper's losses (trainers/).
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "commands.h"
#include "torch_commands.h"
#include "geomloss/trainers/distributed.h"
#include "geomloss/trainers/training.h"
#include "progress.h"

namespace geomloss::apps {
namespace {

namespace tr = geomloss::trainers;

struct TrainCliOptions {
  tr::TrainSettings s;
  std::string loss = "sigma";
  bool resume = false;
  bool quiet = false;
  std::string dist_url;
  int rank = 0, world_size = 1;
  std::string dist_backend;  // "": gloo, or nccl with --device cuda
  double dist_timeout = 300;
};

// This process's place in a data-parallel run: --dist-url with --rank and --world-size,
// else torchrun's environment, else one process.
tr::DistributedOptions distribution(const TrainCliOptions& o, const CLI::App& cmd) {
  const bool ranked = cmd.count("--rank") > 0 || cmd.count("--world-size") > 0;
  tr::DistributedOptions d;
  if (!o.dist_url.empty()) {
    if (cmd.count("--rank") == 0 || cmd.count("--world-size") == 0) {
      throw std::invalid_argument("--dist-url needs --rank and --world-size");
    }
    d = tr::distributed_from_url(o.dist_url, o.rank, o.world_size);
  } else if (ranked) {
    throw std::invalid_argument("--rank and --world-size go with --dist-url tcp://HOST:PORT (under torchrun or "
                                "`geomloss launch` the environment gives them)");
  } else if (auto env = tr::distributed_from_environment()) {
    d = *env;
  }
  d.backend = !o.dist_backend.empty() ? o.dist_backend : o.s.device.rfind("cuda", 0) == 0 ? "nccl" : "gloo";
  d.timeout_s = o.dist_timeout;
  if (d.distributed()) {
    const std::string why = tr::backend_unavailable(d.backend);
    if (!why.empty()) throw std::runtime_error("--dist-backend " + d.backend + ": " + why);
  }
  return d;
}

void run_train(TrainCliOptions& o, const CLI::App& cmd) {
  o.s.loss = tr::parse_loss(o.loss);
  const tr::DistributedOptions dist = distribution(o, cmd);
  // Rank 0 speaks for the run; the other ranks print only their errors.
  const bool lead = dist.rank == 0;
  if (!lead) o.quiet = true;
  if (dist.distributed() && lead) {
    std::cerr << fmt::format("train: data-parallel, {} ranks ({}, rendezvous at {}:{}); --batch {} is split over them\n",
                             dist.world_size, dist.backend, dist.host, dist.port, o.s.batch);
  }
  if (o.resume && lead) {
    for (const char* name : {"--data", "--loss", "--beta", "--norm", "--init", "--backbone", "--pretrained",
                             "--batch", "--lr", "--resize", "--crop", "--seed", "--freeze-batch-norm"}) {
      if (cmd.count(name) > 0) {
        std::cerr << "train: note: " << name << " is ignored with --resume (the run keeps its settings.json)\n";
      }
    }
  }
  std::unique_ptr<ProgressLine> progress;
  tr::TrainHooks hooks;
  hooks.message = [&](const std::string& m) { std::cerr << "train: " << m << "\n"; };
  hooks.started = [&](std::int64_t first, std::int64_t total) {
    if (o.quiet) return;
    progress = std::make_unique<ProgressLine>("train", "trained", "iterations", "it/s", static_cast<std::size_t>(total));
    progress->set_start(static_cast<std::size_t>(first));
  };
  hooks.progress = [&](const tr::TrainProgress& p) {
    if (!progress) return;
    std::string detail = fmt::format("{} loss {:.4g}", p.stage, p.loss);
    if (p.has_s) detail += fmt::format(", s_x {:.3f}, s_q {:.3f}", p.s_x, p.s_q);
    detail += fmt::format(", {:.1f} img/s", p.images_per_s);
    progress->update(static_cast<std::size_t>(p.iteration), detail);
  };
  const tr::TrainResult r = tr::train(o.s, o.resume, hooks, dist);
  if (progress) progress->finish();
  if (r.status == tr::RunStatus::kDiverged && !lead) throw std::runtime_error("training diverged (see rank 0's summary.json)");
  if (!lead) return;
  std::cout << fmt::format("run: {}\n", o.s.out.string());
  for (const auto& st : r.stages) {
    std::cout << fmt::format("  {}: {} after {} iterations in {:.1f} s ({:.2f} s per epoch)", st.loss, tr::status_name(st.status),
                             st.iterations, st.seconds, st.seconds_per_epoch);
    if (st.final.contains("loss")) std::cout << fmt::format(", final loss {:.5g}", st.final["loss"].get<double>());
    std::cout << "\n";
    if (!st.message.empty()) std::cout << "    " << st.message << "\n";
  }
  if (!r.final_checkpoint.empty()) std::cout << "  checkpoint: " << r.final_checkpoint.string() << "\n";
  std::cout << "  log: " << (o.s.out / "log.jsonl").string() << ", summary: " << (o.s.out / "summary.json").string()
            << "\n";
  if (r.status == tr::RunStatus::kDiverged) throw std::runtime_error("training diverged (see summary.json)");
}

}  // namespace

void add_train_command(CLI::App& app) {
  auto o = std::make_shared<TrainCliOptions>();
  tr::TrainSettings& s = o->s;
  CLI::App* cmd = app.add_subcommand("train", torch_command_description("train"));
  cmd->add_option("--data", s.data, "Dataset directory (geomloss import / synth)")->required();
  cmd->add_option("--out", s.out, "Run directory to write (log.jsonl, checkpoints/, summary.json)")->required();
  cmd->add_option("--loss", o->loss,
                  "beta: L_x + beta L_q; sigma: learned weighting L_x e^-s_x + s_x + L_q e^-s_q + s_q; "
                  "reprojection: mean reprojection error of the visible scene points")
      ->check(CLI::IsMember({"beta", "sigma", "reprojection"}))
      ->capture_default_str();
  cmd->add_option("--beta", s.beta, "Weight of L_q in the beta loss (paper: 120-750 indoor, 250-2000 outdoor)")
      ->capture_default_str();
  cmd->add_option("--norm", s.norm, "Norm of the residuals: l1, l2, l2sq, huber[:delta], tukey[:c]")
      ->capture_default_str();
  cmd->add_option("--init", s.init, "Start from this run directory or checkpoint (fine-tuning)");
  cmd->add_flag("--two-step", s.two_step,
                "With --loss reprojection: train sigma for --iterations, then fine-tune with reprojection for "
                "--finetune-iterations (the paper's two-step scheme)");
  cmd->add_option("--finetune-iterations", s.finetune_iterations,
                  "With --two-step: iterations of the reprojection stage (0: as many as --iterations)")
      ->capture_default_str();
  cmd->add_option("--backbone", s.backbone, "googlenet, resnet18, resnet34 or compact (fast on CPUs)")
      ->check(CLI::IsMember({"googlenet", "resnet18", "resnet34", "compact"}))
      ->capture_default_str();
  cmd->add_option("--pretrained", s.pretrained,
                  "Backbone weights (scripts/export_torchvision_weights.py; docs/training.md)");
  cmd->add_option("--batch", s.batch, "Images per batch")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--lr", s.lr, "Adam learning rate")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--s-lr", s.s_lr,
                  "Sigma: Adam rate of the log variances s_x, s_q (0: --lr, the paper's shared rate; Adam moves "
                  "them about this much per step)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  auto* iterations = cmd->add_option("--iterations", s.iterations, "Iterations (per stage with --two-step)")
                         ->check(CLI::PositiveNumber);
  auto* epochs = cmd->add_option("--epochs", s.epochs, "Epochs, when --iterations is not given")
                     ->check(CLI::PositiveNumber);
  iterations->excludes(epochs);
  cmd->add_flag("--until-converged", s.until_converged,
                "Stop each stage once the smoothed training loss stops falling (--patience, --min-improvement); "
                "--iterations / --epochs are then the cap");
  cmd->add_option("--patience", s.patience,
                  "With --until-converged: iterations without a --min-improvement fall that end a stage")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--min-improvement", s.min_improvement,
                  "With --until-converged: the relative fall of the smoothed loss that counts as progress")
      ->check(CLI::Range(0.0, 0.99))
      ->capture_default_str();
  cmd->add_option("--resize", s.resize, "Shortest image side after resizing (pixels)")
      ->check(CLI::Range(32, 4096))
      ->capture_default_str();
  cmd->add_option("--crop", s.crop, "Square crop size (random for training, centre for evaluation)")
      ->check(CLI::Range(32, 4096))
      ->capture_default_str();
  cmd->add_option("--threads", s.threads, "Threads for the network (0: all cores)")->capture_default_str();
  cmd->add_option("--workers", s.workers, "Image decoding / augmentation threads")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  cmd->add_option("--device", s.device, "cpu, or cuda[:N] with a CUDA build of LibTorch")->capture_default_str();
  cmd->add_option("--seed", s.seed, "Seed of the initial weights, the batch order and the crops")
      ->capture_default_str();
  cmd->add_option("--points-per-image", s.points_per_image,
                  "Reprojection: visible points kept per image (deterministic subsample; 0: all)")
      ->capture_default_str();
  cmd->add_flag("--identity-intrinsics", s.identity_intrinsics,
                "Reprojection with K = I (the paper's option) instead of the crop's intrinsics");
  cmd->add_flag("--freeze-batch-norm", s.freeze_batch_norm,
                "Batch norm uses its running statistics and leaves them unchanged (scale and shift still train): no "
                "batch statistics, so data-parallel ranks compute exactly the one-process step");
  cmd->add_option("--log-every", s.log_every, "Iterations between log.jsonl lines (each the mean since the last)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--checkpoint-every", s.checkpoint_every, "Iterations between checkpoints")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--cache-mib", s.cache_mib, "Memory for resized images kept between epochs (MiB)")
      ->capture_default_str();
  cmd->add_option("--dist-url", o->dist_url,
                  "Data-parallel: the rendezvous tcp://HOST:PORT (rank 0 listens there), with --rank and "
                  "--world-size; without it torchrun's RANK, WORLD_SIZE, MASTER_ADDR, MASTER_PORT are used when set "
                  "(docs/training.md)");
  cmd->add_option("--rank", o->rank, "With --dist-url: this process's rank in [0, --world-size)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--world-size", o->world_size, "With --dist-url: the number of ranks; --batch is split over them")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--dist-backend", o->dist_backend,
                  "Data-parallel collectives: gloo (CPU) or nccl (a CUDA LibTorch); default gloo, nccl with --device "
                  "cuda")
      ->check(CLI::IsMember({"gloo", "nccl"}));
  cmd->add_option("--dist-timeout", o->dist_timeout,
                  "Data-parallel: seconds for all ranks to join and for any one collective; a rank that dies is "
                  "named within about 15 s by the heartbeat")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_flag("--resume", o->resume, "Continue the run in --out from its latest checkpoint, exactly");
  cmd->add_flag("--allow-other-dataset", s.allow_other_dataset,
                "Fine-tune (--init) or resume a network trained on a dataset with another fingerprint (other "
                "images, labels or split); refused otherwise");
  cmd->add_flag("--quiet", o->quiet, "No progress line");
  cmd->callback([o, cmd] {
    if (!o->resume && o->s.iterations == 0 && !(o->s.epochs > 0)) o->s.epochs = 100;
    run_train(*o, *cmd);
  });
}

}  // namespace geomloss::apps
