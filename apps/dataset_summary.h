// What `import` and `reconstruct` print about the dataset they wrote: counts, frame offset and
// units, notes, what was skipped (the first `details` items listed), an empty test split.
#pragma once

#include <cstddef>
#include <string>

#include "geomloss/datasets/dataset.h"
#include "geomloss/datasets/importers.h"

namespace geomloss::apps {

void print_dataset_summary(const std::string& command, const std::string& out, const datasets::ImportedScene& imported,
                           const datasets::DatasetMetadata& m, std::size_t details);

}  // namespace geomloss::apps
