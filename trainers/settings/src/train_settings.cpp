#include "geomloss/trainers/train_settings.h"

#include <stdexcept>

#include "geomloss/trainers/train_option_table.h"

namespace geomloss::trainers {

LossKind parse_loss(const std::string& name) {
  if (name == "beta") return LossKind::kBeta;
  if (name == "sigma") return LossKind::kSigma;
  if (name == "reprojection") return LossKind::kReprojection;
  if (name == "weighted-reprojection") return LossKind::kWeightedReprojection;
  throw std::invalid_argument("unknown loss '" + name +
                              "' (expected beta, sigma, reprojection or weighted-reprojection)");
}

std::string loss_name(LossKind loss) {
  switch (loss) {
    case LossKind::kBeta: return "beta";
    case LossKind::kSigma: return "sigma";
    case LossKind::kReprojection: return "reprojection";
    case LossKind::kWeightedReprojection: return "weighted-reprojection";
  }
  return "unknown";
}

bool uses_points(LossKind loss) {
  return loss == LossKind::kReprojection || loss == LossKind::kWeightedReprojection;
}

bool learns_weighting(LossKind loss) { return loss == LossKind::kSigma || loss == LossKind::kWeightedReprojection; }

nlohmann::json TrainSettings::to_json() const {
  nlohmann::json j = nlohmann::json::object();
  for (const TrainOption& o : train_option_table()) {
    if (o.stored) j[o.json_key()] = o.get(*this);
  }
  return j;
}

TrainSettings TrainSettings::from_json(const nlohmann::json& j) {
  TrainSettings s;
  s.loss = parse_loss(j.at("loss").get<std::string>());  // the one key every run has
  for (const TrainOption& o : train_option_table()) {
    if (!o.stored) continue;
    const auto it = j.find(o.json_key());
    if (it != j.end()) o.set(s, *it);
  }
  return s;
}

}  // namespace geomloss::trainers
