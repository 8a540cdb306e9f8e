#include "geomloss/localizer/p3p_ransac.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include <opencv2/calib3d.hpp>

#include "geomloss/quaternion.h"

namespace geomloss::localizer {
namespace {

struct Candidate {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
};

// Squared reprojection error, or +inf when the point is not in front of the camera.
double squared_error(const Candidate& c, const PinholeIntrinsics& K, const Eigen::Vector3d& X,
                     const Eigen::Vector2d& px) {
  const Eigen::Vector3d p = c.R * X + c.t;
  if (p.z() <= 1e-12) return std::numeric_limits<double>::infinity();
  const double u = K.fx * p.x() / p.z() + K.cx - px.x();
  const double v = K.fy * p.y() / p.z() + K.cy - px.y();
  return u * u + v * v;
}

void to_centre_q(const Candidate& c, Eigen::Vector3d& centre, std::array<double, 4>& q) {
  double R[9];
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) R[3 * r + k] = c.R(r, k);
  }
  rotation_matrix_to_quaternion(R, q.data());
  centre = -c.R.transpose() * c.t;
}

}  // namespace

std::vector<std::size_t> pose_inliers(const std::vector<Eigen::Vector2d>& pixels,
                                      const std::vector<Eigen::Vector3d>& points,
                                      const PinholeIntrinsics& K, const Eigen::Vector3d& centre,
                                      const std::array<double, 4>& q, double threshold_px) {
  double R[9];
  quaternion_to_rotation_matrix(q.data(), R);
  Candidate c;
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) c.R(r, k) = R[3 * r + k];
  }
  c.t = -c.R * centre;
  std::vector<std::size_t> inliers;
  const double t2 = threshold_px * threshold_px;
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    if (squared_error(c, K, points[i], pixels[i]) < t2) inliers.push_back(i);
  }
  return inliers;
}

PoseEstimate ransac_p3p(const std::vector<Eigen::Vector2d>& pixels,
                        const std::vector<Eigen::Vector3d>& points, const PinholeIntrinsics& K,
                        const RansacOptions& options) {
  if (pixels.size() != points.size()) {
    throw std::invalid_argument("ransac_p3p: " + std::to_string(pixels.size()) + " pixels but " +
                                std::to_string(points.size()) + " points");
  }
  PoseEstimate result;
  const std::size_t n = pixels.size();
  if (n < 3) return result;
  const cv::Matx33d camera(K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
  const double t2 = options.threshold_px * options.threshold_px;
  std::mt19937_64 rng(options.seed);
  std::uniform_int_distribution<std::size_t> pick(0, n - 1);

  std::size_t best_inliers = 0;
  double best_score = std::numeric_limits<double>::infinity();
  Candidate best;
  long needed = options.max_iterations;
  int it = 0;
  for (; it < options.max_iterations && (it < options.min_iterations || it < needed); ++it) {
    std::size_t s[3];
    s[0] = pick(rng);
    do s[1] = pick(rng); while (s[1] == s[0]);
    do s[2] = pick(rng); while (s[2] == s[0] || s[2] == s[1]);
    std::vector<cv::Point3d> object;
    std::vector<cv::Point2d> image;
    for (std::size_t k : s) {
      object.emplace_back(points[k].x(), points[k].y(), points[k].z());
      image.emplace_back(pixels[k].x(), pixels[k].y());
    }
    std::vector<cv::Mat> rvecs, tvecs;
    try {
      cv::solveP3P(object, image, camera, cv::noArray(), rvecs, tvecs,
                   options.ap3p ? cv::SOLVEPNP_AP3P : cv::SOLVEPNP_P3P);
    } catch (const cv::Exception&) {
      continue;  // a degenerate sample (collinear or repeated points)
    }
    for (std::size_t k = 0; k < rvecs.size(); ++k) {
      cv::Matx33d Rcv;
      cv::Rodrigues(rvecs[k], Rcv);
      Candidate c;
      for (int r = 0; r < 3; ++r) {
        for (int m = 0; m < 3; ++m) c.R(r, m) = Rcv(r, m);
        c.t[r] = tvecs[k].at<double>(r);
      }
      if (!c.R.allFinite() || !c.t.allFinite()) continue;
      std::size_t inliers = 0;
      double score = 0;  // truncated squared error (MSAC) breaks ties
      for (std::size_t i = 0; i < n; ++i) {
        const double e = squared_error(c, K, points[i], pixels[i]);
        if (e < t2) {
          ++inliers;
          score += e;
        } else {
          score += t2;
        }
      }
      if (inliers > best_inliers || (inliers == best_inliers && score < best_score)) {
        best_inliers = inliers;
        best_score = score;
        best = c;
        // Adaptive stopping: iterations for one all-inlier sample with the given confidence.
        const double w = static_cast<double>(inliers) / static_cast<double>(n);
        const double p_good = w * w * w;
        if (p_good >= 1.0) {
          needed = 0;
        } else if (p_good > 0) {
          const double iters = std::log(1 - options.confidence) / std::log(1 - p_good);
          needed = static_cast<long>(std::min<double>(std::ceil(iters), options.max_iterations));
        }
      }
    }
  }
  result.iterations = it;
  if (best_inliers < 3) return result;
  result.found = true;
  to_centre_q(best, result.centre, result.q);
  for (std::size_t i = 0; i < n; ++i) {
    if (squared_error(best, K, points[i], pixels[i]) < t2) result.inliers.push_back(i);
  }
  return result;
}

}  // namespace geomloss::localizer
