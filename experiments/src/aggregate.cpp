#include "geomloss/experiments/aggregate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

namespace geomloss::experiments {

namespace ev = geomloss::evaluation;

SeedEvaluation read_seed_evaluation(const std::filesystem::path& eval_dir, std::uint64_t seed) {
  SeedEvaluation e;
  e.seed = seed;
  e.dir = eval_dir;
  e.record = ev::read_eval_dir(eval_dir);
  e.summary = ev::summary_from_json(e.record.summary, (eval_dir / "summary.json").string());
  return e;
}

double accuracy_below(const std::vector<ev::PoseResult>& results, const ev::Threshold& t) {
  if (results.empty()) return 0;
  std::size_t within = 0;
  for (const ev::PoseResult& r : results) {
    if (ev::position_error_m(r) < t.position_m && ev::rotation_error_deg(r) < t.rotation_deg) ++within;
  }
  return static_cast<double>(within) / static_cast<double>(results.size());
}

namespace {

Range range_of(std::vector<double> v) {
  Range r;
  r.median = ev::median(v);
  r.min = *std::min_element(v.begin(), v.end());
  r.max = *std::max_element(v.begin(), v.end());
  return r;
}

double error_of(const ev::PoseResult& r, ErrorKind kind) {
  switch (kind) {
    case ErrorKind::kPosition: return ev::position_error_m(r);
    case ErrorKind::kRotation: return ev::rotation_error_deg(r);
    case ErrorKind::kReprojection: return r.reprojection.median_px;  // NaN: not available
  }
  return 0;
}

std::vector<double> errors(const SeedEvaluation& e, ErrorKind kind,
                           const std::vector<std::string>& order) {
  std::map<std::string, double> by_name;
  for (const ev::PoseResult& r : e.record.results) by_name[r.image] = error_of(r, kind);
  std::vector<double> out;
  for (const std::string& name : order) {
    const auto it = by_name.find(name);
    if (it == by_name.end()) {
      throw std::invalid_argument(e.dir.string() + " has no result for image '" + name +
                                  "': the compared evaluations are of other images");
    }
    out.push_back(it->second);
  }
  return out;
}

}  // namespace

MethodAggregate aggregate(const std::vector<SeedEvaluation>& evals, const ev::Threshold& threshold) {
  if (evals.empty()) throw std::invalid_argument("aggregate: no evaluations");
  std::vector<double> position, rotation, accuracy, reprojection;
  for (const SeedEvaluation& e : evals) {
    position.push_back(e.summary.median_position_m);
    rotation.push_back(e.summary.median_rotation_deg);
    accuracy.push_back(accuracy_below(e.record.results, threshold));
    if (!std::isnan(e.summary.median_reprojection_px)) reprojection.push_back(e.summary.median_reprojection_px);
  }
  MethodAggregate a;
  a.seeds = evals.size();
  a.position_m = range_of(position);
  a.rotation_deg = range_of(rotation);
  a.accuracy = range_of(accuracy);
  if (reprojection.size() == evals.size()) {
    a.reprojection_px = range_of(reprojection);
  } else {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    a.reprojection_px = {nan, nan, nan};
  }
  return a;
}

SeedComparison compare_methods(const std::vector<SeedEvaluation>& a, const std::vector<SeedEvaluation>& b,
                               ErrorKind error) {
  if (a.empty() || b.empty()) throw std::invalid_argument("compare_methods: no evaluations");
  const std::size_t seeds = std::max(a.size(), b.size());
  if (a.size() != b.size() && a.size() != 1 && b.size() != 1) {
    throw std::invalid_argument("compare_methods: " + std::to_string(a.size()) + " and " + std::to_string(b.size()) +
                                " seeds cannot be paired");
  }
  std::vector<std::vector<double>> ea, eb;
  for (std::size_t s = 0; s < seeds; ++s) {
    const SeedEvaluation& sa = a[a.size() == 1 ? 0 : s];
    const SeedEvaluation& sb = b[b.size() == 1 ? 0 : s];
    std::vector<std::string> order;
    for (const ev::PoseResult& r : sa.record.results) order.push_back(r.image);
    if (order.size() != sb.record.results.size()) {
      throw std::invalid_argument(sa.dir.string() + " and " + sb.dir.string() + " evaluated " +
                                  std::to_string(order.size()) + " and " + std::to_string(sb.record.results.size()) +
                                  " images: the compared evaluations are of other images");
    }
    std::vector<double> xa = errors(sa, error, order), xb = errors(sb, error, order);
    if (error == ErrorKind::kReprojection) {  // images without observed points have none
      std::vector<double> ka, kb;
      for (std::size_t i = 0; i < xa.size(); ++i) {
        if (std::isnan(xa[i]) || std::isnan(xb[i])) continue;
        ka.push_back(xa[i]);
        kb.push_back(xb[i]);
      }
      if (ka.empty()) {
        throw std::invalid_argument(sa.dir.string() + " and " + sb.dir.string() +
                                    ": no image has a reprojection error in both");
      }
      xa = std::move(ka);
      xb = std::move(kb);
    }
    ea.push_back(std::move(xa));
    eb.push_back(std::move(xb));
  }
  return compare_over_seeds(ea, eb);
}

}  // namespace geomloss::experiments
