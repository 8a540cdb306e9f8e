#include <algorithm>
#include <limits>
#include <map>
#include <cmath>
#include <numeric>

#include <Eigen/Dense>
#include <opencv2/features2d.hpp>

#include "geomloss/localizer/camera_geometry.h"
#include "geomloss/localizer/map_builders.h"
#include "geomloss/util/parallel_for.h"

namespace geomloss::localizer {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct TrainingView {
  Eigen::Matrix3d R;
  Eigen::Vector3d t, centre;
  PinholeIntrinsics K;
  std::vector<Eigen::Vector2d> pixels;  // undistorted
  cv::Mat descriptors;
};

Eigen::Vector2d normalized(const TrainingView& v, const Eigen::Vector2d& px) {
  return {(px.x() - v.K.cx) / v.K.fx, (px.y() - v.K.cy) / v.K.fy};
}

// Linear (DLT) triangulation from normalised image points of views with P = [R | t].
Eigen::Vector3d triangulate(const std::vector<const TrainingView*>& views,
                            const std::vector<Eigen::Vector2d>& uv) {
  Eigen::MatrixXd A(2 * views.size(), 4);
  for (std::size_t k = 0; k < views.size(); ++k) {
    Eigen::Matrix<double, 3, 4> P;
    P << views[k]->R, views[k]->t;
    A.row(2 * k) = uv[k].x() * P.row(2) - P.row(0);
    A.row(2 * k + 1) = uv[k].y() * P.row(2) - P.row(1);
  }
  const Eigen::Vector4d X = Eigen::JacobiSVD<Eigen::MatrixXd>(A, Eigen::ComputeFullV).matrixV().col(3);
  return X.head<3>() / X[3];
}

// Reprojection error in pixels, or +inf behind the camera.
double reprojection_error(const TrainingView& v, const Eigen::Vector3d& X, const Eigen::Vector2d& px) {
  const Eigen::Vector3d p = v.R * X + v.t;
  if (p.z() <= 1e-9) return std::numeric_limits<double>::infinity();
  const Eigen::Vector2d proj(v.K.fx * p.x() / p.z() + v.K.cx, v.K.fy * p.y() / p.z() + v.K.cy);
  return (proj - px).norm();
}

double max_ray_angle_deg(const std::vector<const TrainingView*>& views, const Eigen::Vector3d& X) {
  double best = 0;
  for (std::size_t a = 0; a < views.size(); ++a) {
    for (std::size_t b = a + 1; b < views.size(); ++b) {
      const Eigen::Vector3d ra = (X - views[a]->centre).normalized();
      const Eigen::Vector3d rb = (X - views[b]->centre).normalized();
      best = std::max(best, std::atan2(ra.cross(rb).norm(), ra.dot(rb)) * 180 / kPi);
    }
  }
  return best;
}

// Sampson distance (pixels) of a match to the epipolar geometry of the known poses.
struct EpipolarCheck {
  Eigen::Matrix3d F;
  EpipolarCheck(const TrainingView& a, const TrainingView& b) {
    const Eigen::Matrix3d R = b.R * a.R.transpose();
    const Eigen::Vector3d t = b.t - R * a.t;
    Eigen::Matrix3d tx;
    tx << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
    Eigen::Matrix3d Ka, Kb;
    Ka << a.K.fx, 0, a.K.cx, 0, a.K.fy, a.K.cy, 0, 0, 1;
    Kb << b.K.fx, 0, b.K.cx, 0, b.K.fy, b.K.cy, 0, 0, 1;
    F = Kb.inverse().transpose() * tx * R * Ka.inverse();
  }
  double sampson(const Eigen::Vector2d& pa, const Eigen::Vector2d& pb) const {
    const Eigen::Vector3d xa(pa.x(), pa.y(), 1), xb(pb.x(), pb.y(), 1);
    const Eigen::Vector3d Fxa = F * xa, Ftxb = F.transpose() * xb;
    const double e = xb.dot(Fxa);
    const double d = Fxa.x() * Fxa.x() + Fxa.y() * Fxa.y() + Ftxb.x() * Ftxb.x() + Ftxb.y() * Ftxb.y();
    return d > 0 ? std::abs(e) / std::sqrt(d) : std::numeric_limits<double>::infinity();
  }
};

struct UnionFind {
  std::vector<std::size_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::size_t find(std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(std::size_t a, std::size_t b) { parent[find(a)] = find(b); }
};

}  // namespace

Map map_by_triangulation(const sfm::Scene& scene, const std::vector<sfm::image_t>& train,
                         const ImagePathFn& image_path, const TriangulationOptions& options) {
  // 1. SIFT in every training image (in parallel; each image independent).
  std::vector<TrainingView> views(train.size());
  util::parallel_for(train.size(), options.threads, [&](std::size_t i) {
    const sfm::Image& image = scene.images.at(train[i]);
    const sfm::Camera& camera = scene.cameras.at(image.camera_id);
    TrainingView& v = views[i];
    v.R = image.rotation();
    v.t = image.t;
    v.centre = image.centre();
    v.K = sfm::pinhole_intrinsics(camera).pinhole();
    ImageFeatures f = detect_sift(load_gray(image_path(image), camera), options.sift);
    for (const Eigen::Vector2d& px : f.pixels) v.pixels.push_back(undistort_pixel(camera, px));
    v.descriptors = f.descriptors;
  });
  std::vector<std::size_t> offset(views.size() + 1, 0);
  for (std::size_t i = 0; i < views.size(); ++i) offset[i + 1] = offset[i] + views[i].pixels.size();

  // 2. Pairs: each image with its nearest training images looking roughly the same way, and
  //    with the most co-visible ones (model tracks) among the distant ones.
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  const double min_cos = std::cos(options.max_axis_angle_deg * kPi / 180);
  std::map<sfm::image_t, std::size_t> train_index;
  for (std::size_t i = 0; i < train.size(); ++i) train_index[train[i]] = i;
  std::vector<std::map<std::size_t, int>> shared(views.size());
  for (const auto& [pid, point] : scene.points3D) {
    std::vector<std::size_t> in;
    for (const sfm::TrackElement& e : point.track) {
      auto it = train_index.find(e.image_id);
      if (it != train_index.end()) in.push_back(it->second);
    }
    for (std::size_t a = 0; a < in.size(); ++a) {
      for (std::size_t b = a + 1; b < in.size(); ++b) {
        if (in[a] == in[b]) continue;
        ++shared[in[a]][in[b]];
        ++shared[in[b]][in[a]];
      }
    }
  }
  std::vector<double> nearest_distance;
  for (std::size_t i = 0; i < views.size(); ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < views.size(); ++j) {
      const double d = (views[i].centre - views[j].centre).norm();
      if (j != i && d > 0) best = std::min(best, d);
    }
    if (std::isfinite(best)) nearest_distance.push_back(best);
  }
  std::sort(nearest_distance.begin(), nearest_distance.end());
  const double wide = nearest_distance.empty()
                          ? std::numeric_limits<double>::infinity()
                          : options.wide_baseline * nearest_distance[nearest_distance.size() / 2];
  for (std::size_t i = 0; i < views.size(); ++i) {
    std::vector<std::pair<double, std::size_t>> near;
    std::vector<std::pair<int, std::size_t>> covisible;
    for (std::size_t j = 0; j < views.size(); ++j) {
      const double d = (views[i].centre - views[j].centre).norm();
      if (j == i || d <= 0) continue;
      if (views[i].R.row(2).dot(views[j].R.row(2)) < min_cos) continue;
      near.emplace_back(d, j);
      auto it = shared[i].find(j);
      if (d >= wide && it != shared[i].end()) covisible.emplace_back(-it->second, j);
    }
    std::sort(near.begin(), near.end());
    std::sort(covisible.begin(), covisible.end());
    for (std::size_t k = 0; k < near.size() && k < static_cast<std::size_t>(options.neighbours); ++k) {
      pairs.emplace_back(std::min(i, near[k].second), std::max(i, near[k].second));
    }
    for (std::size_t k = 0; k < covisible.size() && k < static_cast<std::size_t>(options.wide_neighbours); ++k) {
      pairs.emplace_back(std::min(i, covisible[k].second), std::max(i, covisible[k].second));
    }
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());

  // 3. Matches that pass the ratio test, the known epipolar geometry and a two-view
  //    triangulation join one track.
  UnionFind tracks(offset.back());
  std::size_t candidate_matches = 0, geometric_matches = 0;
  cv::BFMatcher matcher(cv::NORM_L2);
  for (const auto& [a, b] : pairs) {
    const TrainingView& va = views[a];
    const TrainingView& vb = views[b];
    if (va.descriptors.rows < 2 || vb.descriptors.rows < 2) continue;
    std::vector<std::vector<cv::DMatch>> knn;
    matcher.knnMatch(va.descriptors, vb.descriptors, knn, 2);
    const EpipolarCheck epipolar(va, vb);
    for (const auto& m : knn) {
      if (m.size() < 2 || m[0].distance >= options.ratio * m[1].distance) continue;
      ++candidate_matches;
      const Eigen::Vector2d& pa = va.pixels[static_cast<std::size_t>(m[0].queryIdx)];
      const Eigen::Vector2d& pb = vb.pixels[static_cast<std::size_t>(m[0].trainIdx)];
      if (epipolar.sampson(pa, pb) > options.epipolar_px) continue;
      const std::vector<const TrainingView*> two = {&va, &vb};
      const Eigen::Vector3d X = triangulate(two, {normalized(va, pa), normalized(vb, pb)});
      if (reprojection_error(va, X, pa) > options.max_reprojection_px ||
          reprojection_error(vb, X, pb) > options.max_reprojection_px ||
          max_ray_angle_deg(two, X) < options.min_angle_deg) {
        continue;
      }
      ++geometric_matches;
      tracks.unite(offset[a] + static_cast<std::size_t>(m[0].queryIdx),
                   offset[b] + static_cast<std::size_t>(m[0].trainIdx));
    }
  }

  // 4. Each track (>= 2 observations, at most one per image) triangulated from all of them.
  std::vector<std::vector<std::size_t>> members(offset.back());
  for (std::size_t n = 0; n < offset.back(); ++n) members[tracks.find(n)].push_back(n);

  Map map;
  map.source = "triangulated";
  std::size_t conflicting = 0, rejected = 0;
  auto view_of = [&](std::size_t node) {
    return static_cast<std::size_t>(std::upper_bound(offset.begin(), offset.end(), node) - offset.begin() - 1);
  };
  for (const std::vector<std::size_t>& track : members) {
    if (track.size() < 2) continue;
    std::vector<std::size_t> images;
    for (std::size_t n : track) images.push_back(view_of(n));
    std::vector<std::size_t> sorted = images;
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) {
      ++conflicting;  // two keypoints of one image in one track: ambiguous, dropped
      continue;
    }
    std::vector<const TrainingView*> vs;
    std::vector<Eigen::Vector2d> uv;
    for (std::size_t k = 0; k < track.size(); ++k) {
      vs.push_back(&views[images[k]]);
      uv.push_back(normalized(views[images[k]], views[images[k]].pixels[track[k] - offset[images[k]]]));
    }
    const Eigen::Vector3d X = triangulate(vs, uv);
    bool ok = max_ray_angle_deg(vs, X) >= options.min_angle_deg;
    for (std::size_t k = 0; ok && k < track.size(); ++k) {
      ok = reprojection_error(*vs[k], X, views[images[k]].pixels[track[k] - offset[images[k]]]) <=
           options.max_reprojection_px;
    }
    if (!ok) {
      ++rejected;
      continue;
    }
    const std::size_t p = map.points.size();
    MapPoint point;
    point.xyz = X;
    map.points.push_back(point);
    for (std::size_t k = 0; k < track.size(); ++k) {
      map.add_descriptor(p, images[k], views[images[k]].descriptors.ptr<float>(
                                static_cast<int>(track[k] - offset[images[k]])));
    }
  }
  map.index_images(train.size());
  map.counts = {{"image_pairs", static_cast<double>(pairs.size())},
                {"ratio_test_matches", static_cast<double>(candidate_matches)},
                {"geometric_matches", static_cast<double>(geometric_matches)},
                {"tracks_conflicting", static_cast<double>(conflicting)},
                {"tracks_rejected", static_cast<double>(rejected)}};
  return map;
}

}  // namespace geomloss::localizer
