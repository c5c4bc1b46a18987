// Actuator models of docs/theory.md#actuators: `ideal` passes U through; `rotors` mixes, clips the rotor speeds
// and (optionally) lags them with a first-order motor model.
#pragma once

#include "mixing.hpp"

namespace quadsmc {

enum class ActuatorModel { ideal, rotors };

inline const char* to_string(ActuatorModel m) { return m == ActuatorModel::ideal ? "ideal" : "rotors"; }

/// How the `rotors` model's mixer meets the speed limits (docs/theory.md#mixer-priorities): `clip`
/// each rotor's speed, or keep the thrust and reduce the moments that do not fit (`prioritized`).
enum class RotorMixer { clip, prioritized };

inline const char* to_string(RotorMixer m) { return m == RotorMixer::clip ? "clip" : "prioritized"; }

template <class T> struct ActuatorParams {
  ActuatorModel model = ActuatorModel::ideal;
  T omega_min = T(0);                // rad/s
  T omega_max = T(500);              // rad/s (≈ 2.2 × hover for the default vehicle)
  T motor_time_constant = T(0);      // s, τ_m; 0 = no lag
  RotorMixer mixer = RotorMixer::clip;
};

template <class T> Check validate(const ActuatorParams<T>& a, const char* prefix = "actuators") {
  using detail::Name;
  Check c;
  detail::require_nonnegative(c, Name(prefix, "omega_min"), a.omega_min);
  if (!detail::finite(a.omega_max) || !(a.omega_max > a.omega_min))
    c.fail(Name(prefix, "omega_max"), "finite and > omega_min", static_cast<double>(a.omega_max));
  detail::require_nonnegative(c, Name(prefix, "motor_time_constant"), a.motor_time_constant);
  return c;
}

/// Rotor speeds the `rotors` model aims for: inverse mixing (with the mixer's priorities when it
/// has them), then clipping to [ω_min, ω_max]. `saturated` reports whether U was infeasible or a
/// limit was hit.
template <class T>
Vec4<T> rotor_targets(const Vec4<T>& U, const VehicleFactors<T>& f, const ActuatorParams<T>& a, lanes::Mask<T>& saturated) {
  Vec4<T> w = a.mixer == RotorMixer::prioritized
                  ? mix_prioritized(U, f, squared_from_speed(a.omega_min, f), squared_from_speed(a.omega_max, f), &saturated)
                  : mix(U, f, &saturated);
  for (int i = 0; i < 4; ++i) {
    const auto low = w[i] < a.omega_min;
    w[i] = lanes::select<T>(low, a.omega_min, w[i]);
    const auto high = w[i] > a.omega_max;
    w[i] = lanes::select<T>(high, a.omega_max, w[i]);
    saturated = saturated || low || high;
  }
  return w;
}

}  // namespace quadsmc
