// Rotor mixing of docs/theory.md#mixing for the two layouts (RotorLayout): `plus`, rotor 1 on +x_B,
// 2 on +y_B, 3 on −x_B, 4 on −y_B, 1 and 3 clockwise; `x`, the Crazyflie's 1 front right, 2 back
// right, 3 back left, 4 front left, 1 and 3 counter-clockwise. The rotor curves are those of
// docs/theory.md#rotor-curves: f = k1 ω + b ω², τ = m1 ω + d ω², each scaled by the rotor's
// efficiency η_i (docs/theory.md#rotor-efficiency).
#pragma once

#include "params.hpp"

namespace quadsmc {

/// Rotor speeds → (U1 thrust N, U2 roll lift difference N, U3 pitch lift difference N, U4 yaw torque N m).
/// U2 and U3 are the lift differences whose moments are a·U2 and a·U3 with a = moment_arm().
template <class T> Vec4<T> unmix(const Vec4<T>& omega, const QuadParams<T>& p) {
  const Vec4<T> w2 = omega.cwiseProduct(omega);
  const lanes::Mask<T> quadratic = p.thrust_coeff_linear == T(0) && p.drag_coeff_linear == T(0) &&
                                   p.rotor_efficiency[0] == T(1) && p.rotor_efficiency[1] == T(1) &&
                                   p.rotor_efficiency[2] == T(1) && p.rotor_efficiency[3] == T(1);
  Vec4<T> paper;  // the paper's curves, in the paper's arithmetic (bit for bit)
  if (p.layout == RotorLayout::plus) {
    paper = {p.thrust_coeff * (w2[0] + w2[1] + w2[2] + w2[3]), p.thrust_coeff * (w2[1] - w2[3]), p.thrust_coeff * (w2[2] - w2[0]),
             p.drag_coeff * (w2[0] + w2[2] - w2[1] - w2[3])};
    if (lanes::all(quadratic)) return paper;
  }
  Vec4<T> f, tau;  // each rotor's thrust and drag torque on its curve
  for (int i = 0; i < 4; ++i) {
    f[i] = p.rotor_efficiency[i] * (p.thrust_coeff_linear * omega[i] + p.thrust_coeff * w2[i]);
    tau[i] = p.rotor_efficiency[i] * (p.drag_coeff_linear * omega[i] + p.drag_coeff * w2[i]);
  }
  if (p.layout == RotorLayout::x)
    return {f[0] + f[1] + f[2] + f[3], (f[2] + f[3]) - (f[0] + f[1]), (f[1] + f[2]) - (f[0] + f[3]),
            (tau[1] + tau[3]) - (tau[0] + tau[2])};
  const Vec4<T> curves(f[0] + f[1] + f[2] + f[3], f[1] - f[3], f[2] - f[0], tau[0] + tau[2] - tau[1] - tau[3]);
  Vec4<T> r;
  for (int i = 0; i < 4; ++i) r[i] = lanes::select<T>(quadratic, paper[i], curves[i]);
  return r;
}

/// Each rotor's thrust over b that realises U exactly when the torque curve is d/b times the thrust
/// curve (always for the paper's curves; the identified curves' small difference is a yaw error
/// the yaw loop corrects, docs/theory.md#rotor-curves). For the paper's curves these are ω².
/// A rotor of efficiency η_i is asked for 1/η_i of its share (docs/theory.md#rotor-efficiency).
/// Negative: U infeasible.
template <class T> Vec4<T> mix_squared(const Vec4<T>& U, const VehicleFactors<T>& f) {
  Vec4<T> s;
  if (f.layout == RotorLayout::plus) {
    const T t = U[0] * f.per_thrust, r = U[1] * f.per_lift, q = U[2] * f.per_lift, y = U[3] * f.per_drag;
    s = {t - q + y, t + r - y, t + q + y, t - r - y};
  } else {
    const T t = U[0] * f.per_thrust, r = U[1] * f.per_thrust, q = U[2] * f.per_thrust, y = U[3] * f.per_drag;
    s = {t - r - q - y, t - r + q + y, t + r + q - y, t + r - q + y};
  }
  if (lanes::any(f.uneven))
    for (int i = 0; i < 4; ++i) s[i] = lanes::select<T>(f.uneven, s[i] * f.per_efficiency[i], s[i]);
  return s;
}
template <class T> Vec4<T> mix_squared(const Vec4<T>& U, const QuadParams<T>& p) { return mix_squared(U, VehicleFactors<T>(p)); }

/// Inverse mixing (docs/theory.md#mixing): U → rotor speeds. A negative thrust is clipped to 0
/// (ω = 0 on the paper's curve, the speed where the identified curve crosses zero again);
/// `saturated`, when given, is set to whether any clipping happened.
template <class T> Vec4<T> mix(const Vec4<T>& U, const VehicleFactors<T>& f, lanes::Mask<T>* saturated = nullptr) {
  const Vec4<T> w2 = mix_squared(U, f);
  lanes::Mask<T> clipped = false;
  Vec4<T> omega;
  for (int i = 0; i < 4; ++i) {
    clipped = clipped || w2[i] < T(0);
    omega[i] = lanes::select<T>(w2[i] > T(0), lanes::sqrt(w2[i]), T(0));
  }
  if (lanes::any(f.has_linear_thrust)) {
    // k1 ω + b ω² = b s: ω = (−k1 + sqrt(k1² + 4 b² s)) / 2b, s clipped at 0
    const T k1 = f.thrust_linear, b = f.thrust_quadratic;
    for (int i = 0; i < 4; ++i) {
      const T s = lanes::select<T>(w2[i] > T(0), w2[i], T(0));
      const T root = (lanes::sqrt(k1 * k1 + T(4) * b * b * s) - k1) / (T(2) * b);
      omega[i] = lanes::select<T>(f.has_linear_thrust, root, omega[i]);
    }
  }
  if (saturated) *saturated = clipped;
  return omega;
}
template <class T> Vec4<T> mix(const Vec4<T>& U, const QuadParams<T>& p, lanes::Mask<T>* saturated = nullptr) {
  return mix(U, VehicleFactors<T>(p), saturated);
}

/// Net rotor speed about +z_B (docs/theory.md#mixing), for the gyroscopic term: the rotors'
/// angular momentum is Jr Ω_r e3. `plus`: Ω_r = ω2 + ω4 − ω1 − ω3 (1 and 3 spin clockwise seen
/// from above); `x`: Ω_r = ω1 + ω3 − ω2 − ω4 (1 and 3 counter-clockwise).
template <class T> T omega_r(const Vec4<T>& omega, RotorLayout layout = RotorLayout::plus) {
  const T w = omega[1] + omega[3] - omega[0] - omega[2];
  return layout == RotorLayout::plus ? w : -w;
}

}  // namespace quadsmc
