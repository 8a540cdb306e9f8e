// Id -> position lookups in flat arrays, for checks that look an id up per observation or
// track element (a std::map lookup each was most of their time). Not installed.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace geomloss::sfm::detail {

class IdTable {
 public:
  static constexpr std::size_t kNone = static_cast<std::size_t>(-1);

  // ids[i] is the id at position i; the ids must be distinct. Ids up to 2 n + 1024 (COLMAP
  // numbers its records 1..n) index a table directly; sparser ids are binary-searched.
  template <typename Id>
  explicit IdTable(const std::vector<Id>& ids) {
    std::uint64_t max_id = 0;
    for (const Id id : ids) max_id = std::max<std::uint64_t>(max_id, id);
    if (max_id <= 2 * static_cast<std::uint64_t>(ids.size()) + 1024) {
      dense_.assign(static_cast<std::size_t>(max_id) + 1, kNone);
      for (std::size_t i = 0; i < ids.size(); ++i) dense_[static_cast<std::size_t>(ids[i])] = i;
    } else {
      sorted_.reserve(ids.size());
      for (std::size_t i = 0; i < ids.size(); ++i) sorted_.emplace_back(ids[i], i);
      std::sort(sorted_.begin(), sorted_.end());
    }
  }

  // The position of `id`, or kNone.
  std::size_t find(std::uint64_t id) const {
    if (!dense_.empty()) return id < dense_.size() ? dense_[static_cast<std::size_t>(id)] : kNone;
    const auto it = std::lower_bound(sorted_.begin(), sorted_.end(),
                                     std::make_pair(id, std::size_t{0}));
    return it != sorted_.end() && it->first == id ? it->second : kNone;
  }

 private:
  std::vector<std::size_t> dense_;                              // id -> position
  std::vector<std::pair<std::uint64_t, std::size_t>> sorted_;  // when the ids are sparse
};

}  // namespace geomloss::sfm::detail
