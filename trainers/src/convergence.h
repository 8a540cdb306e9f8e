// When a stage has trained enough: the plateau test of --until-converged. (Whether it trained
// at all is convergence_problem, in training.h.) Private to the trainers.
#pragma once

#include <cstdint>

namespace geomloss::trainers {

// The plateau test of --until-converged: an exponential mean of the logged losses (weight
// kNewest for the newest line) and the last iteration that improved its best value by the
// relative min_improvement.
class PlateauTest {
 public:
  static constexpr double kNewest = 0.2;
  explicit PlateauTest(double min_improvement) : min_improvement_(min_improvement) {}

  void add(std::int64_t iteration, double loss) {
    smoothed_ = started_ ? kNewest * loss + (1 - kNewest) * smoothed_ : loss;
    if (!started_ || smoothed_ < best_ * (1 - min_improvement_) - 1e-300) {
      best_ = smoothed_;
      last_improvement_ = iteration;
    }
    started_ = true;
  }
  // True once `patience` iterations have passed since the last improvement.
  bool plateaued(std::int64_t iteration, std::int64_t patience) const {
    return started_ && iteration - last_improvement_ >= patience;
  }
  double smoothed() const { return smoothed_; }
  std::int64_t last_improvement() const { return last_improvement_; }

 private:
  double min_improvement_;
  bool started_ = false;
  double smoothed_ = 0, best_ = 0;
  std::int64_t last_improvement_ = 0;
};

}  // namespace geomloss::trainers
