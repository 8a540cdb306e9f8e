// The paper's pose losses (Kendall & Cipolla 2017, section 3.3). A pose is (x, q): x the
// camera centre in world coordinates, q (w, x, y, z) rotating world into camera
// coordinates. Predictions carry type T (possibly a ceres::Jet), labels type L (plain
// float/double); both are read through T.
#pragma once

#include "geomloss/norms.h"
#include "geomloss/quaternion.h"

namespace geomloss {

// L_x = || x_label - x_pred ||_g.
template <typename T, typename L>
T position_loss(const T x_pred[3], const L x_label[3], const Norm& norm) {
  T r[3];
  for (int i = 0; i < 3; ++i) r[i] = T(x_label[i]) - x_pred[i];
  return norm(r, 3);
}

// L_q = || q_label - q_pred / |q_pred| ||_g. The prediction is normalised inside (the
// paper's network normalises its output); the label is normalised and put on the w >= 0
// hemisphere, so a label and its negation give the same loss. The prediction is not
// canonicalised: the network is expected to learn the labels' hemisphere (paper 3.3.1).
template <typename T, typename L>
T orientation_loss(const T q_pred[4], const L q_label[4], const Norm& norm) {
  L label_unit[4], label[4];
  quaternion_normalize(q_label, label_unit);
  quaternion_canonical_hemisphere(label_unit, label);
  T pred[4];
  quaternion_normalize(q_pred, pred);
  T r[4];
  for (int i = 0; i < 4; ++i) r[i] = T(label[i]) - pred[i];
  return norm(r, 4);
}

// L_x + beta L_q (paper eq. (2); beta = 500 is the paper's reference value).
template <typename T>
T beta_weighted_loss(const T& loss_x, const T& loss_q, double beta) {
  return loss_x + T(beta) * loss_q;
}

// L_x exp(-s_x) + s_x + L_q exp(-s_q) + s_q (paper eq. (4), the log-variance form of eq. (3)),
// s = log sigma^2 learned with the network; the paper initialises s_x = 0, s_q = -3.
template <typename T>
T homoscedastic_loss(const T& loss_x, const T& loss_q, const T& s_x, const T& s_q) {
  using std::exp;
  return loss_x * exp(-s_x) + s_x + loss_q * exp(-s_q) + s_q;
}

}  // namespace geomloss
