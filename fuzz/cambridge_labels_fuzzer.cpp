// Cambridge Landmarks label files (cambridge.h): read_cambridge_labels with the scene name
// "KingsCollege", then cambridge_outliers over the finite centres (as read_cambridge_scene
// does).
#include <cstdint>
#include <vector>

#include "fuzz_common.h"
#include "geomloss/datasets/cambridge.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geomloss;
  try {
    auto in = fuzz::as_stream(fuzz::as_view(data, size));
    const datasets::CambridgeLabelFile file =
        datasets::read_cambridge_labels(in, "dataset_train.txt", "KingsCollege");
    std::vector<Eigen::Vector3d> centres;
    for (const datasets::CambridgeLabel& label : file.labels) {
      if (label.finite) centres.push_back(label.centre);
    }
    (void)datasets::cambridge_outliers(centres);
  } catch (const sfm::FormatError&) {
  }
  return 0;
}
