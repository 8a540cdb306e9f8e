// Active-Search-style correspondence search (Sattler, Leibe, Kobbelt, "Improving image-based
// localization by active correspondence search", ECCV 2012), simplified as docs/localizer.md
// states:
//   2D-to-3D: query features are visited cheapest word first (cost = map descriptors in the
//     feature's word); each is compared with the descriptors of its word and kept when the
//     nearest point passes the ratio test against the nearest OTHER point.
//   3D-to-2D (active search): after each 2D-to-3D match, the `active_neighbours` 3-D points
//     nearest to the matched point among those seen by a training image that sees it are
//     compared with the query features of their descriptors' words (stricter ratio).
//   The search stops at max_correspondences.
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "geomloss/localizer/map.h"
#include "geomloss/localizer/vocabulary.h"

namespace geomloss::localizer {

// The map with its vocabulary: each map descriptor's word and the descriptors of each word.
struct IndexedMap {
  Map map;
  Vocabulary vocabulary;
  std::vector<int> descriptor_word;                 // map descriptor row -> word
  std::vector<std::vector<std::size_t>> word_descriptors;  // word -> map descriptor rows
};

IndexedMap index_map(Map map, const VocabularyOptions& options = {});

struct MatchOptions {
  double ratio = 0.7;           // 2D-to-3D, on distances (not squared)
  double active_ratio = 0.6;    // 3D-to-2D
  int active_neighbours = 10;   // 0 disables the active search
  int max_correspondences = 100;
};

struct Correspondence {
  std::size_t feature = 0;  // query feature index
  std::size_t point = 0;    // map point index
  bool active = false;      // found by the 3D-to-2D search
};

struct MatchStatistics {
  std::size_t features_visited = 0;   // 2D-to-3D searches made
  std::size_t ratio_rejected = 0;     // 2D-to-3D searches failing the ratio test
  std::size_t active_searched = 0;    // 3D-to-2D searches made
  std::size_t active_found = 0;
};

// `query_descriptors`: CV_32F rows on the map's scale (features.h). Each feature and each
// point appears in at most one correspondence.
std::vector<Correspondence> match_prioritized(const IndexedMap& index,
                                              const cv::Mat& query_descriptors,
                                              const MatchOptions& options = {},
                                              MatchStatistics* statistics = nullptr);

// The order in which 2D-to-3D visits the query features: ascending word cost (ties by index),
// features whose word holds no map descriptor left out.
std::vector<std::size_t> prioritized_order(const IndexedMap& index,
                                           const std::vector<int>& query_words);

}  // namespace geomloss::localizer
