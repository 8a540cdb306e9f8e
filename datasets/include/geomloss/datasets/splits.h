// A dataset's splits by name, for the commands that work on one ("train" or "test"): an empty
// split is an error that says which split of which dataset and how to make one, never an
// internal message further down (such as a summary of no results).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "geomloss/datasets/dataset.h"

namespace geomloss::datasets {

// The image ids of `split`, in its file's order. std::invalid_argument for a name other than
// train and test, and for an empty split: "the test split of the dataset DIR is empty (DIR/test.txt
// lists no image): import it again with --test-every N or --test-list FILE".
const std::vector<sfm::image_t>& split_ids(const Dataset& dataset, const std::string& split);

// Checks, before any work, that every photo of `split` is in the dataset's images_dir (a
// dataset imported without its photos has none there). std::invalid_argument naming the first
// missing file, how many are missing, the images_dir and the way to give it:
// "IMAGES/a.jpg: no such image file (3 of 8 photos of the train split of DIR are not in its
// images_dir IMAGES: import it again with --images DIR, the folder of its photos)".
void require_split_photos(const Dataset& dataset, const std::string& split);

// The photos of `ids` that are not in the dataset's images_dir, in the order of `ids`.
std::vector<std::filesystem::path> missing_photos(const Dataset& dataset, const std::vector<sfm::image_t>& ids);

}  // namespace geomloss::datasets
