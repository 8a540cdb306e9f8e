// Whether a learned-weighting run's log variances settled: L e^{-s} + s is smallest at
// s = log L, so over the last tenth of the run s_x and s_q should sit near the log of the mean
// position and orientation losses; kTolerance is how near the report requires.
#pragma once

#include <filesystem>
#include <string>

namespace geomloss::experiments {

struct WeightingCheck {
  static constexpr double kTolerance = 0.2;
  std::size_t lines = 0;      // log lines of the last tenth used
  double s_x = 0, log_loss_x = 0, s_q = 0, log_loss_q = 0;  // means over them
  bool settled() const;
};

// Reads RUN/log.jsonl (its sigma lines). sfm::FormatError naming the file when it has none.
WeightingCheck check_learned_weighting(const std::filesystem::path& log_jsonl);
std::string describe(const WeightingCheck& w);

}  // namespace geomloss::experiments
