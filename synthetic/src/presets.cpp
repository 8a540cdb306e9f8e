#include "geomloss/synthetic/presets.h"

#include <stdexcept>

namespace geomloss::synthetic {

SyntheticDataset make_preset(const std::string& name, const PresetOptions& options) {
  if (name == "street") return make_street(options);
  if (name == "room") return make_room(options);
  throw std::invalid_argument("make_preset: unknown preset '" + name + "'; expected one of: street, room");
}

std::vector<std::string> preset_names() { return {"street", "room"}; }

int spread_frames(int total, int n, int k) {
  if (n <= 0 || total <= 0) return 0;
  return total / n + (k < total % n ? 1 : 0);
}

}  // namespace geomloss::synthetic
