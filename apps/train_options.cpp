#include "train_options.h"

#include "geomloss/trainers/train_options.h"

namespace geomloss::apps {
namespace {

bool names_one_run(const std::string& name) {
  for (const char* n : {"data", "out", "loss", "beta", "dist-url", "rank", "world-size", "dist-backend",
                        "dist-timeout", "resume", "allow-other-dataset", "quiet"}) {
    if (name == n) return true;
  }
  return false;
}

}  // namespace

void add_train_run_options(CLI::App* cmd, trainers::TrainSettings& s) {
  cmd->add_option("--norm", s.norm, "Norm of the residuals: l1, l2, l2sq, huber[:delta], tukey[:c]")
      ->capture_default_str();
  cmd->add_option("--init", s.init, "Start from this run directory or checkpoint (fine-tuning; its backbone unless --backbone)");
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
  cmd->add_option("--lr-drop", s.lr_drop,
                  "The last FRACTION of each stage's iterations at a tenth of --lr (PyTorch's MultiStepLR, gamma "
                  "0.1; a separate --s-lr keeps its rate); 0: a constant rate, as the paper")
      ->check(CLI::Range(0.0, 0.99))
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
  cmd->add_option("--color-jitter", s.color_jitter,
                  "Each training image's random gain, gamma and colour cast of this strength (0.25: gain "
                  "0.75-1.25, gamma e^+-0.25, channels +-10 %), so lighting cannot tell sequences apart; 0: none, "
                  "as the paper")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--threads", s.threads, "Threads for the network (0: all cores)")->capture_default_str();
  cmd->add_option("--workers", s.workers, "Image decoding / augmentation threads")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  cmd->add_option("--device", s.device, "cpu, or cuda[:N] with a CUDA build of LibTorch")->capture_default_str();
  cmd->add_option("--seed", s.seed, "Seed of the initial weights, the batch order and the crops")
      ->capture_default_str();
  cmd->add_option("--s-g-init", s.s_g_init,
                  "weighted-reprojection: the initial log variance s_g of the reprojection term (default: the log "
                  "of the first batch's L_g, where L_g e^-s_g + s_g is smallest)");
  cmd->add_option("--points-per-image", s.points_per_image,
                  "Reprojection: visible points kept per image (deterministic subsample; 0: all)")
      ->capture_default_str();
  cmd->add_flag("--identity-intrinsics", s.identity_intrinsics,
                "Reprojection with K = I (the paper's option) instead of the crop's intrinsics");
  cmd->add_option("--reprojection-clip", s.reprojection_clip,
                  "Reprojection: a point counts when its projection by the prediction, by the label or by both "
                  "falls inside --reprojection-bounds (docs/losses.md, \"Which points count\")")
      ->check(CLI::IsMember({"prediction", "label", "both"}))
      ->capture_default_str();
  cmd->add_option("--reprojection-bounds", s.reprojection_bounds,
                  "Reprojection: the bounds are the crop the network sees, or the whole resized image")
      ->check(CLI::IsMember({"crop", "image"}))
      ->capture_default_str();
  cmd->add_option("--reprojection-mean", s.reprojection_mean,
                  "Reprojection: each image's loss is the mean over its used points, or their sum over the points "
                  "its label view shows (visible: a point pushed out of view no longer lowers the loss)")
      ->check(CLI::IsMember({"used", "visible"}))
      ->capture_default_str();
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
}

std::vector<std::string> given_train_run_options(const CLI::App& cmd) {
  std::vector<std::string> args;
  for (const std::string& name : trainers::train_option_names()) {
    if (names_one_run(name)) continue;
    const CLI::Option* option = cmd.get_option("--" + name);
    if (option->count() == 0) continue;
    if (trainers::is_train_flag(name)) {
      args.push_back("--" + name);
      continue;
    }
    for (const std::string& value : option->results()) args.insert(args.end(), {"--" + name, value});
  }
  return args;
}

}  // namespace geomloss::apps
