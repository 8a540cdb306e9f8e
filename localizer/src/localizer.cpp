#include "geomloss/localizer/localizer.h"

#include <chrono>

#include "geomloss/ceres/refine_pose.h"
#include "geomloss/localizer/camera_geometry.h"
#include "geomloss/localizer/guided_matching.h"

namespace geomloss::localizer {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace

Localizer::Localizer(IndexedMap index, LocalizerOptions options)
    : index_(std::move(index)), options_(std::move(options)) {}

Localization Localizer::localize(const cv::Mat& gray, const sfm::Camera& camera) const {
  const auto start = Clock::now();
  Localization result;
  const ImageFeatures features = detect_sift(gray, options_.sift);
  result.times.features_ms = ms_since(start);
  result = localize_features(features, camera, result);
  result.times.total_ms = ms_since(start);
  return result;
}

Localization Localizer::localize_file(const std::filesystem::path& image,
                                      const sfm::Camera& camera) const {
  const auto start = Clock::now();
  Localization result;
  const ImageFeatures features = detect_sift(load_gray(image, camera), options_.sift);
  result.times.features_ms = ms_since(start);
  result = localize_features(features, camera, result);
  result.times.total_ms = ms_since(start);
  return result;
}

Localization Localizer::localize_key_file(const std::filesystem::path& key_file,
                                          const sfm::Camera& camera) const {
  const auto start = Clock::now();
  Localization result;
  const ImageFeatures features = load_key_features(key_file);
  result.times.features_ms = ms_since(start);
  result = localize_features(features, camera, result);
  result.times.total_ms = ms_since(start);
  return result;
}

Localization Localizer::localize_features(const ImageFeatures& features, const sfm::Camera& camera) const {
  const auto start = Clock::now();
  Localization result = localize_features(features, camera, Localization());
  result.times.total_ms = ms_since(start);
  return result;
}

Localization Localizer::localize_features(const ImageFeatures& features,
                                          const sfm::Camera& camera, Localization result) const {
  auto stage = Clock::now();
  const PinholeIntrinsics K = sfm::pinhole_intrinsics(camera).pinhole();
  std::vector<Eigen::Vector2d> pinhole;
  pinhole.reserve(features.pixels.size());
  for (const Eigen::Vector2d& px : features.pixels) pinhole.push_back(undistort_pixel(camera, px));
  result.features = features.pixels.size();
  result.times.features_ms += ms_since(stage);

  stage = Clock::now();
  const std::vector<Correspondence> matches =
      match_prioritized(index_, features.descriptors, options_.matching);
  std::vector<Eigen::Vector2d> pixels;
  std::vector<Eigen::Vector3d> points;
  for (const Correspondence& c : matches) {
    pixels.push_back(pinhole[c.feature]);
    points.push_back(index_.map.points[c.point].xyz);
  }
  result.correspondences = matches.size();
  result.times.matching_ms = ms_since(stage);

  stage = Clock::now();
  const PoseEstimate estimate = ransac_p3p(pixels, points, K, options_.ransac);
  result.ransac_iterations = estimate.iterations;
  result.times.ransac_ms = ms_since(stage);
  const std::size_t min_inliers = static_cast<std::size_t>(std::max(3, options_.min_inliers));
  const std::size_t min_ransac = static_cast<std::size_t>(std::max(3, options_.min_ransac_inliers));
  if (!estimate.found || estimate.inliers.size() < min_ransac) {
    result.inliers = estimate.inliers.size();
    result.failure = std::to_string(result.inliers) + " RANSAC inliers among " +
                     std::to_string(matches.size()) + " correspondences (" +
                     std::to_string(result.features) + " features), below " +
                     std::to_string(min_ransac);
    return result;
  }

  // Pose-guided matching adds the co-visible points found near their projections (counted
  // as matching time); the inliers are then re-collected over all correspondences. It runs
  // with the RANSAC pose and again with the first refined pose.
  std::vector<bool> feature_used(pinhole.size(), false), point_used(index_.map.points.size(), false);
  std::vector<std::size_t> correspondence_point;
  for (const Correspondence& c : matches) {
    feature_used[c.feature] = true;
    point_used[c.point] = true;
    correspondence_point.push_back(c.point);
  }
  // The image's extent for the guided search: the camera's size, or where it is unknown (keys
  // without photos) the keys' extent.
  double width = static_cast<double>(camera.width), height = static_cast<double>(camera.height);
  if (camera.width == 0 || camera.height == 0) {
    width = height = 0;
    for (const Eigen::Vector2d& px : features.pixels) {
      width = std::max(width, px.x() + 0.5);
      height = std::max(height, px.y() + 0.5);
    }
  }
  auto add_guided = [&](const Eigen::Vector3d& c, const std::array<double, 4>& qq,
                        const std::vector<std::size_t>& inlier_ids) {
    const auto t = Clock::now();
    std::vector<std::size_t> seeds;
    for (std::size_t i : inlier_ids) seeds.push_back(correspondence_point[i]);
    for (const GuidedMatch& g :
         guided_matches(index_.map, pinhole, features.descriptors, K, width, height, c, qq, seeds, options_.guided)) {
      if (feature_used[g.feature] || point_used[g.point]) continue;
      feature_used[g.feature] = point_used[g.point] = true;
      pixels.push_back(pinhole[g.feature]);
      points.push_back(index_.map.points[g.point].xyz);
      correspondence_point.push_back(g.point);
      ++result.guided;
    }
    result.times.matching_ms += ms_since(t);
    return pose_inliers(pixels, points, K, c, qq, options_.ransac.threshold_px);
  };
  std::vector<std::size_t> inliers = estimate.inliers;
  if (options_.guided.enabled) inliers = add_guided(estimate.centre, estimate.q, estimate.inliers);

  // Refinement: the libgeomloss pose cost under a robust loss over the inliers, then the
  // inliers re-collected under the refined pose (after a second guided pass), and again.
  double centre[3] = {estimate.centre.x(), estimate.centre.y(), estimate.centre.z()};
  double q[4] = {estimate.q[0], estimate.q[1], estimate.q[2], estimate.q[3]};
  ceres_adapter::RefinePoseOptions refine;
  refine.robust_loss = options_.robust_loss;
  refine.loss_scale = options_.loss_scale_px;
  double refinement_ms = 0;
  for (int round = 0; round < std::max(1, options_.refinement_rounds); ++round) {
    const auto t = Clock::now();
    std::vector<ceres_adapter::Observation2D3D> observations;
    for (std::size_t i : inliers) {
      ceres_adapter::Observation2D3D o;
      o.pixel[0] = pixels[i].x();
      o.pixel[1] = pixels[i].y();
      for (int k = 0; k < 3; ++k) o.point[k] = points[i][k];
      observations.push_back(o);
    }
    ceres_adapter::refine_pose(observations, K, centre, q, refine);
    refinement_ms += ms_since(t);
    const Eigen::Vector3d c(centre[0], centre[1], centre[2]);
    const std::array<double, 4> qq = {q[0], q[1], q[2], q[3]};
    inliers = options_.guided.enabled && round == 0
                  ? add_guided(c, qq, pose_inliers(pixels, points, K, c, qq, options_.ransac.threshold_px))
                  : pose_inliers(pixels, points, K, c, qq, options_.ransac.threshold_px);
    if (inliers.size() < min_inliers) break;
  }
  result.times.refinement_ms = refinement_ms;
  result.inliers = inliers.size();
  if (inliers.size() < min_inliers) {
    result.failure = std::to_string(inliers.size()) + " inliers after guided matching and " +
                     "refinement (" + std::to_string(estimate.inliers.size()) + " from RANSAC), below " +
                     std::to_string(min_inliers);
    return result;
  }
  for (std::size_t i : inliers) {
    result.inlier_pixels.push_back(pixels[i]);
    result.inlier_points.push_back(points[i]);
  }
  result.localized = true;
  result.centre = Eigen::Vector3d(centre[0], centre[1], centre[2]);
  result.q = {q[0], q[1], q[2], q[3]};
  return result;
}

}  // namespace geomloss::localizer
