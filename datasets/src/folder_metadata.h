// Internal: the metadata every importer of a dataset folder with metric poses starts from, and how
// their notes write numbers.
#pragma once

#include <filesystem>
#include <sstream>
#include <string>

#include "geomloss/datasets/dataset.h"

namespace geomloss::datasets::detail {

// source_format, the folder as source_path (absolute), units "metres", and images_dir: the
// given one, else the folder itself.
inline DatasetMetadata metric_folder_metadata(SourceFormat format, const std::filesystem::path& folder,
                                              const std::string& images_dir) {
  DatasetMetadata meta;
  meta.source_format = format;
  meta.source_path = std::filesystem::absolute(folder).lexically_normal().string();
  meta.units = "metres";
  meta.images_dir = images_dir.empty() ? meta.source_path : images_dir;
  return meta;
}

// A number for the import notes: 9 significant digits, as an ostream writes them ("0.05", "585").
inline std::string format_number(double v) {
  std::ostringstream ss;
  ss.precision(9);
  ss << v;
  return ss.str();
}

}  // namespace geomloss::datasets::detail
