// Aggregation over seeds and the comparison rule on hand-made evaluation directories with
// hand-computed outcomes.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "geomloss/experiments/aggregate.h"
#include "geomloss/testing/evaluations.h"

namespace geomloss::experiments {
namespace {

namespace ev = geomloss::evaluation;
using ev::testing::make_fixture_dataset;
using ev::testing::make_info;
using ev::testing::prediction_for;
using geomloss::testing::TempDir;

const std::vector<std::string> kImages = {"frame_1.png", "frame_2.png", "frame,3.png", "frame_4.png",
                                          "frame_5.png", "frame_6.png", "frame_7.png", "frame_8.png"};

// An evaluation of all 8 fixture images, image i off by offsets[i] metres and degrees[i].
SeedEvaluation write_eval(const datasets::Dataset& d, const std::filesystem::path& dir, std::uint64_t seed,
                          const std::vector<double>& offsets, const std::vector<double>& degrees) {
  std::vector<ev::Prediction> p;
  for (std::size_t i = 0; i < kImages.size(); ++i) p.push_back(prediction_for(d, kImages[i], offsets[i], degrees[i]));
  ev::write_eval_dir(dir, d, p, make_info("sigma", "learned sigma"), 1);
  return read_seed_evaluation(dir, seed);
}

TEST(experiments_aggregate, MediansRangesAndStrictAccuracy) {
  TempDir tmp("aggregate");
  const datasets::Dataset d = make_fixture_dataset(tmp.path() / "data");
  // Seed s: position errors s * {1..8} (median 4.5 s), rotation 1..8 degrees (median 4.5).
  std::vector<SeedEvaluation> evals;
  for (std::uint64_t s = 1; s <= 3; ++s) {
    std::vector<double> off, deg;
    for (int i = 1; i <= 8; ++i) {
      off.push_back(static_cast<double>(s) * i);
      deg.push_back(i);
    }
    evals.push_back(write_eval(d, tmp.path() / ("s" + std::to_string(s)), s, off, deg));
  }
  // Within (< 4 m, < 5 deg): seed 1 images 1-3 (4 m is not < 4), 3/8; seed 2 image 1, 1/8;
  // seed 3 image 1 (3 m), 1/8.
  const MethodAggregate a = aggregate(evals, {4, 5});
  EXPECT_EQ(a.seeds, 3u);
  EXPECT_NEAR(a.position_m.median, 9.0, 1e-6);  // medians 4.5, 9, 13.5
  EXPECT_NEAR(a.position_m.min, 4.5, 1e-6);
  EXPECT_NEAR(a.position_m.max, 13.5, 1e-6);
  EXPECT_NEAR(a.rotation_deg.median, 4.5, 1e-6);
  EXPECT_DOUBLE_EQ(a.accuracy.median, 1.0 / 8);
  EXPECT_DOUBLE_EQ(a.accuracy.max, 3.0 / 8);
  EXPECT_THROW(aggregate({}, {1, 1}), std::invalid_argument);
}

TEST(experiments_aggregate, ComparisonsPairImagesWithinSeeds) {
  TempDir tmp("aggregate_compare");
  const datasets::Dataset d = make_fixture_dataset(tmp.path() / "data");
  const std::vector<double> zero(8, 0.0);
  // A is 1 m off everywhere; B 1.5 m off on images 1-5 and 0.5 m on 6-8 (b better there):
  // d = +0.5 x 5, -0.5 x 3, all tied in |d| (mean rank 4.5): W+ = 22.5 of 36, and by hand the
  // count of sign patterns with W+ >= 22.5 (at least 5 positives of 8) is 93 of 256.
  const SeedEvaluation a = write_eval(d, tmp.path() / "a", 1, std::vector<double>(8, 1.0), zero);
  const SeedEvaluation b = write_eval(d, tmp.path() / "b", 1, {1.5, 1.5, 1.5, 1.5, 1.5, 0.5, 0.5, 0.5}, zero);
  const SeedComparison mixed = compare_methods({a}, {b}, ErrorKind::kPosition);
  ASSERT_EQ(mixed.p.size(), 1u);
  EXPECT_NEAR(mixed.p[0], 93.0 / 256, 1e-12);
  EXPECT_EQ(mixed.verdict, SeedComparison::Verdict::kNoClearDifference);
  // B worse on every image by distinct amounts: W+ = 36, p = 1/256, over two seeds a beats b;
  // a seed-independent predictor (one evaluation) pairs with every seed.
  const SeedEvaluation worse = write_eval(d, tmp.path() / "worse", 1, {2, 3, 4, 5, 6, 7, 8, 9}, zero);
  const SeedComparison c = compare_methods({a, a}, {worse}, ErrorKind::kPosition);
  EXPECT_EQ(c.verdict, SeedComparison::Verdict::kABetter);
  EXPECT_EQ(c.seeds, 2u);
  EXPECT_DOUBLE_EQ(c.p[0], 1.0 / 256);
  // Rotation errors are all zero: no difference at all.
  EXPECT_EQ(compare_methods({a}, {worse}, ErrorKind::kRotation).verdict, SeedComparison::Verdict::kNoClearDifference);
}

TEST(experiments_aggregate, EvaluationsOfOtherImagesAreNotCompared) {
  TempDir tmp("aggregate_images");
  const datasets::Dataset d = make_fixture_dataset(tmp.path() / "data");
  const SeedEvaluation all = write_eval(d, tmp.path() / "all", 1, std::vector<double>(8, 1.0), std::vector<double>(8, 0.0));
  ev::write_eval_dir(tmp.path() / "two", d, {prediction_for(d, "frame_7.png", 1, 0), prediction_for(d, "frame_8.png", 1, 0)},
                     make_info("sigma", "s"), 1);
  const SeedEvaluation two = read_seed_evaluation(tmp.path() / "two", 1);
  EXPECT_THROW(compare_methods({all}, {two}, ErrorKind::kPosition), std::invalid_argument);
}

}  // namespace
}  // namespace geomloss::experiments
