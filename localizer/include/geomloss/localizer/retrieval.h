// Image retrieval, the simplest visual localisation and the floor an absolute pose regressor
// should beat (Sattler et al., CVPR 2019, showed such regressors behave much like it): a
// query takes the pose of the most similar training image. Similarity is the cosine of
// "tiny image" global descriptors (Torralba et al., PAMI 2008): the grey image shrunk to a
// few hundred pixels by area averaging, minus its mean, scaled to unit length.
#pragma once

#include <cstddef>
#include <vector>

#include <opencv2/core.hpp>

namespace geomloss::localizer {

struct RetrievalOptions {
  int width = 32, height = 24;  // the descriptor's image size
};

// The descriptor of an 8-bit grey image; all zeros for a constant image.
std::vector<float> tiny_image_descriptor(const cv::Mat& gray, const RetrievalOptions& options = {});

struct RetrievalMatch {
  std::size_t index = 0;   // into the database, in the order added
  double similarity = -1;  // cosine in [-1, 1]
};

class RetrievalIndex {
 public:
  explicit RetrievalIndex(RetrievalOptions options = {}) : options_(options) {}
  void add(const cv::Mat& gray);
  std::size_t size() const { return descriptors_.size(); }
  // The most similar database image (the first of equals); std::logic_error when empty.
  RetrievalMatch nearest(const cv::Mat& gray) const;
  const RetrievalOptions& options() const { return options_; }

 private:
  RetrievalOptions options_;
  std::vector<std::vector<float>> descriptors_;
};

}  // namespace geomloss::localizer
