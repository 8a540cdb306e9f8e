// kapture's text and binary files (datasets/kapture.h). Byte 0 % 8 selects the reader: 0
// sensors.txt, 1 rigs.txt, 2 trajectories.txt, 3 records_camera.txt, 4 points3d.txt, 5
// observations.txt (1.1, or by field count when byte 1 is odd), 6 keypoints.txt then, after a
// "\n--kpt--\n" marker, a .kpt file of that type, 7 a .depth file of 7 x 5 depths.
#include <cstdint>

#include "fuzz_common.h"
#include "geomloss/datasets/kapture.h"
#include "geomloss/sfm/errors.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geomloss;
  unsigned mode = 0;
  std::string_view bytes;
  if (!fuzz::split_selector(data, size, 8, &mode, &bytes)) return 0;
  try {
    auto in = fuzz::as_stream(bytes);
    switch (mode) {
      case 0: (void)datasets::read_kapture_sensors(in, "sensors.txt"); break;
      case 1: (void)datasets::read_kapture_rigs(in, "rigs.txt"); break;
      case 2: (void)datasets::read_kapture_trajectories(in, "trajectories.txt"); break;
      case 3: (void)datasets::read_kapture_records(in, "records_camera.txt"); break;
      case 4: (void)datasets::read_kapture_points3d(in, "points3d.txt"); break;
      case 5: {
        const bool versioned = !bytes.empty() && (static_cast<unsigned char>(bytes[0]) & 1) == 0;
        (void)datasets::read_kapture_observations(in, "observations.txt",
                                                  versioned ? std::optional<std::string>("1.1") : std::nullopt);
        break;
      }
      case 6: {
        bool found = false;
        const auto [type_text, kpt] = fuzz::split_at(bytes, "\n--kpt--\n", &found);
        auto type_in = fuzz::as_stream(type_text);
        const datasets::KaptureKeypointsType type = datasets::read_kapture_keypoints_type(type_in, "keypoints.txt");
        if (found) (void)datasets::read_kapture_keypoints(std::string(kpt), type, "a.jpg.kpt");
        break;
      }
      default: (void)datasets::read_kapture_depth(std::string(bytes), 7, 5, "a.depth"); break;
    }
  } catch (const sfm::FormatError&) {
  }
  return 0;
}
