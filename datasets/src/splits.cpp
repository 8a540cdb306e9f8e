#include "geomloss/datasets/splits.h"

#include <stdexcept>

namespace geomloss::datasets {

const std::vector<sfm::image_t>& split_ids(const Dataset& dataset, const std::string& split) {
  if (split != "train" && split != "test") {
    throw std::invalid_argument("unknown split '" + split + "' (expected train or test)");
  }
  const std::vector<sfm::image_t>& ids = split == "train" ? dataset.train : dataset.test;
  if (ids.empty()) {
    throw std::invalid_argument(
        "the " + split + " split of the dataset " + dataset.dir.string() + " is empty (" +
        (dataset.dir / (split + ".txt")).string() +
        " lists no image): import it again with --test-every N (every N-th image a test image) or --test-list FILE "
        "(the test images' names), or synthesise it with --" + split + " N");
  }
  return ids;
}

}  // namespace geomloss::datasets
