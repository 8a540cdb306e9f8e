// 7-Scenes files (seven_scenes.h). Byte 0 % 2 selects: 0 a frame-XXXXXX.pose.txt
// (read_seven_scenes_pose, then set_pose_from_camera_to_world when it is finite, as
// read_seven_scenes does), 1 a TrainSplit.txt (read_seven_scenes_split).
#include <cstdint>

#include "fuzz_common.h"
#include "geomloss/datasets/seven_scenes.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geomloss;
  unsigned mode = 0;
  std::string_view bytes;
  if (!fuzz::split_selector(data, size, 2, &mode, &bytes)) return 0;
  try {
    auto in = fuzz::as_stream(bytes);
    if (mode == 0) {
      const Eigen::Matrix4d m = datasets::read_seven_scenes_pose(in, "frame-000000.pose.txt");
      if (m.allFinite()) {
        sfm::Image image;
        datasets::set_pose_from_camera_to_world(m, "frame-000000.pose.txt", &image);
      }
    } else {
      (void)datasets::read_seven_scenes_split(in, "TrainSplit.txt");
    }
  } catch (const sfm::FormatError&) {
  }
  return 0;
}
