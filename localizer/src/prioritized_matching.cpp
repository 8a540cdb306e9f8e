#include "geomloss/localizer/prioritized_matching.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_set>

#include "geomloss/localizer/features.h"

namespace geomloss::localizer {

IndexedMap index_map(Map map, const VocabularyOptions& options) {
  IndexedMap index;
  index.map = std::move(map);
  if (index.map.descriptors.empty()) return index;
  index.vocabulary = Vocabulary::train(index.map.descriptors, options);
  index.descriptor_word = index.vocabulary.assign(index.map.descriptors);
  index.word_descriptors.assign(static_cast<std::size_t>(index.vocabulary.size()), {});
  for (std::size_t r = 0; r < index.descriptor_word.size(); ++r) {
    index.word_descriptors[static_cast<std::size_t>(index.descriptor_word[r])].push_back(r);
  }
  return index;
}

std::vector<std::size_t> prioritized_order(const IndexedMap& index,
                                           const std::vector<int>& query_words) {
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < query_words.size(); ++i) {
    if (!index.word_descriptors[static_cast<std::size_t>(query_words[i])].empty()) order.push_back(i);
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return index.word_descriptors[static_cast<std::size_t>(query_words[a])].size() <
           index.word_descriptors[static_cast<std::size_t>(query_words[b])].size();
  });
  return order;
}

std::vector<Correspondence> match_prioritized(const IndexedMap& index,
                                              const cv::Mat& query_descriptors,
                                              const MatchOptions& options,
                                              MatchStatistics* statistics) {
  MatchStatistics stats;
  std::vector<Correspondence> out;
  const Map& map = index.map;
  if (query_descriptors.empty() || map.points.empty()) {
    if (statistics) *statistics = stats;
    return out;
  }
  CV_Assert(query_descriptors.type() == CV_32F && query_descriptors.cols == kDescriptorSize);
  const std::vector<int> query_words = index.vocabulary.assign(query_descriptors);
  std::vector<std::vector<std::size_t>> word_features(index.word_descriptors.size());
  for (std::size_t f = 0; f < query_words.size(); ++f) word_features[static_cast<std::size_t>(query_words[f])].push_back(f);

  std::vector<bool> feature_used(query_words.size(), false);
  std::vector<bool> point_used(map.points.size(), false);
  std::vector<bool> point_tried(map.points.size(), false);  // by the 3D-to-2D search
  const float ratio2 = static_cast<float>(options.ratio * options.ratio);
  const float active_ratio2 = static_cast<float>(options.active_ratio * options.active_ratio);
  const std::size_t limit = static_cast<std::size_t>(std::max(0, options.max_correspondences));

  // Point descriptors by point, for the 3D-to-2D search.
  std::vector<std::vector<std::size_t>> point_descriptors;
  if (options.active_neighbours > 0) {
    point_descriptors.resize(map.points.size());
    for (std::size_t r = 0; r < map.descriptor_point.size(); ++r) point_descriptors[map.descriptor_point[r]].push_back(r);
  }

  auto active_search = [&](std::size_t matched) {
    // The nearest points (3-D distance) among those a training image seeing `matched` sees.
    std::vector<std::pair<double, std::size_t>> near;
    std::unordered_set<std::size_t> seen;
    for (std::size_t image : map.points[matched].images) {
      for (std::size_t p : map.image_points[image]) {
        if (point_used[p] || point_tried[p] || !seen.insert(p).second) continue;
        near.emplace_back((map.points[p].xyz - map.points[matched].xyz).squaredNorm(), p);
      }
    }
    const std::size_t k = std::min(near.size(), static_cast<std::size_t>(options.active_neighbours));
    std::partial_sort(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(k), near.end());
    for (std::size_t n = 0; n < k && out.size() < limit; ++n) {
      const std::size_t p = near[n].second;
      point_tried[p] = true;
      ++stats.active_searched;
      // Each candidate feature's distance to p (the nearest of p's descriptors), over the
      // words of p's descriptors; then the nearest and second-nearest feature.
      std::vector<std::pair<std::size_t, float>> candidates;
      for (std::size_t r : point_descriptors[p]) {
        const float* d = map.descriptors.ptr<float>(static_cast<int>(r));
        for (std::size_t f : word_features[static_cast<std::size_t>(index.descriptor_word[r])]) {
          const float dist = descriptor_squared_distance(d, query_descriptors.ptr<float>(static_cast<int>(f)));
          auto it = std::find_if(candidates.begin(), candidates.end(),
                                 [&](const auto& c) { return c.first == f; });
          if (it == candidates.end()) {
            candidates.emplace_back(f, dist);
          } else {
            it->second = std::min(it->second, dist);
          }
        }
      }
      TwoNearest nearest;
      for (const auto& [f, dist] : candidates) nearest.offer(f, dist);
      if (nearest.nearest == TwoNearest::kNone || feature_used[nearest.nearest]) continue;
      // A single candidate cannot pass a ratio test: skipped, as in 2D-to-3D.
      if (!nearest.passes_ratio(active_ratio2)) continue;
      feature_used[nearest.nearest] = true;
      point_used[p] = true;
      out.push_back({nearest.nearest, p, true});
      ++stats.active_found;
    }
  };

  for (std::size_t f : prioritized_order(index, query_words)) {
    if (out.size() >= limit) break;
    if (feature_used[f]) continue;
    ++stats.features_visited;
    const float* q = query_descriptors.ptr<float>(static_cast<int>(f));
    // Nearest descriptor, and the nearest one of ANOTHER point (a point's several
    // descriptors must not fail its own ratio test).
    TwoNearest nearest;
    for (std::size_t r : index.word_descriptors[static_cast<std::size_t>(query_words[f])]) {
      nearest.offer(map.descriptor_point[r],
                    descriptor_squared_distance(q, map.descriptors.ptr<float>(static_cast<int>(r))));
    }
    const std::size_t best_point = nearest.nearest;
    if (!nearest.passes_ratio(ratio2)) {
      ++stats.ratio_rejected;
      continue;
    }
    if (point_used[best_point]) continue;
    feature_used[f] = true;
    point_used[best_point] = true;
    out.push_back({f, best_point, false});
    if (options.active_neighbours > 0) active_search(best_point);
  }
  if (statistics) *statistics = stats;
  return out;
}

}  // namespace geomloss::localizer
