#include "geomloss/localizer/retrieval.h"

#include <cmath>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace geomloss::localizer {

std::vector<float> tiny_image_descriptor(const cv::Mat& gray, const RetrievalOptions& options) {
  if (gray.empty() || gray.type() != CV_8UC1) throw std::invalid_argument("tiny_image_descriptor: expected an 8-bit grey image");
  cv::Mat small;
  cv::resize(gray, small, cv::Size(options.width, options.height), 0, 0, cv::INTER_AREA);
  std::vector<float> d(small.begin<unsigned char>(), small.end<unsigned char>());
  double mean = 0;
  for (float v : d) mean += v;
  mean /= static_cast<double>(d.size());
  double norm = 0;
  for (float& v : d) {
    v = static_cast<float>(v - mean);
    norm += static_cast<double>(v) * v;
  }
  if (norm > 0) {
    const float inv = static_cast<float>(1 / std::sqrt(norm));
    for (float& v : d) v *= inv;
  }
  return d;
}

void RetrievalIndex::add(const cv::Mat& gray) { descriptors_.push_back(tiny_image_descriptor(gray, options_)); }

RetrievalMatch RetrievalIndex::nearest(const cv::Mat& gray) const {
  if (descriptors_.empty()) throw std::logic_error("RetrievalIndex::nearest: no database image");
  const std::vector<float> q = tiny_image_descriptor(gray, options_);
  RetrievalMatch best;
  for (std::size_t i = 0; i < descriptors_.size(); ++i) {
    double dot = 0;
    for (std::size_t k = 0; k < q.size(); ++k) dot += static_cast<double>(q[k]) * descriptors_[i][k];
    if (dot > best.similarity) best = {i, dot};
  }
  return best;
}

}  // namespace geomloss::localizer
