// A two-level visual vocabulary (a small vocabulary tree): k-means (cv::kmeans) over map
// descriptors gives ~sqrt(words) coarse centres; the descriptors of each coarse cell are split
// again by k-means into that cell's share of the words. A descriptor's word is the nearest fine
// centre of its nearest coarse centre, so assigning costs ~2 sqrt(words) distances instead of
// `words`. A word's cost in the prioritised search is the number of map descriptors assigned to
// it (Active Search).
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace geomloss::localizer {

struct VocabularyOptions {
  int words = 0;                   // 0: one word per descriptors_per_word map descriptors
  int descriptors_per_word = 32;
  int max_training = 50000;        // k-means runs on at most this many (a fixed subsample)
  int iterations = 8;
  std::uint64_t seed = 1;
};

class Vocabulary {
 public:
  Vocabulary() = default;
  // k-means over the rows of `descriptors` (CV_32F). std::invalid_argument when empty.
  // Deterministic for a given seed.
  static Vocabulary train(const cv::Mat& descriptors, const VocabularyOptions& options = {});

  int size() const { return words_; }
  int coarse_size() const { return coarse_.rows; }
  // The word of every row: the nearest fine centre (L2) under the nearest coarse centre.
  std::vector<int> assign(const cv::Mat& descriptors) const;
  int assign_one(const float* descriptor) const;

 private:
  cv::Mat coarse_;                  // CV_32F, coarse centres x 128
  std::vector<cv::Mat> fine_;       // per coarse centre: its fine centres
  std::vector<int> first_word_;     // per coarse centre: the id of its first fine centre
  int words_ = 0;
};

}  // namespace geomloss::localizer
