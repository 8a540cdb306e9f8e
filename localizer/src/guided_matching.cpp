#include "geomloss/localizer/guided_matching.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "geomloss/localizer/features.h"
#include "geomloss/quaternion.h"

namespace geomloss::localizer {

std::vector<GuidedMatch> guided_matches(const Map& map, const std::vector<Eigen::Vector2d>& pixels,
                                        const cv::Mat& descriptors, const PinholeIntrinsics& K,
                                        double width, double height, const Eigen::Vector3d& centre,
                                        const std::array<double, 4>& q,
                                        const std::vector<std::size_t>& seed_points,
                                        const GuidedMatchOptions& options) {
  std::vector<GuidedMatch> out;
  if (!options.enabled || pixels.empty() || seed_points.empty()) return out;
  // Query features in square cells of the search radius: a projection's candidates lie in
  // its cell and the eight around it.
  const double cell = std::max(1.0, options.radius_px);
  const int cols = static_cast<int>(std::ceil(width / cell)) + 1;
  const int rows = static_cast<int>(std::ceil(height / cell)) + 1;
  std::vector<std::vector<std::size_t>> grid(static_cast<std::size_t>(cols * rows));
  auto cell_of = [&](double v, int n) { return std::clamp(static_cast<int>(std::floor(v / cell)), 0, n - 1); };
  for (std::size_t f = 0; f < pixels.size(); ++f) {
    grid[static_cast<std::size_t>(cell_of(pixels[f].y(), rows) * cols + cell_of(pixels[f].x(), cols))].push_back(f);
  }
  // Candidates: every point a training image sees that also sees a seed point.
  std::vector<bool> candidate(map.points.size(), false);
  std::vector<bool> seen_image(map.image_points.size(), false);
  for (std::size_t p : seed_points) {
    for (std::size_t i : map.points[p].images) {
      if (seen_image[i]) continue;
      seen_image[i] = true;
      for (std::size_t c : map.image_points[i]) candidate[c] = true;
    }
  }
  std::vector<std::vector<std::size_t>> point_descriptors(map.points.size());
  for (std::size_t r = 0; r < map.descriptor_point.size(); ++r) {
    if (candidate[map.descriptor_point[r]]) point_descriptors[map.descriptor_point[r]].push_back(r);
  }
  double R[9];
  quaternion_to_rotation_matrix(q.data(), R);
  const double r2 = options.radius_px * options.radius_px;
  const float ratio2 = static_cast<float>(options.ratio * options.ratio);
  std::unordered_map<std::size_t, std::pair<float, std::size_t>> best_for_feature;  // feature -> (dist, point)
  for (std::size_t p = 0; p < map.points.size(); ++p) {
    if (!candidate[p]) continue;
    const Eigen::Vector3d d = map.points[p].xyz - centre;
    const double z = R[6] * d.x() + R[7] * d.y() + R[8] * d.z();
    if (z <= 1e-6) continue;
    const double u = K.fx * (R[0] * d.x() + R[1] * d.y() + R[2] * d.z()) / z + K.cx;
    const double v = K.fy * (R[3] * d.x() + R[4] * d.y() + R[5] * d.z()) / z + K.cy;
    if (u < 0 || v < 0 || u > width || v > height) continue;
    TwoNearest nearest;
    const int cx = cell_of(u, cols), cy = cell_of(v, rows);
    for (int gy = std::max(0, cy - 1); gy <= std::min(rows - 1, cy + 1); ++gy) {
      for (int gx = std::max(0, cx - 1); gx <= std::min(cols - 1, cx + 1); ++gx) {
        for (std::size_t f : grid[static_cast<std::size_t>(gy * cols + gx)]) {
          if ((pixels[f] - Eigen::Vector2d(u, v)).squaredNorm() > r2) continue;
          float dist = std::numeric_limits<float>::infinity();
          for (std::size_t row : point_descriptors[p]) {
            dist = std::min(dist, descriptor_squared_distance(map.descriptors.ptr<float>(static_cast<int>(row)),
                                                   descriptors.ptr<float>(static_cast<int>(f))));
          }
          nearest.offer(f, dist);
        }
      }
    }
    if (!nearest.passes_ratio(ratio2)) continue;
    auto [it, inserted] = best_for_feature.try_emplace(nearest.nearest, nearest.best, p);
    if (!inserted && nearest.best < it->second.first) it->second = {nearest.best, p};
  }
  for (const auto& [f, match] : best_for_feature) out.push_back({f, match.second});
  std::sort(out.begin(), out.end(), [](const GuidedMatch& a, const GuidedMatch& b) { return a.feature < b.feature; });
  return out;
}

}  // namespace geomloss::localizer
