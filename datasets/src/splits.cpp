#include "geomloss/datasets/splits.h"

#include <filesystem>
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

std::vector<std::filesystem::path> missing_photos(const Dataset& dataset, const std::vector<sfm::image_t>& ids) {
  const std::filesystem::path images = dataset.images_path();
  std::vector<std::filesystem::path> missing;
  for (sfm::image_t id : ids) {
    std::filesystem::path file = images / dataset.scene.images.at(id).name;
    if (!std::filesystem::is_regular_file(file)) missing.push_back(std::move(file));
  }
  return missing;
}

void require_split_photos(const Dataset& dataset, const std::string& split) {
  const std::vector<sfm::image_t>& ids = split_ids(dataset, split);
  const std::vector<std::filesystem::path> missing = missing_photos(dataset, ids);
  if (missing.empty()) return;
  throw std::invalid_argument(missing.front().string() + ": no such image file (" + std::to_string(missing.size()) +
                              " of " + std::to_string(ids.size()) + " photos of the " + split + " split of " +
                              dataset.dir.string() + " are not in its images_dir " + dataset.images_path().string() +
                              ": import it again with --images DIR, the folder of its photos)");
}

}  // namespace geomloss::datasets
