#include "geomloss/experiments/plan.h"

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include "geomloss/sfm/errors.h"
#include "geomloss/trainers/train_option_table.h"
#include "geomloss/util/text_files.h"
#include "shipped_plans.h"

namespace geomloss::experiments {
namespace {

using json = nlohmann::json;

// Reads one plan, naming the field of every problem.
class PlanReader {
 public:
  explicit PlanReader(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw sfm::FormatError(path_, field.empty() ? what : field + ": " + what);
  }

  const json& at(const json& object, const std::string& field, const char* key) const {
    const auto it = object.find(key);
    if (it == object.end()) fail(field, std::string("missing key '") + key + "'");
    return *it;
  }
  std::string string_at(const json& object, const std::string& field, const char* key) const {
    const json& v = at(object, field, key);
    if (!v.is_string() || v.get<std::string>().empty()) fail(join(field, key), "expected a non-empty string");
    return v.get<std::string>();
  }
  std::string optional_string(const json& object, const std::string& field, const char* key) const {
    if (!object.contains(key)) return "";
    return string_at(object, field, key);
  }
  const json& object_at(const json& parent, const std::string& field, const char* key) const {
    const json& v = at(parent, field, key);
    if (!v.is_object()) fail(join(field, key), "expected an object");
    return v;
  }
  const json& array_at(const json& parent, const std::string& field, const char* key) const {
    const json& v = at(parent, field, key);
    if (!v.is_array()) fail(join(field, key), "expected an array");
    return v;
  }
  void only_keys(const json& object, const std::string& field, std::initializer_list<const char*> keys) const {
    for (const auto& [key, value] : object.items()) {
      if (std::none_of(keys.begin(), keys.end(), [&](const char* k) { return key == k; })) {
        std::string list;
        for (const char* k : keys) list += (list.empty() ? "" : ", ") + std::string(k);
        fail(join(field, key.c_str()), "unknown key (expected one of " + list + ")");
      }
    }
  }
  static std::string join(const std::string& field, const char* key) {
    return field.empty() ? std::string(key) : field + "." + key;
  }
  static std::string index(const std::string& field, std::size_t i) { return field + "[" + std::to_string(i) + "]"; }

  // A JSON value as command-line text: numbers as written by %.17g (integers as integers).
  std::string option_text(const json& v, const std::string& field) const {
    if (v.is_string()) return v.get<std::string>();
    if (v.is_number_integer()) return std::to_string(v.get<std::int64_t>());
    if (v.is_number_unsigned()) return std::to_string(v.get<std::uint64_t>());
    if (v.is_number_float()) return fmt::format("{:g}", v.get<double>());
    fail(field, "expected a string or a number");
  }

  // The options of `geomloss COMMAND` (train, or pretrain with its own, shorter list), typed and
  // checked by train's option table.
  TrainOptions train_options(const json& object, const std::string& field, const std::string& command = "train") const {
    if (!object.is_object()) fail(field, "expected an object of `geomloss " + command + "` options");
    TrainOptions out;
    const auto& names = command == "pretrain" ? trainers::pretrain_option_names() : trainers::train_option_names();
    for (const auto& [key, value] : object.items()) {
      std::string name = key;
      std::replace(name.begin(), name.end(), '_', '-');
      const std::string f = join(field, key.c_str());
      if (std::find(names.begin(), names.end(), name) == names.end()) {
        fail(f, "not a `geomloss " + command + "` option (see geomloss " + command + " --help)");
      }
      if (name == "data" || name == "out" || name == "loss" || name == "init" || name == "resume" ||
          name == "seed" || name == "pretrained") {
        fail(f, "set by the experiment (per dataset, method and seed), not by the plan");
      }
      try {
        out.set(name, value);
      } catch (const std::invalid_argument& e) {
        fail(f, e.what());
      }
    }
    return out;
  }

  PlanSynth synth(const json& object, const std::string& field) const {
    if (!object.is_object()) fail(field, "expected an object of `geomloss synth` options");
    PlanSynth s;
    if (!object.contains("preset")) fail(field, "missing key 'preset'");
    for (const auto& [key, value] : object.items()) {
      std::string name = key;
      std::replace(name.begin(), name.end(), '_', '-');
      if (name == "out" || name == "overwrite") fail(join(field, key.c_str()), "set by the experiment");
      if (value.is_boolean()) {
        if (value.get<bool>()) s.args.push_back("--" + name);
        continue;
      }
      s.args.push_back("--" + name);
      s.args.push_back(option_text(value, join(field, key.c_str())));
    }
    return s;
  }

 private:
  std::string path_;
};

std::string method_label(const PlanMethod& m, const Plan& plan) {
  switch (m.kind) {
    case MethodKind::kMeanPose: return "mean training pose";
    case MethodKind::kRetrieval: return "image retrieval (nearest training image)";
    case MethodKind::kBaseline: return "SIFT + P3P baseline";
    case MethodKind::kTrain: break;
  }
  std::string label = m.loss == "beta"    ? "beta = " + plan.train_options(m).text("beta")
                      : m.loss == "sigma" ? "learned sigma"
                      : m.loss == "weighted-reprojection" ? "learned weighting of reprojection, position and rotation"
                                                          : "reprojection";
  if (!m.init.empty()) label = plan.method(m.init).label + ", then " + label;
  else if (m.loss == "reprojection") label += " from scratch";
  if (!m.pretrained.empty()) label += " (pretrained)";
  return label;
}

// "iterations_of": an earlier one-stage training from the same start at the same batch, so the
// two networks see the same images; the length is that run's, so this method sets none.
void check_iterations_of(const PlanReader& r, const Plan& plan, const PlanMethod& pm, const std::string& f) {
  const std::string field = f + ".iterations_of";
  const auto it = std::find_if(plan.methods.begin(), plan.methods.end(),
                               [&](const PlanMethod& o) { return o.name == pm.iterations_of; });
  if (it == plan.methods.end() || it->kind != MethodKind::kTrain) {
    r.fail(field, "'" + pm.iterations_of + "' is not a trained method listed before this one");
  }
  if (!it->iterations_of.empty()) r.fail(field, "'" + pm.iterations_of + "' takes its length from another method");
  if (it->init != pm.init || it->pretrained != pm.pretrained) {
    r.fail(field, "'" + pm.iterations_of + "' starts from a different network (init or pretrained): equal iterations "
                  "would not be an equal budget");
  }
  const TrainOptions own = plan.train_options(pm), source = plan.train_options(*it);  // the method whose length it takes
  const std::string batch = own.text("batch");
  const std::string theirs = source.text("batch");
  if (batch != theirs) r.fail(field, "'" + pm.iterations_of + "' trains at batch " + theirs + ", this method at " + batch);
  if (source.flag("two-step")) {
    r.fail(field, "'" + pm.iterations_of + "' trains in two stages: give a one-stage method");
  }
  // The plan's iterations are replaced by the run's count; nothing else may set a length.
  if (pm.train.has("iterations")) r.fail(f + ".train.iterations", "the length comes from 'iterations_of'");
  for (const char* other : {"epochs", "until-converged", "two-step"}) {
    if (own.has(other) && (std::string(other) == "epochs" || own.flag(other))) {
      r.fail(f, std::string("'") + other + "' (here or in the plan's train options) cannot be combined with "
                "'iterations_of': the length comes from that method's run");
    }
  }
}

}  // namespace

const PlanMethod& Plan::method(const std::string& name) const {
  for (const PlanMethod& m : methods) {
    if (m.name == name) return m;
  }
  throw std::invalid_argument("the plan has no method '" + name + "'");
}

TrainOptions Plan::train_options(const PlanMethod& m) const { return train.merged(m.train); }

std::int64_t Plan::images_seen(const PlanMethod& m) const {
  if (m.kind != MethodKind::kTrain) return 0;
  // The same init and batch as that method (parse_plan checks): the same count.
  if (!m.iterations_of.empty()) return images_seen(method(m.iterations_of));
  const TrainOptions o = train_options(m);
  if (!o.has("iterations")) throw std::invalid_argument("method '" + m.name + "' has no iterations");
  const trainers::TrainSettings& s = o.settings();
  std::int64_t images = s.iterations * s.batch;
  if (s.two_step) images += (s.finetune_iterations == 0 ? s.iterations : s.finetune_iterations) * s.batch;
  if (!m.init.empty()) images += images_seen(method(m.init));
  return images;
}

std::string Plan::schedule(const PlanMethod& m) const {
  if (m.kind != MethodKind::kTrain) return m.label + ": no training";
  const TrainOptions o = train_options(m);
  auto get = [&](const char* k) { return o.text(k); };
  const trainers::TrainSettings& s = o.settings();
  // A run until converged, and its equal-budget control, stop before the count of images given.
  const bool open_ended = !m.iterations_of.empty() || s.until_converged;
  const std::string length =
      !m.iterations_of.empty() ? "as many iterations as '" + m.iterations_of + "' took"
      : s.until_converged
          ? fmt::format("until the smoothed loss stops falling by {} % in {} iterations, at most {} iterations",
                        100 * s.min_improvement, get("patience"), get("iterations"))
          : get("iterations") + " iterations";
  std::string own = fmt::format("{} {} x batch {} at lr {}", m.loss, length, get("batch"), get("lr"));
  if (s.s_lr != 0) {
    const std::string s_lr = get("s-lr");
    if (m.loss == "sigma") own += " (s_x, s_q at " + s_lr + ")";
    if (m.loss == "weighted-reprojection") own += " (s_x, s_q, s_g at " + s_lr + ")";
  }
  if (s.lr_drop != 0) own += fmt::format(", the last {:g} % at a tenth of that lr", 100 * s.lr_drop);
  if (s.color_jitter != 0) own += ", colour jitter " + get("color-jitter");
  if (!m.pretrained.empty()) own += ", from the weights of pretraining '" + m.pretrained + "'";
  const std::string here = fmt::format("{}, {}{} images", own, open_ended ? "at most " : "", images_seen(m));
  if (m.init.empty()) return here;
  return schedule(method(m.init)) + "; then " + here + " in all";
}

Plan parse_plan(const json& j, const std::string& path) {
  const PlanReader r(path);
  if (!j.is_object()) r.fail("", "expected a JSON object");
  r.only_keys(j, "", {"geomloss_plan", "title", "seeds", "datasets", "train", "pretraining", "methods", "comparisons",
                      "figure2", "splits", "against_iterations"});
  const json& version = r.at(j, "", "geomloss_plan");
  if (!version.is_number_integer() || version.get<int>() != 1) r.fail("geomloss_plan", "expected 1");
  Plan plan;
  plan.title = j.value("title", std::string("geomloss experiment"));

  if (j.contains("splits")) {
    const json& splits = r.array_at(j, "", "splits");
    plan.splits.clear();
    for (std::size_t i = 0; i < splits.size(); ++i) {
      const std::string f = PlanReader::index("splits", i);
      if (!splits[i].is_string() || (splits[i] != "test" && splits[i] != "train")) r.fail(f, "expected \"test\" or \"train\"");
      if (std::find(plan.splits.begin(), plan.splits.end(), splits[i].get<std::string>()) != plan.splits.end()) {
        r.fail(f, "listed twice");
      }
      plan.splits.push_back(splits[i].get<std::string>());
    }
    if (plan.splits.empty() || plan.splits.front() != "test") r.fail("splits", "expected \"test\" first");
  }

  const json& seeds = r.array_at(j, "", "seeds");
  std::set<std::uint64_t> seen_seeds;
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    if (!seeds[i].is_number_integer() || seeds[i].get<std::int64_t>() < 0) {
      r.fail(PlanReader::index("seeds", i), "expected a non-negative integer");
    }
    if (!seen_seeds.insert(seeds[i].get<std::uint64_t>()).second) r.fail(PlanReader::index("seeds", i), "listed twice");
    plan.seeds.push_back(seeds[i].get<std::uint64_t>());
  }
  if (plan.seeds.empty()) r.fail("seeds", "expected at least one seed");

  const json& datasets = r.array_at(j, "", "datasets");
  std::set<std::string> dataset_names;
  for (std::size_t i = 0; i < datasets.size(); ++i) {
    const std::string f = PlanReader::index("datasets", i);
    const json& d = datasets[i];
    if (!d.is_object()) r.fail(f, "expected an object");
    r.only_keys(d, f, {"name", "dir", "synth", "threshold"});
    PlanDataset ds;
    ds.name = r.string_at(d, f, "name");
    if (!dataset_names.insert(ds.name).second) r.fail(f + ".name", "'" + ds.name + "' is listed twice");
    if (d.contains("dir") == d.contains("synth")) r.fail(f, "give exactly one of 'dir' and 'synth'");
    if (d.contains("dir")) ds.dir = r.string_at(d, f, "dir");
    if (d.contains("synth")) ds.synth = r.synth(d["synth"], f + ".synth");
    if (d.contains("threshold")) {
      const json& t = r.object_at(d, f, "threshold");
      const json& m = r.at(t, f + ".threshold", "position_m");
      const json& deg = r.at(t, f + ".threshold", "rotation_deg");
      if (!m.is_number() || !deg.is_number() || !(m.get<double>() > 0) || !(deg.get<double>() > 0)) {
        r.fail(f + ".threshold", "expected positive numbers position_m and rotation_deg");
      }
      ds.threshold = std::make_pair(m.get<double>(), deg.get<double>());
    }
    plan.datasets.push_back(std::move(ds));
  }
  if (plan.datasets.empty()) r.fail("datasets", "expected at least one dataset");

  if (j.contains("train")) plan.train = r.train_options(j["train"], "train");

  if (j.contains("pretraining")) {
    const json& pre = r.array_at(j, "", "pretraining");
    for (std::size_t i = 0; i < pre.size(); ++i) {
      const std::string f = PlanReader::index("pretraining", i);
      if (!pre[i].is_object()) r.fail(f, "expected an object");
      r.only_keys(pre[i], f, {"name", "datasets", "train"});
      PlanPretraining p;
      p.name = r.string_at(pre[i], f, "name");
      const json& ds = r.array_at(pre[i], f, "datasets");
      for (std::size_t k = 0; k < ds.size(); ++k) {
        const std::string fk = PlanReader::index(f + ".datasets", k);
        if (!ds[k].is_object() || !ds[k].contains("synth")) r.fail(fk, "expected {\"synth\": {...}}");
        p.datasets.push_back(r.synth(ds[k]["synth"], fk + ".synth"));
      }
      if (p.datasets.empty()) r.fail(f + ".datasets", "expected at least one dataset");
      if (pre[i].contains("train")) p.train = r.train_options(pre[i]["train"], f + ".train", "pretrain");
      plan.pretraining.push_back(std::move(p));
    }
  }

  const json& methods = r.array_at(j, "", "methods");
  for (std::size_t i = 0; i < methods.size(); ++i) {
    const std::string f = PlanReader::index("methods", i);
    const json& m = methods[i];
    if (!m.is_object()) r.fail(f, "expected an object");
    r.only_keys(m, f, {"name", "label", "kind", "loss", "init", "pretrained", "train", "iterations_of"});
    PlanMethod pm;
    pm.name = r.string_at(m, f, "name");
    if (pm.name.find('/') != std::string::npos || pm.name == "." || pm.name == "..") {
      r.fail(f + ".name", "'" + pm.name + "' cannot name a folder");
    }
    if (std::any_of(plan.methods.begin(), plan.methods.end(), [&](const PlanMethod& o) { return o.name == pm.name; })) {
      r.fail(f + ".name", "'" + pm.name + "' is listed twice");
    }
    const std::string kind = r.string_at(m, f, "kind");
    if (kind == "train") pm.kind = MethodKind::kTrain;
    else if (kind == "mean-pose") pm.kind = MethodKind::kMeanPose;
    else if (kind == "retrieval") pm.kind = MethodKind::kRetrieval;
    else if (kind == "baseline") pm.kind = MethodKind::kBaseline;
    else r.fail(f + ".kind", "'" + kind + "' is not train, mean-pose, retrieval or baseline");
    if (pm.kind == MethodKind::kTrain) {
      pm.loss = r.string_at(m, f, "loss");
      if (pm.loss != "beta" && pm.loss != "sigma" && pm.loss != "reprojection" && pm.loss != "weighted-reprojection") {
        r.fail(f + ".loss", "'" + pm.loss + "' is not beta, sigma, reprojection or weighted-reprojection");
      }
      pm.init = r.optional_string(m, f, "init");
      if (!pm.init.empty()) {
        const auto it = std::find_if(plan.methods.begin(), plan.methods.end(),
                                     [&](const PlanMethod& o) { return o.name == pm.init; });
        if (it == plan.methods.end() || it->kind != MethodKind::kTrain) {
          r.fail(f + ".init", "'" + pm.init + "' is not a trained method listed before this one");
        }
      }
      pm.pretrained = r.optional_string(m, f, "pretrained");
      if (!pm.pretrained.empty() &&
          std::none_of(plan.pretraining.begin(), plan.pretraining.end(),
                       [&](const PlanPretraining& p) { return p.name == pm.pretrained; })) {
        r.fail(f + ".pretrained", "'" + pm.pretrained + "' is not a pretraining job of the plan");
      }
      if (m.contains("train")) pm.train = r.train_options(m["train"], f + ".train");
      pm.iterations_of = r.optional_string(m, f, "iterations_of");
      if (!pm.iterations_of.empty()) {
        check_iterations_of(r, plan, pm, f);
      } else if (!plan.train_options(pm).has("iterations")) {
        r.fail(f, "a training needs 'iterations' (in its train options or the plan's)");
      }
    } else if (m.contains("loss") || m.contains("init") || m.contains("train") || m.contains("pretrained") ||
               m.contains("iterations_of")) {
      r.fail(f, "a " + kind + " method takes no loss, init, pretrained, iterations_of or train options");
    }
    pm.label = m.contains("label") ? r.string_at(m, f, "label") : method_label(pm, plan);
    for (std::size_t k = 0; k < plan.methods.size(); ++k) {
      if (plan.methods[k].label == pm.label) {
        r.fail(f + ".label", "'" + pm.label + "' is also the label of methods[" + std::to_string(k) +
                                 "]: the tables need one label per method (give 'label')");
      }
    }
    plan.methods.push_back(std::move(pm));
  }
  if (plan.methods.empty()) r.fail("methods", "expected at least one method");

  if (j.contains("comparisons")) {
    const json& c = r.array_at(j, "", "comparisons");
    for (std::size_t i = 0; i < c.size(); ++i) {
      const std::string f = PlanReader::index("comparisons", i);
      if (!c[i].is_array() || c[i].size() != 2 || !c[i][0].is_string() || !c[i][1].is_string()) {
        r.fail(f, "expected [\"method A\", \"method B\"]");
      }
      const std::string a = c[i][0].get<std::string>(), b = c[i][1].get<std::string>();
      for (const std::string& name : {a, b}) {
        if (std::none_of(plan.methods.begin(), plan.methods.end(), [&](const PlanMethod& m) { return m.name == name; })) {
          r.fail(f, "'" + name + "' is not a method of the plan");
        }
      }
      if (a == b) r.fail(f, "a method compared with itself");
      const PlanMethod& ma = plan.method(a);
      const PlanMethod& mb = plan.method(b);
      if (ma.kind == MethodKind::kTrain && mb.kind == MethodKind::kTrain && plan.images_seen(ma) != plan.images_seen(mb)) {
        r.fail(f, fmt::format("'{}' sees {} training images but '{}' sees {}: compared methods need equal budgets "
                              "(a fine-tune's count includes its init's)",
                              a, plan.images_seen(ma), b, plan.images_seen(mb)));
      }
      plan.comparisons.emplace_back(a, b);
    }
  }

  if (j.contains("against_iterations")) {
    const json& series = r.array_at(j, "", "against_iterations");
    if (series.empty()) r.fail("against_iterations", "expected at least one series");
    for (std::size_t i = 0; i < series.size(); ++i) {
      const std::string f = PlanReader::index("against_iterations", i);
      if (!series[i].is_object()) r.fail(f, "expected {\"label\": ..., \"methods\": [...]}");
      r.only_keys(series[i], f, {"label", "methods"});
      PlanLengthSeries s;
      s.label = r.string_at(series[i], f, "label");
      const json& names = r.array_at(series[i], f, "methods");
      for (std::size_t k = 0; k < names.size(); ++k) {
        const std::string fk = PlanReader::index(f + ".methods", k);
        if (!names[k].is_string()) r.fail(fk, "expected a method's name");
        const std::string name = names[k].get<std::string>();
        const auto it = std::find_if(plan.methods.begin(), plan.methods.end(),
                                     [&](const PlanMethod& m) { return m.name == name; });
        if (it == plan.methods.end() || it->kind != MethodKind::kTrain) r.fail(fk, "'" + name + "' is not a trained method of the plan");
        if (std::find(s.methods.begin(), s.methods.end(), name) != s.methods.end()) r.fail(fk, "listed twice");
        s.methods.push_back(name);
      }
      if (s.methods.size() < 2) r.fail(f + ".methods", "expected at least two methods (lengths) per series");
      plan.against_iterations.push_back(std::move(s));
    }
  }

  if (j.contains("figure2")) {
    const json& f2 = r.object_at(j, "", "figure2");
    r.only_keys(f2, "figure2", {"dataset", "betas", "train"});
    PlanFigure2 fig;
    fig.dataset = r.string_at(f2, "figure2", "dataset");
    if (!dataset_names.count(fig.dataset)) r.fail("figure2.dataset", "'" + fig.dataset + "' is not a dataset of the plan");
    const json& betas = r.array_at(f2, "figure2", "betas");
    for (std::size_t i = 0; i < betas.size(); ++i) {
      if (!betas[i].is_number() || !(betas[i].get<double>() > 0)) {
        r.fail(PlanReader::index("figure2.betas", i), "expected a positive number");
      }
      try {
        TrainOptions{}.set("beta", betas[i]);  // a value its step's command line writes exactly
      } catch (const std::invalid_argument& e) {
        r.fail(PlanReader::index("figure2.betas", i), e.what());
      }
      fig.betas.push_back(betas[i].get<double>());
    }
    if (fig.betas.size() < 2) r.fail("figure2.betas", "expected at least two betas");
    if (f2.contains("train")) fig.train = r.train_options(f2["train"], "figure2.train");
    plan.figure2 = std::move(fig);
  }
  return plan;
}

Plan read_plan(const std::filesystem::path& path) {
  if (!std::filesystem::is_regular_file(path)) throw sfm::FormatError(path.string(), "cannot open the plan");
  const std::string text = util::read_text(path);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw sfm::FormatError(path.string(), sfm::FormatError::Where::kByteOffset, e.byte == 0 ? 0 : e.byte - 1,
                           std::string("JSON syntax: ") + e.what());
  }
  return parse_plan(j, path.string());
}

std::optional<std::string> shipped_plan(const std::string& name) {
  for (const auto& [n, text] : detail::kShippedPlans) {
    if (name == n) return std::string(text);
  }
  return std::nullopt;
}

std::vector<std::string> shipped_plan_names() {
  std::vector<std::string> names;
  for (const auto& [n, text] : detail::kShippedPlans) names.emplace_back(n);
  return names;
}

const std::vector<std::string>& train_option_names() { return trainers::train_option_names(); }

}  // namespace geomloss::experiments
