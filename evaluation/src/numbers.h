// Internal: the two special values the evaluation writes for "no value" (a failed image's errors,
// a metric of no image), named once for every file of evaluation/.
#pragma once

#include <limits>

namespace geomloss::evaluation::detail {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace geomloss::evaluation::detail
