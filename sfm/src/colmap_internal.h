// Helpers shared by the COLMAP text and binary readers and writers (not installed).
#pragma once

#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "geomloss/sfm/colmap_io.h"

namespace geomloss::sfm::detail {

// Ids of `records` in the order `order` asks for (see IdOrder).
template <typename Map>
std::vector<typename Map::key_type> ordered_ids(const Map& records, const FileSource& source,
                                                IdOrder order) {
  using Key = typename Map::key_type;
  std::vector<Key> ids;
  ids.reserve(records.size());
  if (order == IdOrder::kSorted) {
    for (const auto& kv : records) ids.push_back(kv.first);
    return ids;
  }
  std::map<Key, bool> placed;
  for (const auto& kv : records) placed.emplace(kv.first, false);
  for (const RecordSource& r : source.records) {
    if (r.id > static_cast<std::uint64_t>(std::numeric_limits<Key>::max())) continue;
    const auto it = placed.find(static_cast<Key>(r.id));
    if (it == placed.end() || it->second) continue;
    it->second = true;
    ids.push_back(it->first);
  }
  for (const auto& [id, done] : placed) {
    if (!done) ids.push_back(id);
  }
  if (order == IdOrder::kColmap) {
    const std::vector<std::uint64_t> insertion(ids.begin(), ids.end());
    const std::vector<std::uint64_t> iteration = unordered_map_iteration_order(insertion);
    ids.assign(iteration.begin(), iteration.end());
  }
  return ids;
}

inline void require_finite(double v, const std::string& what) {
  if (!std::isfinite(v)) {
    throw std::invalid_argument("cannot write " + what + ": not a finite number");
  }
}

// The checks every writer makes on a camera / image / point before writing it.
void check_writable(const Camera& camera);
void check_writable(const Image& image);
void check_writable(const Point3D& point);

// Throws std::runtime_error when `out` failed.
void check_stream(const std::ostream& out, const std::string& path);

}  // namespace geomloss::sfm::detail
