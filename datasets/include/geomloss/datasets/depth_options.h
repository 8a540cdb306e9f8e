// The options of geometry from depth maps, shared by the sources that have depth instead of an SfM
// model: 7-Scenes (seven_scenes.h) and kapture's records_depth.txt (kapture.h). Their meaning is
// written once, in seven_scenes.h's "Geometry" and "Visibility".
#pragma once

#include <cstddef>
#include <cstdint>

namespace geomloss::datasets {

struct DepthGeometryOptions {
  double voxel_size = 0.05;          // metres
  std::size_t frame_stride = 10;     // geometry from every k-th training frame
  std::size_t pixel_stride = 4;      // every k-th depth pixel in rows and columns
  std::size_t min_voxel_samples = 1;
  double depth_tolerance = 0.05;     // metres
  std::size_t max_observations_per_image = 1000;  // 0: all
  std::uint64_t seed = 0;
  bool colour = true;                // read colour images for the points' rgb
  unsigned num_threads = 0;          // 0: hardware concurrency
};

}  // namespace geomloss::datasets
