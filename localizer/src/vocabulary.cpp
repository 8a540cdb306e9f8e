#include "geomloss/localizer/vocabulary.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>

namespace geomloss::localizer {
namespace {

float squared_distance(const float* a, const float* b, int n) {
  float s = 0;
  for (int i = 0; i < n; ++i) {
    const float d = a[i] - b[i];
    s += d * d;
  }
  return s;
}

int nearest_row(const cv::Mat& centres, const float* d) {
  int best = 0;
  float best_d = std::numeric_limits<float>::max();
  for (int r = 0; r < centres.rows; ++r) {
    const float dist = squared_distance(centres.ptr<float>(r), d, centres.cols);
    if (dist < best_d) {
      best_d = dist;
      best = r;
    }
  }
  return best;
}

// cv::kmeans with k clamped to the rows, seeded through OpenCV's thread-local RNG.
cv::Mat kmeans_centres(const cv::Mat& samples, int k, const VocabularyOptions& options,
                       std::uint64_t seed) {
  k = std::max(1, std::min(k, samples.rows));
  if (k == samples.rows) return samples.clone();
  cv::theRNG().state = seed;
  cv::Mat labels, centres;
  cv::kmeans(samples, k, labels,
             cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS,
                              options.iterations, 1e-3),
             1, cv::KMEANS_PP_CENTERS, centres);
  return centres;
}

}  // namespace

Vocabulary Vocabulary::train(const cv::Mat& descriptors, const VocabularyOptions& options) {
  if (descriptors.empty() || descriptors.type() != CV_32F) {
    throw std::invalid_argument("Vocabulary::train: needs a non-empty CV_32F descriptor matrix");
  }
  const int n = descriptors.rows;
  int words = options.words > 0 ? options.words
                                : std::max(1, n / std::max(1, options.descriptors_per_word));
  words = std::min(words, n);

  // A fixed subsample (seeded shuffle) keeps k-means' cost bounded on large maps.
  std::vector<int> rows(static_cast<std::size_t>(n));
  std::iota(rows.begin(), rows.end(), 0);
  if (n > options.max_training) {
    std::mt19937_64 rng(options.seed);
    std::shuffle(rows.begin(), rows.end(), rng);
    rows.resize(static_cast<std::size_t>(options.max_training));
    std::sort(rows.begin(), rows.end());
  }
  cv::Mat samples(static_cast<int>(rows.size()), descriptors.cols, CV_32F);
  for (std::size_t i = 0; i < rows.size(); ++i) descriptors.row(rows[i]).copyTo(samples.row(static_cast<int>(i)));

  Vocabulary v;
  const int coarse = std::max(1, static_cast<int>(std::lround(std::sqrt(static_cast<double>(words)))));
  v.coarse_ = kmeans_centres(samples, coarse, options, options.seed);
  std::vector<std::vector<int>> cell(static_cast<std::size_t>(v.coarse_.rows));
  for (int r = 0; r < samples.rows; ++r) cell[static_cast<std::size_t>(nearest_row(v.coarse_, samples.ptr<float>(r)))].push_back(r);

  // Each coarse cell gets words in proportion to its samples (at least one).
  for (int c = 0; c < v.coarse_.rows; ++c) {
    const std::vector<int>& members = cell[static_cast<std::size_t>(c)];
    v.first_word_.push_back(v.words_);
    if (members.empty()) {
      v.fine_.push_back(v.coarse_.row(c).clone());
    } else {
      cv::Mat sub(static_cast<int>(members.size()), samples.cols, CV_32F);
      for (std::size_t i = 0; i < members.size(); ++i) samples.row(members[i]).copyTo(sub.row(static_cast<int>(i)));
      const int k = static_cast<int>(std::lround(static_cast<double>(words) * members.size() / samples.rows));
      v.fine_.push_back(kmeans_centres(sub, std::max(1, k), options, options.seed + 1 + static_cast<std::uint64_t>(c)));
    }
    v.words_ += v.fine_.back().rows;
  }
  return v;
}

int Vocabulary::assign_one(const float* descriptor) const {
  const int c = nearest_row(coarse_, descriptor);
  return first_word_[static_cast<std::size_t>(c)] + nearest_row(fine_[static_cast<std::size_t>(c)], descriptor);
}

std::vector<int> Vocabulary::assign(const cv::Mat& descriptors) const {
  CV_Assert(descriptors.empty() || (descriptors.type() == CV_32F && descriptors.cols == coarse_.cols));
  std::vector<int> words(static_cast<std::size_t>(descriptors.rows));
  for (int r = 0; r < descriptors.rows; ++r) words[static_cast<std::size_t>(r)] = assign_one(descriptors.ptr<float>(r));
  return words;
}

}  // namespace geomloss::localizer
