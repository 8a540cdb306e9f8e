// Pose errors and summaries (results.h) on hand-made cases with hand-computed answers.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "geomloss/evaluation/results.h"
#include "geomloss/testing/evaluations.h"

namespace geomloss::evaluation {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

PoseResult pose(const Eigen::Vector3d& label_c, const Eigen::Vector4d& label_q, const Eigen::Vector3d& pred_c,
                const Eigen::Vector4d& pred_q) {
  return testing::pose_result(label_c, label_q, pred_c, pred_q);
}

// A result whose errors are exactly (position along x, rotation about z) = (p, deg).
PoseResult with_errors(double p, double deg) {
  const double h = deg * M_PI / 360.0;
  return pose({0, 0, 0}, {1, 0, 0, 0}, {p, 0, 0}, {std::cos(h), 0, 0, std::sin(h)});
}

PoseResult failed() {
  PoseResult r;
  r.image = "lost.png";
  r.localized = false;
  return r;
}

TEST(evaluation_metrics, IdenticalPosesHaveZeroError) {
  const Eigen::Vector4d q = Eigen::Vector4d(0.3, -0.5, 0.7, 0.1).normalized();
  const PoseResult r = pose({1, -2, 3}, q, {1, -2, 3}, q);
  EXPECT_EQ(position_error_m(r), 0.0);
  EXPECT_NEAR(rotation_error_deg(r), 0.0, 1e-12);
}

TEST(evaluation_metrics, QuaternionAndItsNegativeAreTheSameRotation) {
  const Eigen::Vector4d q = Eigen::Vector4d(0.3, -0.5, 0.7, 0.1).normalized();
  EXPECT_NEAR(rotation_error_deg(pose({0, 0, 0}, q, {0, 0, 0}, -q)), 0.0, 1e-12);
  // Not unit either: 2.5 * q is still the same rotation.
  EXPECT_NEAR(rotation_error_deg(pose({0, 0, 0}, q, {0, 0, 0}, -2.5 * q)), 0.0, 1e-12);
}

TEST(evaluation_metrics, NinetyAndOneEightyDegrees) {
  const double s = std::sqrt(0.5);
  EXPECT_NEAR(rotation_error_deg(pose({0, 0, 0}, {1, 0, 0, 0}, {0, 0, 0}, {s, 0, 0, s})), 90.0,
              1e-12);
  EXPECT_NEAR(rotation_error_deg(pose({0, 0, 0}, {1, 0, 0, 0}, {0, 0, 0}, {s, -s, 0, 0})), 90.0,
              1e-12);
  EXPECT_NEAR(rotation_error_deg(pose({0, 0, 0}, {1, 0, 0, 0}, {0, 0, 0}, {0, 0, 1, 0})), 180.0,
              1e-12);
  // 180 degrees reached from the other side: -q of a half turn is still 180, not 0 or 360.
  EXPECT_NEAR(rotation_error_deg(pose({0, 0, 0}, {0, 1, 0, 0}, {0, 0, 0}, {-1, 0, 0, 0})), 180.0,
              1e-12);
  // Between two non-identity rotations about the same axis: 30 and 120 degrees -> 90.
  const double a = 15 * M_PI / 180, b = 60 * M_PI / 180;
  EXPECT_NEAR(rotation_error_deg(pose({0, 0, 0}, {std::cos(a), 0, std::sin(a), 0}, {0, 0, 0},
                                      {std::cos(b), 0, std::sin(b), 0})),
              90.0, 1e-12);
}

TEST(evaluation_metrics, PositionErrorIsTheDistanceOfTheCentres) {
  EXPECT_EQ(position_error_m(pose({1, 1, 1}, {1, 0, 0, 0}, {4, 5, 1}, {1, 0, 0, 0})), 5.0);
}

TEST(evaluation_metrics, FailedImagesHaveInfiniteErrors) {
  EXPECT_EQ(position_error_m(failed()), kInf);
  EXPECT_EQ(rotation_error_deg(failed()), kInf);
}

TEST(evaluation_metrics, MedianOfOddAndEvenCounts) {
  EXPECT_EQ(median({3, 1, 2}), 2.0);
  EXPECT_EQ(median({4, 1, 3, 2}), 2.5);
  EXPECT_EQ(median({7}), 7.0);
  EXPECT_EQ(median({1, kInf, 2}), 2.0);
  EXPECT_EQ(median({1, kInf}), kInf);
  EXPECT_EQ(median({1e308, 1.5e308}), 1.25e308);  // no overflow in the midpoint
  EXPECT_THROW(median({}), std::invalid_argument);
  EXPECT_THROW(median({1, std::nan("")}), std::invalid_argument);
}

TEST(evaluation_metrics, SummaryOfKnownErrors) {
  // Position errors 0.1, 0.25, 1, 3, 20 m; rotation errors 1, 1.5, 4, 20, 8 degrees.
  const std::vector<PoseResult> results = {with_errors(0.1, 1), with_errors(0.25, 1.5),
                                           with_errors(1, 4), with_errors(3, 20),
                                           with_errors(20, 8)};
  const EvalSummary s = summarize(results);
  EXPECT_EQ(s.count, 5u);
  EXPECT_EQ(s.failed, 0u);
  EXPECT_DOUBLE_EQ(s.median_position_m, 1.0);
  EXPECT_NEAR(s.median_rotation_deg, 4.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.mean_position_m, (0.1 + 0.25 + 1 + 3 + 20) / 5);
  EXPECT_NEAR(s.mean_rotation_deg, 34.5 / 5, 1e-12);
  ASSERT_EQ(s.accuracy.size(), 5u);
  // (0.25, 2): the first only; the second lies exactly on the position limit, which is out
  // (strict "<", as the paper's "<2m, 5°").
  EXPECT_EQ(s.accuracy[0].first.position_m, 0.25);
  EXPECT_EQ(s.accuracy[0].first.rotation_deg, 2);
  EXPECT_DOUBLE_EQ(s.accuracy[0].second, 1.0 / 5);
  EXPECT_DOUBLE_EQ(s.accuracy[1].second, 2.0 / 5);  // (0.5, 5)
  EXPECT_DOUBLE_EQ(s.accuracy[2].second, 3.0 / 5);  // (2, 5)
  EXPECT_DOUBLE_EQ(s.accuracy[3].second, 3.0 / 5);  // (5, 10): 3 m / 20 deg is out
  EXPECT_DOUBLE_EQ(s.accuracy[4].second, 3.0 / 5);  // (10, 10): 20 m is out
}

TEST(evaluation_metrics, ThresholdLimitsAreStrict) {
  // Exactly 0.5 m is not below 0.5 m; 0.4999 m is.
  const EvalSummary s =
      summarize({with_errors(0.5, 0), with_errors(0.4999, 0), with_errors(0.75, 0)}, {{0.5, 1}});
  EXPECT_DOUBLE_EQ(s.accuracy[0].second, 1.0 / 3);
}

TEST(evaluation_metrics, FailedImagesCountAsInfinity) {
  const std::vector<PoseResult> results = {with_errors(1, 1), failed(), with_errors(3, 3)};
  const EvalSummary s = summarize(results, {{10, 10}});
  EXPECT_EQ(s.count, 3u);
  EXPECT_EQ(s.failed, 1u);
  EXPECT_DOUBLE_EQ(s.median_position_m, 3.0);  // {1, 3, inf}
  EXPECT_NEAR(s.median_rotation_deg, 3.0, 1e-12);
  EXPECT_EQ(s.mean_position_m, kInf);
  EXPECT_EQ(s.mean_rotation_deg, kInf);
  EXPECT_DOUBLE_EQ(s.accuracy[0].second, 2.0 / 3);  // the failed image is never within
  // Half failed: the median of an even count with one infinite middle value is +inf.
  EXPECT_EQ(summarize({with_errors(1, 1), failed()}).median_position_m, kInf);
}

TEST(evaluation_metrics, BadInputIsRejected) {
  EXPECT_THROW(summarize({}), std::invalid_argument);
  PoseResult nan_pose = with_errors(1, 1);
  nan_pose.predicted_centre.x() = std::nan("");
  EXPECT_THROW(summarize({nan_pose}), std::invalid_argument);
  PoseResult zero_q = with_errors(1, 1);
  zero_q.predicted_q.setZero();
  EXPECT_THROW(summarize({zero_q}), std::invalid_argument);
  // A failed image's (unused) pose is not checked.
  PoseResult lost = failed();
  lost.predicted_q.setZero();
  EXPECT_NO_THROW(summarize({lost}));
}

TEST(evaluation_metrics, SummaryJsonRoundTripWritesInfinityAsAString) {
  const EvalSummary s = summarize({with_errors(1, 1), failed()}, {{2, 5}});
  const nlohmann::json j = summary_to_json(s);
  EXPECT_EQ(j["mean_position_m"], "inf");
  EXPECT_EQ(j["median_position_m"], "inf");
  EXPECT_EQ(j["accuracy"][0]["fraction"], 0.5);
  const EvalSummary back = summary_from_json(j, "summary.json");
  EXPECT_EQ(back.mean_position_m, kInf);
  EXPECT_EQ(back.failed, 1u);
  EXPECT_EQ(back.accuracy[0].first.position_m, 2);
  nlohmann::json bad = j;
  bad["median_rotation_deg"] = "lots";
  try {
    summary_from_json(bad, "x/summary.json");
    FAIL() << "expected a FormatError";
  } catch (const sfm::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("x/summary.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("median_rotation_deg"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace geomloss::evaluation
