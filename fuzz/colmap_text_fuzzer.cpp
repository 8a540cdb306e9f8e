// COLMAP text files (colmap_io.h). Byte 0 % 4 selects: 0 cameras.txt, 1 images.txt,
// 2 points3D.txt, 3 a whole model "cameras\n=====\nimages\n=====\npoints3D" read with
// read_colmap (which runs check_consistency). The rest of the input is the file.
#include <cstdint>

#include "colmap_fuzz_input.h"
#include "fuzz_common.h"
#include "geomloss/sfm/colmap_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geomloss;
  unsigned mode = 0;
  std::string_view bytes;
  if (!fuzz::split_selector(data, size, 4, &mode, &bytes)) return 0;
  try {
    sfm::Scene scene;
    if (!fuzz::read_one_colmap_file(mode, bytes, sfm::ColmapFormat::kText, scene)) {
      const auto parts = fuzz::split_colmap_model(bytes, "\n=====\n");
      auto c = fuzz::as_stream(parts.cameras);
      auto i = fuzz::as_stream(parts.images);
      auto p = fuzz::as_stream(parts.points3D);
      scene = sfm::read_colmap(sfm::ColmapFormat::kText, c, i, p, "model");
    }
  } catch (const sfm::FormatError&) {
  }
  return 0;
}
