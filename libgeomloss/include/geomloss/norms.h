// Norms g applied to a residual vector r (the paper's ||.||_g). L1 is the paper's default.
// Huber and Tukey act on the Euclidean length |r| of the whole vector (as Ceres' robust
// losses act on a residual block), so they do not depend on the axes of the residual.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

#include "geomloss/scalar.h"

namespace geomloss {

enum class NormKind { kL1, kL2, kSquaredL2, kHuber, kTukey };

struct Norm {
  NormKind kind = NormKind::kL1;
  // Huber's delta or Tukey's c (in the residual's units); unused by the others.
  double parameter = 0;

  static constexpr double kDefaultHuberDelta = 1.0;
  // The usual choice for unit-variance residuals (95 % efficiency under Gaussian noise).
  static constexpr double kDefaultTukeyC = 4.685;

  static Norm l1() { return {NormKind::kL1, 0}; }
  static Norm l2() { return {NormKind::kL2, 0}; }
  static Norm squared_l2() { return {NormKind::kSquaredL2, 0}; }
  static Norm huber(double delta = kDefaultHuberDelta) { return checked({NormKind::kHuber, delta}); }
  static Norm tukey(double c = kDefaultTukeyC) { return checked({NormKind::kTukey, c}); }

  // Parses "l1", "l2", "l2sq" (or "squared_l2"), "huber", "huber:DELTA", "tukey", "tukey:C".
  static Norm parse(const std::string& text) {
    const auto colon = text.find(':');
    const std::string name = text.substr(0, colon);
    const bool has_param = colon != std::string::npos;
    double param = 0;
    if (has_param) {
      const std::string value = text.substr(colon + 1);
      std::size_t used = 0;
      try {
        param = std::stod(value, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != value.size()) {
        throw std::invalid_argument("norm '" + text + "': '" + value + "' is not a number");
      }
    }
    if (name == "huber") return huber(has_param ? param : kDefaultHuberDelta);
    if (name == "tukey") return tukey(has_param ? param : kDefaultTukeyC);
    if (has_param) {
      throw std::invalid_argument("norm '" + text + "': only huber and tukey take a parameter");
    }
    if (name == "l1") return l1();
    if (name == "l2") return l2();
    if (name == "l2sq" || name == "squared_l2") return squared_l2();
    throw std::invalid_argument("unknown norm '" + text +
                                "'; expected l1, l2, l2sq, huber[:delta] or tukey[:c]");
  }

  std::string name() const {
    switch (kind) {
      case NormKind::kL1: return "l1";
      case NormKind::kL2: return "l2";
      case NormKind::kSquaredL2: return "l2sq";
      case NormKind::kHuber: return "huber:" + std::to_string(parameter);
      case NormKind::kTukey: return "tukey:" + std::to_string(parameter);
    }
    return "?";
  }

  // ||r||_g for r of length n.
  template <typename T>
  T operator()(const T* r, int n) const {
    using std::abs;
    T squared = T(0);
    switch (kind) {
      case NormKind::kL1: {
        T sum = T(0);
        for (int i = 0; i < n; ++i) sum += abs(r[i]);
        return sum;
      }
      case NormKind::kL2:
        for (int i = 0; i < n; ++i) squared += r[i] * r[i];
        return safe_sqrt(squared);
      case NormKind::kSquaredL2:
        for (int i = 0; i < n; ++i) squared += r[i] * r[i];
        return squared;
      case NormKind::kHuber: {
        // 0.5 |r|^2 inside delta, delta (|r| - 0.5 delta) outside: C1 at |r| = delta.
        for (int i = 0; i < n; ++i) squared += r[i] * r[i];
        const double delta = parameter;
        if (value_of(squared) <= delta * delta) return T(0.5) * squared;
        return T(delta) * (safe_sqrt(squared) - T(0.5 * delta));
      }
      case NormKind::kTukey: {
        // c^2/6 (1 - (1 - |r|^2/c^2)^3) inside c, the constant c^2/6 outside: outliers
        // beyond c stop pulling. Written in |r|^2 so no square root is needed.
        for (int i = 0; i < n; ++i) squared += r[i] * r[i];
        const double c2 = parameter * parameter;
        if (value_of(squared) >= c2) return T(c2 / 6.0);
        const T u = T(1) - squared / T(c2);
        return T(c2 / 6.0) * (T(1) - u * u * u);
      }
    }
    return T(0);
  }

 private:
  static Norm checked(Norm norm) {
    if (!(norm.parameter > 0) || !std::isfinite(norm.parameter)) {
      throw std::invalid_argument(std::string(norm.kind == NormKind::kHuber ? "huber delta"
                                                                            : "tukey c") +
                                  " must be a finite positive number, got " +
                                  std::to_string(norm.parameter));
    }
    return norm;
  }
};

}  // namespace geomloss
