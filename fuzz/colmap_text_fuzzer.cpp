// COLMAP text files (colmap_io.h). Byte 0 % 4 selects: 0 cameras.txt, 1 images.txt,
// 2 points3D.txt, 3 a whole model "cameras\n=====\nimages\n=====\npoints3D" read with
// read_colmap (which runs check_consistency). The rest of the input is the file.
#include <cstdint>

#include "fuzz_common.h"
#include "geomloss/sfm/colmap_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geomloss;
  unsigned mode = 0;
  std::string_view bytes;
  if (!fuzz::split_selector(data, size, 4, &mode, &bytes)) return 0;
  try {
    sfm::Scene scene;
    if (mode == 0) {
      auto in = fuzz::as_stream(bytes);
      sfm::read_colmap_cameras_text(in, "cameras.txt", scene);
    } else if (mode == 1) {
      auto in = fuzz::as_stream(bytes);
      sfm::read_colmap_images_text(in, "images.txt", scene);
    } else if (mode == 2) {
      auto in = fuzz::as_stream(bytes);
      sfm::read_colmap_points3D_text(in, "points3D.txt", scene);
    } else {
      bool found1 = false, found2 = false;
      const auto [cams, rest] = fuzz::split_at(bytes, "\n=====\n", &found1);
      const auto [imgs, pts] = fuzz::split_at(rest, "\n=====\n", &found2);
      auto c = fuzz::as_stream(cams);
      auto i = fuzz::as_stream(imgs);
      auto p = fuzz::as_stream(pts);
      scene = sfm::read_colmap(sfm::ColmapFormat::kText, c, i, p, "model");
    }
  } catch (const sfm::FormatError&) {
  }
  return 0;
}
