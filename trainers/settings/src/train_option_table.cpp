#include "geomloss/trainers/train_option_table.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <system_error>

namespace geomloss::trainers {
namespace {

using Option = TrainOption;
using Scope = TrainOption::Scope;
using Kind = TrainOption::Kind;
using Check = TrainOption::Check;
using S = TrainSettings;

Check positive() { return {Check::Type::kPositive, 0, 0, {}}; }
Check non_negative() { return {Check::Type::kNonNegative, 0, 0, {}}; }
// CLI11 names a range by its type (INT or FLOAT): integral ranges keep integral bounds.
Check range(double lo, double hi) { return {Check::Type::kRange, lo, hi, {}}; }
Check one_of(std::vector<std::string> members) { return {Check::Type::kMembers, 0, 0, std::move(members)}; }

// An option that fills a setting.
template <typename T>
Option setting(const char* name, T S::*member, std::string help, Check check = {}, Scope scope = Scope::kRun) {
  Option o;
  o.name = name;
  o.scope = scope;
  o.member = member;
  if constexpr (std::is_same_v<T, bool>) o.kind = Kind::kFlag;
  else if constexpr (std::is_same_v<T, std::string> || std::is_same_v<T, std::filesystem::path> ||
                     std::is_same_v<T, LossKind>) o.kind = Kind::kWord;
  else o.kind = Kind::kNumber;
  o.help = std::move(help);
  o.check = std::move(check);
  o.show_default = o.kind != Kind::kFlag;
  return o;
}

// An option of one process's command line that is not a setting.
Option process(const char* name, Kind kind) {
  Option o;
  o.name = name;
  o.scope = Scope::kProcess;
  o.kind = kind;
  o.stored = false;
  return o;
}

template <typename T>
Option stored_only(const char* name, T S::*member) {
  Option o = setting(name, member, "", {}, Scope::kStoredOnly);
  o.show_default = false;
  return o;
}

Option& no_default(Option&& o) {
  o.show_default = false;
  return o;
}

std::vector<Option> make_table() {
  std::vector<Option> t;
  auto add = [&](Option o) -> Option& { return t.emplace_back(std::move(o)); };
  Option& data = add(setting("data", &S::data, "Dataset directory (geomloss import / synth)", {}, Scope::kTrain));
  data.show_default = false;
  data.rank_local = true;
  Option& out = add(setting("out", &S::out, "Run directory to write (log.jsonl, checkpoints/, summary.json)", {},
                            Scope::kTrain));
  out.show_default = false;
  out.rank_local = true;
  out.resume_may_change = true;  // it names the run that resumes
  add(setting("loss", &S::loss,
              "beta: L_x + beta L_q; sigma: learned weighting L_x e^-s_x + s_x + L_q e^-s_q + s_q; "
              "reprojection: mean reprojection error of the visible scene points; weighted-reprojection: "
              "L_g e^-s_g + s_g + the sigma terms, all three weights learned (Kendall, Gal & Cipolla 2018)",
              one_of({"beta", "sigma", "reprojection", "weighted-reprojection"}), Scope::kTrain));
  add(setting("beta", &S::beta, "Weight of L_q in the beta loss (paper: 120-750 indoor, 250-2000 outdoor)", {},
              Scope::kTrain));
  add(setting("norm", &S::norm, "Norm of the residuals: l1, l2, l2sq, huber[:delta], tukey[:c]"));
  add(no_default(setting("init", &S::init,
                         "Start from this run directory or checkpoint (fine-tuning; its backbone unless --backbone)")))
      .null_when_empty = true;
  add(setting("two-step", &S::two_step,
              "With --loss reprojection: train sigma for --iterations, then fine-tune with reprojection for "
              "--finetune-iterations (the paper's two-step scheme)"));
  add(setting("finetune-iterations", &S::finetune_iterations,
              "With --two-step: iterations of the reprojection stage (0: as many as --iterations)"));
  add(setting("backbone", &S::backbone, "googlenet, resnet18, resnet34 or compact (fast on CPUs)",
              one_of({"googlenet", "resnet18", "resnet34", "compact"})));
  add(no_default(setting("pretrained", &S::pretrained,
                         "Backbone weights (scripts/export_torchvision_weights.py; docs/training.md)")))
      .null_when_empty = true;
  add(setting("batch", &S::batch, "Images per batch", positive()));
  add(setting("lr", &S::lr, "Adam learning rate", positive()));
  add(setting("s-lr", &S::s_lr,
              "Sigma: Adam rate of the log variances s_x, s_q (0: --lr, the paper's shared rate; Adam moves "
              "them about this much per step)",
              non_negative()));
  add(setting("lr-drop", &S::lr_drop,
              "The last FRACTION of each stage's iterations at a tenth of --lr (PyTorch's MultiStepLR, gamma "
              "0.1; a separate --s-lr keeps its rate); 0: a constant rate, as the paper",
              range(0.0, 0.99)));
  add(no_default(setting("iterations", &S::iterations, "Iterations (per stage with --two-step)", positive())))
      .resume_may_change = true;
  add(no_default(setting("epochs", &S::epochs, "Epochs, when --iterations is not given", positive())))
      .resume_may_change = true;
  add(setting("until-converged", &S::until_converged,
              "Stop each stage once the smoothed training loss stops falling (--patience, --min-improvement); "
              "--iterations / --epochs are then the cap"));
  add(setting("patience", &S::patience,
              "With --until-converged: iterations without a --min-improvement fall that end a stage", positive()));
  add(setting("min-improvement", &S::min_improvement,
              "With --until-converged: the relative fall of the smoothed loss that counts as progress",
              range(0.0, 0.99)));
  add(setting("resize", &S::resize, "Shortest image side after resizing (pixels)", range(32, 4096)));
  add(setting("crop", &S::crop, "Square crop size (random for training, centre for evaluation)", range(32, 4096)));
  add(setting("color-jitter", &S::color_jitter,
              "Each training image's random gain, gamma and colour cast of this strength (0.25: gain "
              "0.75-1.25, gamma e^+-0.25, channels +-10 %), so lighting cannot tell sequences apart; 0: none, "
              "as the paper",
              range(0.0, 1.0)));
  Option& threads = add(setting("threads", &S::threads, "Threads for the network (0: OMP_NUM_THREADS where set, else all cores)"));
  threads.resume_may_change = threads.rank_local = true;
  Option& workers = add(setting("workers", &S::workers, "Image decoding / augmentation threads", range(1, 64)));
  workers.resume_may_change = workers.rank_local = true;
  Option& device = add(setting("device", &S::device, "cpu, or cuda[:N] with a CUDA build of LibTorch"));
  device.resume_may_change = device.rank_local = true;
  add(setting("seed", &S::seed, "Seed of the initial weights, the batch order and the crops"));
  add(no_default(setting("s-g-init", &S::s_g_init,
                         "weighted-reprojection: the initial log variance s_g of the reprojection term (default: the "
                         "log of the first batch's L_g, where L_g e^-s_g + s_g is smallest)")))
      .null_when_empty = true;
  add(setting("points-per-image", &S::points_per_image,
              "Reprojection: visible points kept per image (deterministic subsample; 0: all)"));
  add(setting("identity-intrinsics", &S::identity_intrinsics,
              "Reprojection with K = I (the paper's option) instead of the crop's intrinsics"));
  add(setting("reprojection-clip", &S::reprojection_clip,
              "Reprojection: a point counts when its projection by the prediction, by the label or by both "
              "falls inside --reprojection-bounds (docs/losses.md, \"Which points count\")",
              one_of({"prediction", "label", "both"})));
  add(setting("reprojection-bounds", &S::reprojection_bounds,
              "Reprojection: the bounds are the crop the network sees, or the whole resized image",
              one_of({"crop", "image"})));
  add(setting("reprojection-mean", &S::reprojection_mean,
              "Reprojection: each image's loss is the mean over its used points, or their sum over the points "
              "its label view shows (visible: a point pushed out of view no longer lowers the loss)",
              one_of({"used", "visible"})));
  add(setting("freeze-batch-norm", &S::freeze_batch_norm,
              "Batch norm uses its running statistics and leaves them unchanged (scale and shift still train): no "
              "batch statistics, so data-parallel ranks compute exactly the one-process step"));
  add(setting("log-every", &S::log_every, "Iterations between log.jsonl lines (each the mean since the last)",
              positive()));
  add(setting("checkpoint-every", &S::checkpoint_every, "Iterations between checkpoints", positive()));
  add(setting("cache-mib", &S::cache_mib, "Memory for resized images kept between epochs (MiB)"));
  add(process("dist-url", Kind::kWord));
  add(process("rank", Kind::kNumber));
  add(process("world-size", Kind::kNumber));
  add(process("dist-backend", Kind::kWord));
  add(process("dist-timeout", Kind::kNumber));
  add(process("resume", Kind::kFlag));
  add(process("overwrite", Kind::kFlag));
  Option& other = add(setting("allow-other-dataset", &S::allow_other_dataset,
                              "Fine-tune (--init) or resume a network trained on a dataset with another fingerprint "
                              "(other images, labels or split); refused otherwise",
                              {}, Scope::kTrain));
  other.stored = false;
  other.resume_may_change = other.rank_local = true;
  add(process("quiet", Kind::kFlag));
  add(stored_only("s-x-init", &S::s_x_init));
  add(stored_only("s-q-init", &S::s_q_init));
  add(stored_only("margin", &S::margin));
  add(stored_only("dataset-fingerprint", &S::dataset_fingerprint));
  return t;
}

}  // namespace

std::string TrainOption::json_key() const {
  std::string key = name;
  std::replace(key.begin(), key.end(), '-', '_');
  return key;
}

nlohmann::json TrainOption::get(const TrainSettings& s) const {
  return std::visit(
      [&](auto member) -> nlohmann::json {
        using M = decltype(member);
        if constexpr (std::is_same_v<M, std::monostate>) {
          return nullptr;
        } else {
          const auto& v = s.*member;
          using T = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<T, LossKind>) return loss_name(v);
          else if constexpr (std::is_same_v<T, std::filesystem::path>) return v.string();
          else if constexpr (std::is_same_v<T, std::string>) {
            if (null_when_empty && v.empty()) return nullptr;
            return v;
          } else if constexpr (std::is_same_v<T, double>) {
            if (null_when_empty && std::isnan(v)) return nullptr;
            return v;
          } else {
            return v;
          }
        }
      },
      member);
}

void TrainOption::set(TrainSettings& s, const nlohmann::json& value) const {
  std::visit(
      [&](auto member) {
        using M = decltype(member);
        if constexpr (!std::is_same_v<M, std::monostate>) {
          auto& v = s.*member;
          using T = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<T, LossKind>) {
            v = parse_loss(value.get<std::string>());
          } else if constexpr (std::is_same_v<T, std::filesystem::path> || std::is_same_v<T, std::string>) {
            v = value.is_null() ? std::string() : value.get<std::string>();  // null: an empty init or pretrained
          } else if constexpr (std::is_same_v<T, double>) {
            v = null_when_empty && !value.is_number() ? std::numeric_limits<double>::quiet_NaN() : value.get<double>();
          } else {
            v = value.get<T>();
          }
        }
      },
      member);
}

const std::vector<TrainOption>& train_option_table() {
  static const std::vector<TrainOption> table = make_table();
  return table;
}

const TrainOption* find_train_option(const std::string& name) {
  for (const TrainOption& o : train_option_table()) {
    if (o.name == name || o.json_key() == name) return &o;
  }
  return nullptr;
}

const std::vector<std::string>& train_option_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const TrainOption& o : train_option_table()) {
      if (o.scope != TrainOption::Scope::kStoredOnly) n.push_back(o.name);
    }
    return n;
  }();
  return names;
}

const std::vector<std::string>& pretrain_option_names() {
  static const std::vector<std::string> names = {"data",   "out",  "backbone", "iterations", "batch",   "lr",
                                                 "resize", "crop", "seed",     "threads",    "workers", "quiet"};
  return names;
}

bool is_train_flag(const std::string& name) {
  const TrainOption* o = find_train_option(name);
  return o != nullptr && o->scope != TrainOption::Scope::kStoredOnly && o->kind == TrainOption::Kind::kFlag;
}

bool is_train_number(const std::string& name) {
  const TrainOption* o = find_train_option(name);
  return o != nullptr && o->scope != TrainOption::Scope::kStoredOnly && o->kind == TrainOption::Kind::kNumber;
}

namespace {

// The file a path names, written one way ("data", "./data/", an absolute path or a link to it).
std::filesystem::path resolved(const std::filesystem::path& p) {
  std::error_code e;
  std::filesystem::path r = std::filesystem::weakly_canonical(std::filesystem::absolute(p), e);
  if (e) r = p.lexically_normal();
  return r.has_filename() ? r : r.parent_path();
}

bool same_file(const std::filesystem::path& a, const std::filesystem::path& b) { return resolved(a) == resolved(b); }

}  // namespace

std::vector<std::string> resume_conflicts(const TrainSettings& given, const TrainSettings& stored,
                                          const std::vector<std::string>& given_names) {
  std::vector<std::string> conflicts;
  for (const TrainOption& o : train_option_table()) {
    if (!o.stored || o.resume_may_change || o.scope == TrainOption::Scope::kStoredOnly) continue;
    if (std::find(given_names.begin(), given_names.end(), o.name) == given_names.end()) continue;
    const auto* path = std::get_if<std::filesystem::path TrainSettings::*>(&o.member);
    if (path != nullptr ? same_file(given.**path, stored.**path) : o.get(given) == o.get(stored)) continue;
    const auto text = [](const nlohmann::json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); };
    conflicts.push_back("--" + o.name + " " + text(o.get(given)) + " (the run has " + text(o.get(stored)) + ")");
  }
  return conflicts;
}

}  // namespace geomloss::trainers
