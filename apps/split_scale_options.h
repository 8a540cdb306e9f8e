// The options of `import` and `reconstruct` that choose a dataset's split and scale: --test-list
// or --test-every, --scale or --scale-from (each pair excluding each other), in that order.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "geomloss/datasets/importers.h"

namespace geomloss::apps {

struct SplitScaleOptions {
  std::string test_list;
  std::size_t test_every = 8;
  double scale = 0;                     // 0: not given
  std::vector<std::string> scale_from;  // IMAGE_A IMAGE_B METRES

  // Into `i`'s test_list, test_every, scale and scale_from; CLI::ValidationError for a distance
  // that is not a positive number.
  void apply(datasets::ImportOptions& i) const;
};

void add_split_scale_options(CLI::App* cmd, SplitScaleOptions& o);

}  // namespace geomloss::apps
