#include "dataset_summary.h"

#include <iostream>

#include <fmt/format.h>

namespace geomloss::apps {

void print_dataset_summary(const std::string& command, const std::string& out, const datasets::ImportedScene& imported,
                           const datasets::DatasetMetadata& m, std::size_t details) {
  const datasets::DatasetCounts& c = m.counts;
  std::cout << fmt::format("geomloss {}: wrote {} ({} from {})\n", command, out, datasets::source_format_name(m.source_format),
                           m.source_path);
  std::cout << fmt::format("  cameras {}, images {} (train {}, test {}), points {}, observations {}\n",
                           c.cameras, c.images, c.train, c.test, c.points, c.observations);
  std::cout << fmt::format("  frame offset (mean training centre) {:.9g} {:.9g} {:.9g} ({})\n",
                           m.frame_offset.x(), m.frame_offset.y(), m.frame_offset.z(), m.units);
  if (m.units != "metres") {
    std::cout << "  units: unknown (the model's own scale): lengths print as 'units'; give --scale S or --scale-from "
                 "IMAGE_A IMAGE_B METRES to make them metres\n";
  }
  std::cout << fmt::format("  images: {}\n", m.images_dir);
  for (const auto& [key, value] : m.notes) std::cout << fmt::format("  {}: {}\n", key, value);
  if (m.accuracy_threshold) {
    std::cout << fmt::format("  accuracy threshold: < {:g} m and < {:g} deg\n", m.accuracy_threshold->position_m,
                             m.accuracy_threshold->rotation_deg);
  }
  if (!m.keys_dir.empty()) std::cout << fmt::format("  key files: {}\n", m.keys_dir);
  if (m.skipped.empty()) {
    std::cout << "  skipped: nothing\n";
  } else {
    for (const auto& [reason, count] : m.skipped) std::cout << fmt::format("  skipped: {} x {}\n", count, reason);
  }
  for (std::size_t i = 0; i < imported.details.size() && i < details; ++i) {
    std::cout << "    " << imported.details[i] << "\n";
  }
  if (imported.details.size() > details) {
    std::cout << fmt::format("    ... and {} more (--details N)\n", imported.details.size() - details);
  }
  if (c.test == 0) std::cout << "  warning: the test split is empty\n";
}

}  // namespace geomloss::apps
