// Which of an image's visible points the reprojection loss uses, and how it averages them
// (docs/losses.md, "Which points count"). The paper says only "we ignore points which are
// projected outside the image bounds"; each choice it leaves open is an option of `train`.
// Free of LibTorch, so the settings code and the batch loader share it.
#pragma once

#include <stdexcept>
#include <string>

namespace geomloss::trainers {

struct ReprojectionPoints {
  // A point counts when its projection lies inside the bounds: by the prediction (tested by
  // the op at every step), by the label (tested once, when the batch is built), or both. At
  // least one is on.
  bool by_prediction = true;
  bool by_label = false;
  // The bounds: the crop the network sees (false) or the whole image resized for training, of
  // which the crop is a part (true).
  bool whole_image = false;
  // The per-image loss: the mean over the used points (false), or their sum divided by the
  // number of points the batch holds for the image (true; with by_label, those inside the label's
  // bounds), so that a point leaving the predicted view no longer lowers the loss.
  bool over_visible = false;
  // How far beyond the bounds still counts, in the op's units (pixels, or normalised with K = I):
  // TrainSettings::margin, which the op gets too, so the label's test is the op's.
  double margin = 0;
};

// From the option values "prediction" | "label" | "both", "crop" | "image", "used" | "visible";
// std::invalid_argument naming the option for any other value.
inline ReprojectionPoints reprojection_points(const std::string& clip, const std::string& bounds,
                                              const std::string& mean) {
  ReprojectionPoints p;
  if (clip == "label") {
    p.by_prediction = false;
    p.by_label = true;
  } else if (clip == "both") {
    p.by_label = true;
  } else if (clip != "prediction") {
    throw std::invalid_argument("--reprojection-clip must be prediction, label or both, not '" + clip + "'");
  }
  if (bounds == "image") {
    p.whole_image = true;
  } else if (bounds != "crop") {
    throw std::invalid_argument("--reprojection-bounds must be crop or image, not '" + bounds + "'");
  }
  if (mean == "visible") {
    p.over_visible = true;
  } else if (mean != "used") {
    throw std::invalid_argument("--reprojection-mean must be used or visible, not '" + mean + "'");
  }
  return p;
}

}  // namespace geomloss::trainers
