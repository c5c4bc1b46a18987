// The disturbance estimator any law can take (docs/theory.md#observer): a linear extended-state observer
// per channel on the rate error, whose estimate of the lumped disturbance is fed forward.
#pragma once

#include "lanes.hpp"
#include "types.hpp"

namespace quadsmc {

/// One loop's three channels, each modelled as ė' = a + d with the rate error ė measured, the
/// commanded error acceleration a known and d the lumped disturbance (wind, model error, what the
/// inversion could not deliver), constant between updates. The observer is the current-estimator
/// form of that model, x = (ė, d):
///   predict  ė⁻ = ê + h (a + d̂),  d⁻ = d̂;   correct  ê = ė⁻ + l1 (ė − ė⁻),  d̂ = d⁻ + l2 (ė − ė⁻)
/// with l1 = 1 − β², l2 = (1 − β)²/h, β = exp(−ω_o h): both poles of the estimation error at β, the
/// image of a double continuous pole at −ω_o (bandwidth parametrisation), whatever the step h.
/// A constant d is estimated without steady error.
template <class T> struct DisturbanceObserver {
  Vec3<T> rate = Vec3<T>::Zero();          // ê, the filtered rate error
  Vec3<T> disturbance = Vec3<T>::Zero();   // d̂
  Vec3<T> acceleration = Vec3<T>::Zero();  // a of the previous update (what was commanded since)
  bool started = false;

  void reset() {
    rate.setZero(), disturbance.setZero(), acceleration.setZero();
    started = false;
  }

  /// Advances the estimate to this update's measured rate error `de` (`h` since the previous
  /// update, bandwidth ω_o in rad/s). The first update only takes the rate: d̂ starts at 0.
  void update(const Vec3<T>& de, T h, T bandwidth) {
    if (!started) {
      rate = de;
      disturbance.setZero();
      started = true;
      return;
    }
    const T beta = lanes::exp(-bandwidth * h);
    const T l1 = T(1) - beta * beta, l2 = (T(1) - beta) * (T(1) - beta) / h;
    for (int i = 0; i < 3; ++i) {
      const T predicted = rate[i] + h * (acceleration[i] + disturbance[i]);
      const T innovation = de[i] - predicted;
      rate[i] = predicted + l1 * innovation;
      disturbance[i] = disturbance[i] + l2 * innovation;
    }
  }
};

}  // namespace quadsmc
