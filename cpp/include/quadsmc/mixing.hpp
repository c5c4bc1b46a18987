// Rotor mixing of docs/theory.md#mixing: rotor 1 on +x_B, 2 on +y_B, 3 on −x_B, 4 on −y_B; 1 and 3 clockwise.
#pragma once

#include "params.hpp"

namespace quadsmc {

/// Rotor speeds → (U1 thrust N, U2 roll lift difference N, U3 pitch lift difference N, U4 yaw torque N m).
template <class T> Vec4<T> unmix(const Vec4<T>& omega, const QuadParams<T>& p) {
  const Vec4<T> w2 = omega.cwiseProduct(omega);
  return {p.thrust_coeff * (w2[0] + w2[1] + w2[2] + w2[3]), p.thrust_coeff * (w2[1] - w2[3]),
          p.thrust_coeff * (w2[2] - w2[0]), p.drag_coeff * (w2[0] + w2[2] - w2[1] - w2[3])};
}

/// Squared rotor speeds that realise U exactly (may be negative: U infeasible).
template <class T> Vec4<T> mix_squared(const Vec4<T>& U, const VehicleFactors<T>& f) {
  const T t = U[0] * f.per_thrust, r = U[1] * f.per_lift, q = U[2] * f.per_lift, y = U[3] * f.per_drag;
  return {t - q + y, t + r - y, t + q + y, t - r - y};
}
template <class T> Vec4<T> mix_squared(const Vec4<T>& U, const QuadParams<T>& p) { return mix_squared(U, VehicleFactors<T>(p)); }

/// Inverse mixing (docs/theory.md#mixing): U → rotor speeds, a negative square clipped to 0.
/// `saturated`, when given, is set to whether any clipping happened.
template <class T> Vec4<T> mix(const Vec4<T>& U, const VehicleFactors<T>& f, lanes::Mask<T>* saturated = nullptr) {
  const Vec4<T> w2 = mix_squared(U, f);
  lanes::Mask<T> clipped = false;
  Vec4<T> omega;
  for (int i = 0; i < 4; ++i) {
    clipped = clipped || w2[i] < T(0);
    omega[i] = lanes::select<T>(w2[i] > T(0), lanes::sqrt(w2[i]), T(0));
  }
  if (saturated) *saturated = clipped;
  return omega;
}
template <class T> Vec4<T> mix(const Vec4<T>& U, const QuadParams<T>& p, lanes::Mask<T>* saturated = nullptr) {
  return mix(U, VehicleFactors<T>(p), saturated);
}

/// Net rotor speed about +z_B, Ω_r = ω2 + ω4 − ω1 − ω3 (docs/theory.md#mixing), for the gyroscopic term.
template <class T> T omega_r(const Vec4<T>& omega) { return omega[1] + omega[3] - omega[0] - omega[2]; }

}  // namespace quadsmc
