// COLMAP binary files (colmap_io.h). Byte 0 % 4 selects: 0 cameras.bin, 1 images.bin,
// 2 points3D.bin, 3 a whole model "cameras SPLIT images SPLIT points3D" (SPLIT = the 8 bytes
// "\xffSPLIT\xff\n") read with read_colmap (which runs check_consistency), and also by the
// streaming statistics of `geomloss inspect` (try_colmap_binary_statistics), which must accept
// exactly the models read_colmap accepts and agree with compute_statistics on them (else the
// target traps). The rest of the input is the file.
#include <cstdint>
#include <optional>

#include "colmap_fuzz_input.h"
#include "fuzz_common.h"
#include "geomloss/sfm/colmap_io.h"
#include "geomloss/sfm/scene_statistics.h"
#include "same_statistics.h"


extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geomloss;
  unsigned mode = 0;
  std::string_view bytes;
  if (!fuzz::split_selector(data, size, 4, &mode, &bytes)) return 0;
  try {
    sfm::Scene scene;
    if (!fuzz::read_one_colmap_file(mode, bytes, sfm::ColmapFormat::kBinary, scene)) {
      const auto parts = fuzz::split_colmap_model(bytes, std::string_view("\xffSPLIT\xff\n", 8));
      auto c = fuzz::as_stream(parts.cameras);
      auto i = fuzz::as_stream(parts.images);
      auto p = fuzz::as_stream(parts.points3D);
      std::optional<sfm::SceneStatistics> expected;
      try {
        expected = sfm::compute_statistics(
            sfm::read_colmap(sfm::ColmapFormat::kBinary, c, i, p, "model"));
      } catch (const sfm::FormatError&) {
      }
      auto c2 = fuzz::as_stream(parts.cameras);
      auto i2 = fuzz::as_stream(parts.images);
      auto p2 = fuzz::as_stream(parts.points3D);
      const std::optional<sfm::SceneStatistics> streamed =
          sfm::try_colmap_binary_statistics(c2, i2, p2, "model");
      if (expected.has_value() != streamed.has_value()) __builtin_trap();
      if (expected && !fuzz::same_statistics(*expected, *streamed)) __builtin_trap();
    }
  } catch (const sfm::FormatError&) {
  }
  return 0;
}
