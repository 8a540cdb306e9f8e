#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "geomloss/trainers/training.h"

namespace geomloss::trainers {

// Whether a stage trained: a reprojection stage still uses a fair share of the points (a
// network can "lower" the reprojection loss by looking away from the scene), and, when there
// are enough log lines to tell (6), its logged loss fell (from scratch: by 10 %). From scratch,
// a reprojection stage must also bring the position residual down by 10 %: its loss can fall
// while the pose does not (turning toward the points' centroid lowers the pixel error first),
// and a pose is what it is trained for. A reprojection fine-tune (from_init) must not leave the
// position residual higher than it found it: that too is not a finished fine-tune.
std::string convergence_problem(const std::vector<nlohmann::json>& log, bool from_init, bool reprojection) {
  if (log.empty()) return "";
  const std::size_t w = std::max<std::size_t>(1, log.size() / 10);
  const auto mean = [&](std::size_t begin, const char* key) {
    double m = 0;
    for (std::size_t i = begin; i < begin + w; ++i) m += log[i].value(key, 0.0) / static_cast<double>(w);
    return m;
  };
  const std::size_t tail = log.size() - w;
  const double first = mean(0, "loss"), last = mean(tail, "loss");
  std::ostringstream why;
  if (reprojection) {
    const double used = mean(tail, "points_used");
    if (used < 0.05) {
      why << "the predicted poses see only " << 100 * used << " % of the images' points at the end";
      return why.str();
    }
  }
  if (log.size() < 6) return "";
  const double needed = from_init ? first : 0.9 * first;
  if (!(last < needed)) {
    why << "the loss did not fall (mean of the first logged tenth " << first << ", of the last " << last << ")";
    return why.str();
  }
  if (reprojection && log.front().contains("loss_x")) {
    const double x_first = mean(0, "loss_x"), x_last = mean(tail, "loss_x");
    if (!from_init && !(x_last < 0.9 * x_first)) {
      why << "the loss fell but the position residual did not (mean L_x of the first logged tenth " << x_first
          << ", of the last " << x_last << ")";
    } else if (from_init && x_last > x_first) {
      why << "the fine-tune made the position residual worse (mean L_x of the first logged tenth " << x_first
          << ", of the last " << x_last << ")";
    }
  }
  return why.str();
}

}  // namespace geomloss::trainers
