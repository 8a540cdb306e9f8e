#include "split_scale_options.h"

#include <stdexcept>

namespace geomloss::apps {

void SplitScaleOptions::apply(datasets::ImportOptions& i) const {
  i.test_list = test_list;
  i.test_every = test_every;
  if (scale != 0) i.scale = scale;
  if (!scale_from.empty()) {
    double metres = 0;
    try {
      std::size_t used = 0;
      metres = std::stod(scale_from[2], &used);
      if (used != scale_from[2].size()) metres = 0;
    } catch (const std::exception&) {
      metres = 0;
    }
    if (!(metres > 0)) {
      throw CLI::ValidationError("--scale-from",
                                 "'" + scale_from[2] + "' is not a positive distance in metres (IMAGE_A IMAGE_B METRES)");
    }
    i.scale_from = datasets::ImportOptions::ScaleFrom{scale_from[0], scale_from[1], metres};
  }
}

void add_split_scale_options(CLI::App* cmd, SplitScaleOptions& o) {
  CLI::Option* test_list = cmd->add_option(
      "--test-list", o.test_list,
      "colmap/nvm/bundler, one kapture: file of test image names, lines 'name' or 'name 0 focal' (the rest train)");
  CLI::Option* test_every = cmd->add_option("--test-every", o.test_every,
                                            "colmap/nvm/bundler, one kapture: names sorted, every N-th from the first to test (0: none)")
                                ->capture_default_str();
  test_list->excludes(test_every);  // two ways to give the split: one, never a silent choice
  CLI::Option* scale = cmd->add_option("--scale", o.scale,
                                       "Multiply every camera centre and point by S: the model's units become metres "
                                       "(COLMAP, NVM and Bundler models have no scale of their own)")
                           ->check(CLI::PositiveNumber);
  CLI::Option* scale_from =
      cmd->add_option("--scale-from", o.scale_from,
                      "The scale that puts the camera centres of two images a known distance apart: IMAGE_A IMAGE_B "
                      "METRES (their names in the model); the units become metres")
          ->expected(3)
          ->type_name("IMAGE_A IMAGE_B METRES");
  scale->excludes(scale_from);
}

}  // namespace geomloss::apps
