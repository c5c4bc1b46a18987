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
template <class T> Vec4<T> speeds_from_squared(const Vec4<T>& w2, const VehicleFactors<T>& f, lanes::Mask<T>* saturated = nullptr) {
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
template <class T> Vec4<T> mix(const Vec4<T>& U, const VehicleFactors<T>& f, lanes::Mask<T>* saturated = nullptr) {
  return speeds_from_squared(mix_squared(U, f), f, saturated);
}

/// The inverse of speeds_from_squared on a rotor curve: ω → k1 ω / b + ω² (ω² on the paper's curve).
template <class T> T squared_from_speed(T omega, const VehicleFactors<T>& f) {
  return lanes::select<T>(f.has_linear_thrust, f.thrust_linear / f.thrust_quadratic * omega + omega * omega, omega * omega);
}

/// The largest λ in [0, 1] with base_i + λ part_i in [lo, hi] for every rotor (base inside the
/// bounds): the share of a command that a mixer with priorities keeps.
template <class T> T largest_fitting_share(const Vec4<T>& base, const Vec4<T>& part, T lo, T hi) {
  T lambda = T(1);
  for (int i = 0; i < 4; ++i) {
    const auto up = part[i] > T(0), moves = up || part[i] < T(0);
    const T limit = lanes::select<T>(up, hi - base[i], lo - base[i]) / lanes::select<T>(moves, part[i], T(1));
    lambda = lanes::select<T>(moves && limit < lambda, limit, lambda);
  }
  return lanes::clamp(lambda, T(0), T(1));
}

/// Inverse mixing with priorities (docs/theory.md#mixer-priorities): the thrust's share of every
/// rotor is kept, scaled into [lo, hi] only if the thrust alone does not fit; then the roll and
/// pitch shares are scaled by the largest common factor that fits, then the yaw share. Within the
/// limits it equals mix(); beyond them it never changes U1 to make room for a moment, where
/// clipping each rotor (mix, then a clip to the speed limits) raises U1 whenever a rotor is asked
/// below its floor. lo and hi are the limits as mix_squared's per-rotor values (squared_from_speed).
template <class T>
Vec4<T> mix_prioritized(const Vec4<T>& U, const VehicleFactors<T>& f, T lo, T hi, lanes::Mask<T>* saturated = nullptr) {
  const Vec4<T> thrust = mix_squared(Vec4<T>(U[0], T(0), T(0), T(0)), f);  // linear in U: the shares add up to mix_squared(U)
  const Vec4<T> tilt = mix_squared(Vec4<T>(T(0), U[1], U[2], T(0)), f);
  const Vec4<T> yaw = mix_squared(Vec4<T>(T(0), T(0), T(0), U[3]), f);
  T up = T(1), down = T(0);  // the thrust factor's range that keeps every rotor's thrust share in [lo, hi]
  for (int i = 0; i < 4; ++i) {
    const auto positive = thrust[i] > T(0);
    const T safe = lanes::select<T>(positive, thrust[i], T(1));
    up = lanes::select<T>(positive && hi < thrust[i] * up, hi / safe, up);
    down = lanes::select<T>(positive && lo > thrust[i] * down, lo / safe, down);
  }
  const T kappa = lanes::select<T>(up < T(1), up, lanes::select<T>(down > T(1) && down < up, down, T(1)));
  const Vec4<T> base = thrust * kappa;
  const T lambda_tilt = largest_fitting_share(base, tilt, lo, hi);
  const Vec4<T> with_tilt = base + tilt * lambda_tilt;
  const T lambda_yaw = largest_fitting_share(with_tilt, yaw, lo, hi);
  lanes::Mask<T> clipped = false;
  const Vec4<T> omega = speeds_from_squared(Vec4<T>(with_tilt + yaw * lambda_yaw), f, &clipped);
  if (saturated) *saturated = clipped || kappa != T(1) || lambda_tilt < T(1) || lambda_yaw < T(1);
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
