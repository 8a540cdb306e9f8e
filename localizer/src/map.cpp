#include "geomloss/localizer/map.h"

#include <algorithm>
#include <cstdint>

#include "geomloss/localizer/features.h"

namespace geomloss::localizer {

void Map::add_descriptor(std::size_t point, std::size_t image, const float* descriptor) {
  if (descriptors.empty()) descriptors = cv::Mat(0, kDescriptorSize, CV_32F);
  descriptors.push_back(cv::Mat(1, kDescriptorSize, CV_32F, const_cast<float*>(descriptor)));
  descriptor_point.push_back(point);
  descriptor_image.push_back(image);
  points[point].images.push_back(image);
}

Map map_without_image(const Map& map, std::size_t image) {
  Map out;
  out.source = map.source;
  out.counts = map.counts;
  std::vector<std::size_t> new_index(map.points.size(), SIZE_MAX);
  for (std::size_t r = 0; r < map.descriptor_point.size(); ++r) {
    if (map.descriptor_image[r] == image) continue;
    const std::size_t p = map.descriptor_point[r];
    if (new_index[p] == SIZE_MAX) {
      new_index[p] = out.points.size();
      MapPoint point;
      point.xyz = map.points[p].xyz;
      out.points.push_back(point);
    }
    out.add_descriptor(new_index[p], map.descriptor_image[r], map.descriptors.ptr<float>(static_cast<int>(r)));
  }
  out.index_images(map.image_points.size());
  return out;
}

void Map::index_images(std::size_t num_images) {
  image_points.assign(num_images, {});
  for (std::size_t p = 0; p < points.size(); ++p) {
    std::sort(points[p].images.begin(), points[p].images.end());
    points[p].images.erase(std::unique(points[p].images.begin(), points[p].images.end()),
                           points[p].images.end());
    for (std::size_t i : points[p].images) image_points[i].push_back(p);
  }
}

}  // namespace geomloss::localizer
