// Results over seeds: a method's evaluations on one dataset (one per seed, or one for a
// seed-independent predictor) summed up as the headline table shows them, and two methods
// compared by the rule of statistics.h.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "geomloss/evaluation/results.h"
#include "geomloss/experiments/statistics.h"

namespace geomloss::experiments {

// One evaluation directory, read back.
struct SeedEvaluation {
  std::uint64_t seed = 0;  // 0 for a predictor that does not depend on the seed
  std::filesystem::path dir;
  evaluation::EvalRecord record;
  evaluation::EvalSummary summary;
};

SeedEvaluation read_seed_evaluation(const std::filesystem::path& eval_dir, std::uint64_t seed);

struct Range {
  double median = 0, min = 0, max = 0;
};

// The median over seeds of each seed's median errors, with their range; the median over
// seeds of the accuracy within `threshold` (strictly below both bounds, as the paper's
// Table 2).
// The reprojection error (evaluation/reprojection_error.h) likewise, from each seed's median
// over images; NaN in every field when no image observes a point.
struct MethodAggregate {
  std::size_t seeds = 0;
  Range position_m, rotation_deg, accuracy, reprojection_px;
};

// std::invalid_argument for no evaluations.
MethodAggregate aggregate(const std::vector<SeedEvaluation>& evals, const evaluation::Threshold& threshold);

// The fraction of images strictly within both bounds of the threshold (failed images never).
double accuracy_below(const std::vector<evaluation::PoseResult>& results, const evaluation::Threshold& t);

// kReprojection: each image's median reprojection error (images without observed points, the
// same in both, left out).
enum class ErrorKind { kPosition, kRotation, kReprojection };

// A against B in one error, seed by seed: A's seeds paired with B's in order (a predictor with
// one evaluation is paired with every seed of the other), each seed's per-image errors paired
// by image name. std::invalid_argument when the two evaluated other images, or for
// kReprojection when no image has a reprojection error in both.
SeedComparison compare_methods(const std::vector<SeedEvaluation>& a, const std::vector<SeedEvaluation>& b,
                               ErrorKind error);

}  // namespace geomloss::experiments
