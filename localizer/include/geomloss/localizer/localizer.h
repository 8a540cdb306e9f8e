// The structure-based baseline: one query image -> SIFT -> prioritised 2D-3D matching with
// active search -> P3P RANSAC -> pose-guided matching -> Ceres refinement (libgeomloss' PoseObservationCost with a
// robust loss, through refine_pose). A query with too few inliers is reported as not
// localised; the caller records it as a failure (infinite errors), never drops it.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "geomloss/localizer/features.h"
#include "geomloss/localizer/guided_matching.h"
#include "geomloss/localizer/p3p_ransac.h"
#include "geomloss/localizer/prioritized_matching.h"
#include "geomloss/sfm/scene.h"

namespace geomloss::localizer {

struct LocalizerOptions {
  SiftOptions sift;
  MatchOptions matching;
  GuidedMatchOptions guided;
  RansacOptions ransac;
  int min_ransac_inliers = 6;      // fewer RANSAC inliers: not localised (no guided matching)
  int min_inliers = 12;            // after guided matching and refinement; fewer: not localised
  std::string robust_loss = "cauchy";
  double loss_scale_px = 2.0;
  int refinement_rounds = 2;       // refine, re-collect inliers at the RANSAC threshold, refine
};

struct StageTimes {
  double features_ms = 0;     // image decode, grey, SIFT, RootSIFT, undistortion
  double matching_ms = 0;     // vocabulary assignment, 2D-3D and 3D-2D search
  double ransac_ms = 0;
  double refinement_ms = 0;
  double total_ms = 0;
};

struct Localization {
  bool localized = false;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // world frame of the map
  std::array<double, 4> q = {1, 0, 0, 0};            // world to camera, unit, w >= 0
  std::size_t features = 0, correspondences = 0, inliers = 0;
  std::size_t guided = 0;     // correspondences added by pose-guided matching
  int ransac_iterations = 0;
  std::string failure;        // why not localised ("" when localised)
  StageTimes times;
  // The final inliers: undistorted (pinhole) pixels and their map points, for diagnostics.
  std::vector<Eigen::Vector2d> inlier_pixels;
  std::vector<Eigen::Vector3d> inlier_points;
};

class Localizer {
 public:
  Localizer(IndexedMap index, LocalizerOptions options = {});

  const IndexedMap& index() const { return index_; }
  const LocalizerOptions& options() const { return options_; }

  // `camera`: the query's intrinsics (its pixels are undistorted with them).
  Localization localize(const cv::Mat& gray, const sfm::Camera& camera) const;
  // Reads the image (load_gray: as stored, at the camera's size; its time counts as features).
  // Throws sfm::FormatError naming the file on an unreadable, truncated or wrongly sized image.
  Localization localize_file(const std::filesystem::path& image, const sfm::Camera& camera) const;
  // The query's features read from a Lowe key file instead of detected in a photo (Dubrovnik
  // 6K ships keys, not photos); reading them counts as features time. When the camera's size
  // is unknown (0), the keys' extent bounds the image for pose-guided matching.
  Localization localize_key_file(const std::filesystem::path& key_file, const sfm::Camera& camera) const;
  // Given features (pixels in the scene model's convention, descriptors as detect_sift's).
  Localization localize_features(const ImageFeatures& features, const sfm::Camera& camera) const;

 private:
  Localization localize_features(const ImageFeatures& features, const sfm::Camera& camera,
                                 Localization result) const;
  IndexedMap index_;
  LocalizerOptions options_;
};

}  // namespace geomloss::localizer
