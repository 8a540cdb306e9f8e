// The input layout of the two COLMAP fuzzers: byte 0 % 4 selects 0 cameras, 1 images,
// 2 points3D, 3 a whole model whose three files are separated by a marker.
#pragma once

#include <string_view>

#include "fuzz_common.h"
#include "geomloss/sfm/colmap_io.h"

namespace geomloss::fuzz {

struct ColmapModelParts {
  std::string_view cameras, images, points3D;
};

inline ColmapModelParts split_colmap_model(std::string_view bytes, std::string_view separator) {
  bool found1 = false, found2 = false;
  const auto [cameras, rest] = split_at(bytes, separator, &found1);
  const auto [images, points3D] = split_at(rest, separator, &found2);
  return {cameras, images, points3D};
}

// Modes 0-2: reads the one file into `scene` with the reader of `format` and returns true;
// mode 3 (the caller's whole model): false.
inline bool read_one_colmap_file(unsigned mode, std::string_view bytes, sfm::ColmapFormat format,
                                 sfm::Scene& scene) {
  const bool binary = format == sfm::ColmapFormat::kBinary;
  auto in = as_stream(bytes);
  switch (mode) {
    case 0:
      binary ? sfm::read_colmap_cameras_binary(in, "cameras.bin", scene)
             : sfm::read_colmap_cameras_text(in, "cameras.txt", scene);
      return true;
    case 1:
      binary ? sfm::read_colmap_images_binary(in, "images.bin", scene)
             : sfm::read_colmap_images_text(in, "images.txt", scene);
      return true;
    case 2:
      binary ? sfm::read_colmap_points3D_binary(in, "points3D.bin", scene)
             : sfm::read_colmap_points3D_text(in, "points3D.txt", scene);
      return true;
    default:
      return false;
  }
}

}  // namespace geomloss::fuzz
