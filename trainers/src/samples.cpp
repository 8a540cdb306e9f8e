#include "geomloss/trainers/samples.h"

#include <stdexcept>
#include <string>

#include "geomloss/quaternion.h"
#include "geomloss/datasets/splits.h"
#include "geomloss/datasets/visibility.h"

namespace geomloss::trainers {

std::vector<PoseSample> make_samples(const datasets::Dataset& dataset, const std::string& split,
                                     const SampleOptions& options) {
  const std::vector<sfm::image_t>& ids = datasets::split_ids(dataset, split);
  std::vector<datasets::ImageVisibility> visibility;
  if (options.with_points) {
    datasets::VisibilityOptions vo;
    vo.max_points_per_image = options.max_points_per_image;
    vo.seed = options.seed;
    vo.frame_offset = dataset.metadata.frame_offset;
    visibility = datasets::compute_visibility(dataset.scene, ids, vo);
  }
  const auto images_dir = dataset.images_path();
  std::vector<PoseSample> samples;
  samples.reserve(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const sfm::Image& image = dataset.scene.images.at(ids[i]);
    PoseSample s;
    s.name = image.name;
    s.path = images_dir / image.name;
    s.image_id = image.id;
    s.centre = dataset.label_centre(image.id);
    Eigen::Vector4d q(image.q[0], image.q[1], image.q[2], image.q[3]);
    q.normalize();
    if (q[0] < 0) q = -q;  // the w >= 0 hemisphere (paper 3.3.1)
    s.q = q;
    s.with_points = options.with_points;
    if (options.with_points) {
      s.intrinsics = visibility[i].intrinsics;
      s.points.reserve(visibility[i].xyz.size());
      for (const auto& p : visibility[i].xyz) s.points.push_back(p.cast<float>());
    } else {
      const auto& cam = dataset.scene.cameras.at(image.camera_id);
      s.intrinsics.width = cam.width;
      s.intrinsics.height = cam.height;
    }
    samples.push_back(std::move(s));
  }
  return samples;
}

}  // namespace geomloss::trainers
