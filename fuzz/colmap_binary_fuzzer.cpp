// COLMAP binary files (colmap_io.h). Byte 0 % 4 selects: 0 cameras.bin, 1 images.bin,
// 2 points3D.bin, 3 a whole model "cameras SPLIT images SPLIT points3D" (SPLIT = the 8 bytes
// "\xffSPLIT\xff\n") read with read_colmap (which runs check_consistency). The rest of the
// input is the file.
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
      sfm::read_colmap_cameras_binary(in, "cameras.bin", scene);
    } else if (mode == 1) {
      auto in = fuzz::as_stream(bytes);
      sfm::read_colmap_images_binary(in, "images.bin", scene);
    } else if (mode == 2) {
      auto in = fuzz::as_stream(bytes);
      sfm::read_colmap_points3D_binary(in, "points3D.bin", scene);
    } else {
      constexpr std::string_view kSplit("\xffSPLIT\xff\n", 8);
      bool found1 = false, found2 = false;
      const auto [cams, rest] = fuzz::split_at(bytes, kSplit, &found1);
      const auto [imgs, pts] = fuzz::split_at(rest, kSplit, &found2);
      auto c = fuzz::as_stream(cams);
      auto i = fuzz::as_stream(imgs);
      auto p = fuzz::as_stream(pts);
      scene = sfm::read_colmap(sfm::ColmapFormat::kBinary, c, i, p, "model");
    }
  } catch (const sfm::FormatError&) {
  }
  return 0;
}
