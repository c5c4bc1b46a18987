// The two plant models of docs/theory.md#plant: `paper` (eq. 6, Euler rates) and `rigid_body` (Newton–Euler, body rates).
#pragma once

#include <type_traits>

#include "channel_packs.hpp"
#include "lanes.hpp"
#include "params.hpp"

namespace quadsmc {

enum class PlantModel { paper, rigid_body };

inline const char* to_string(PlantModel m) { return m == PlantModel::paper ? "paper" : "rigid_body"; }

/// Sines and cosines of the three Euler angles, computed once per state for every formula below.
template <class T> struct EulerTrig {
  T sf, cf, st, ct, sp, cp;  // sin/cos of φ, θ, ψ

  EulerTrig() = default;
  EulerTrig(T phi, T theta, T psi) {
#if defined(QUADSMC_CHANNEL_PACKS)
    if constexpr (std::is_same_v<T, double>) {  // one vehicle: the three angles as one pack (channel_packs.hpp)
      using P = simd::Pack<4>;
      P sines, cosines;
      lanes::sincos(P::from(P::V{phi, theta, psi, psi}), sines, cosines);
      sf = sines[0], st = sines[1], sp = sines[2], cf = cosines[0], ct = cosines[1], cp = cosines[2];
      return;
    }
#endif
    lanes::sincos(phi, sf, cf), lanes::sincos(theta, st, ct), lanes::sincos(psi, sp, cp);
  }

  /// The sines and cosines of the angles advanced by `delta` (an RK4 stage's increment), from
  /// sin(a + δ) = sin a − (sin a (1 − cos δ) − cos a sin δ) and the like, with sin δ and 1 − cos δ
  /// from their Taylor series: exact to rounding for |δ| <= 1/32, where the first omitted terms
  /// are below 1e-17 relative (docs/design.md#step-cost). Callers check the bound (small_shift).
  EulerTrig shifted(const Vec3<T>& delta) const {
    EulerTrig r;
    shift(sf, cf, delta[0], r.sf, r.cf), shift(st, ct, delta[1], r.st, r.ct), shift(sp, cp, delta[2], r.sp, r.cp);
    return r;
  }
  static EulerTrig select(lanes::Mask<T> m, const EulerTrig& a, const EulerTrig& b) {
    EulerTrig r;
    r.sf = lanes::select<T>(m, a.sf, b.sf), r.cf = lanes::select<T>(m, a.cf, b.cf), r.st = lanes::select<T>(m, a.st, b.st);
    r.ct = lanes::select<T>(m, a.ct, b.ct), r.sp = lanes::select<T>(m, a.sp, b.sp), r.cp = lanes::select<T>(m, a.cp, b.cp);
    return r;
  }
  static lanes::Mask<T> small_shift(const Vec3<T>& delta) {
    const T bound = T(1.0 / 32.0);
    return lanes::abs(delta[0]) <= bound && lanes::abs(delta[1]) <= bound && lanes::abs(delta[2]) <= bound;
  }

  /// Body z axis in the inertial frame: third column of R = Rz(ψ) Ry(θ) Rx(φ) (docs/theory.md#frames).
  Vec3<T> thrust_direction() const { return {cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct}; }

  /// Euler-rate map η̇ = W(η) ω of docs/theory.md#rigid-body (singular at |θ| = π/2).
  Vec3<T> euler_rates(const Vec3<T>& body_rate) const {
    const T p = body_rate[0], q = body_rate[1], r = body_rate[2], inv_ct = T(1) / ct, tt = st * inv_ct;
    return {p + sf * tt * q + cf * tt * r, cf * q - sf * r, (sf * q + cf * r) * inv_ct};
  }

 private:
  static void shift(T s, T c, T d, T& s_out, T& c_out) {
    const T d2 = d * d;
    const T sin_d = d * (T(1) - d2 * (T(1.0 / 6) - d2 * (T(1.0 / 120) - d2 * T(1.0 / 5040))));
    const T versin_d = d2 * (T(0.5) - d2 * (T(1.0 / 24) - d2 * (T(1.0 / 720) - d2 * T(1.0 / 40320))));  // 1 − cos δ
    s_out = s - (s * versin_d - c * sin_d);
    c_out = c - (c * versin_d + s * sin_d);
  }
};

/// Body z axis in the inertial frame: third column of R = Rz(ψ) Ry(θ) Rx(φ) (docs/theory.md#frames).
template <class T> Vec3<T> thrust_direction(T phi, T theta, T psi) { return EulerTrig<T>(phi, theta, psi).thrust_direction(); }

/// Euler-rate map η̇ = W(η) ω of docs/theory.md#rigid-body (singular at |θ| = π/2).
template <class T> Vec3<T> euler_rates(T phi, T theta, const Vec3<T>& body_rate) {
  EulerTrig<T> trig;
  lanes::sincos(phi, trig.sf, trig.cf), lanes::sincos(theta, trig.st, trig.ct);
  return trig.euler_rates(body_rate);
}

/// Inverse map ω = W(η)⁻¹ η̇.
template <class T> Vec3<T> body_rates(T phi, T theta, const Vec3<T>& eta_dot) {
  T cf, sf, ct, st;
  lanes::sincos(phi, sf, cf), lanes::sincos(theta, st, ct);
  return {eta_dot[0] - st * eta_dot[2], cf * eta_dot[1] + sf * ct * eta_dot[2], -sf * eta_dot[1] + cf * ct * eta_dot[2]};
}

/// State derivative. `U` = (U1..U4), `Omega_r` the net rotor speed, `dist` = (d_x, d_y, d_z,
/// d_φ, d_θ, d_ψ) as accelerations, `air` the air's velocity (m/s; it acts through the air drag,
/// docs/theory.md#air-drag). The last three states are Euler rates for `paper` and body rates for
/// `rigid_body` (docs/theory.md#frames).
template <class T>
inline __attribute__((always_inline)) Vec12<T> plant_derivative(const Vec12<T>& x, const EulerTrig<T>& trig, const Vec4<T>& U,
                                                               T Omega_r, const Vec6<T>& dist, const VehicleFactors<T>& f,
                                                               PlantModel model, const Vec3<T>& air = Vec3<T>::Zero()) {
  Vec12<T> dx;
  // Translation, docs/theory.md#paper-model (shared by both models).
  const Vec3<T> b3 = trig.thrust_direction();
  const T a_thrust = U[0] * f.inv_mass;
  dx.template segment<3>(0) = x.template segment<3>(6);
  dx[idx::vx] = b3[0] * a_thrust + dist[0];
  dx[idx::vy] = b3[1] * a_thrust + dist[1];
  dx[idx::vz] = b3[2] * a_thrust - f.gravity + dist[2];
  if (lanes::any(f.has_drag)) {
    // −(c1/m)(v − w) − (c_axial/m)(b3·(v − w)) b3 − (c2/m)|v − w|(v − w); lanes without drag keep their value exactly
    const Vec3<T> rel = x.template segment<3>(6) - air;
    const T speed = lanes::sqrt(rel[0] * rel[0] + rel[1] * rel[1] + rel[2] * rel[2]);
    const T k = f.drag_linear + f.drag_quadratic * speed;
    const T axial = f.drag_axial * (b3[0] * rel[0] + b3[1] * rel[1] + b3[2] * rel[2]);
    for (int i = 0; i < 3; ++i)
      dx[idx::vx + i] = lanes::select<T>(f.has_drag, dx[idx::vx + i] - k * rel[i] - axial * b3[i], dx[idx::vx + i]);
  }

  // Rotation. Both models have the same right-hand side in their own rates r: paper eq. (6)
  // (docs/theory.md#paper-model) in Euler rates, and I ω̇ = −ω × (I ω) − Jr Ω_r (ω × e3) + τ + I d_η with
  // ω × e3 = (q, −p, 0) (docs/theory.md#rigid-body) in body rates.
  const T r1 = x[idx::r1], r2 = x[idx::r2], r3 = x[idx::r3];
  dx[idx::r1] = f.coupling_roll * r2 * r3 - f.gyro_roll * r2 * Omega_r + f.gain_roll * U[1] + dist[3];
  dx[idx::r2] = f.coupling_pitch * r1 * r3 + f.gyro_pitch * r1 * Omega_r + f.gain_pitch * U[2] + dist[4];
  dx[idx::r3] = f.coupling_yaw * r1 * r2 + f.gain_yaw * U[3] + dist[5];
  if (model == PlantModel::paper) {
    dx[idx::phi] = r1;
    dx[idx::theta] = r2;
    dx[idx::psi] = r3;
  } else {
    dx.template segment<3>(3) = trig.euler_rates(Vec3<T>(r1, r2, r3));
  }
  return dx;
}

/// The same with the trigonometric functions of the state's angles computed here; `trig` above
/// lets the RK4 stages share them.
template <class T>
Vec12<T> plant_derivative(const Vec12<T>& x, const Vec4<T>& U, T Omega_r, const Vec6<T>& dist, const QuadParams<T>& p,
                          PlantModel model, const Vec3<T>& air = Vec3<T>::Zero()) {
  return plant_derivative(x, EulerTrig<T>(x[idx::phi], x[idx::theta], x[idx::psi]), U, Omega_r, dist, VehicleFactors<T>(p), model,
                          air);
}

/// One classical RK4 step over [t, t + dt] with the disturbance held and the input given at the
/// start, the midpoint and the end (all equal for a held command; lagged motors move it). The
/// stages take the sines and cosines of their angles from the first stage's (EulerTrig::shifted)
/// unless an increment is too large for that.
template <class T>
Vec12<T> rk4_stages(const Vec12<T>& x, const Vec4<T>& U0, T W0, const Vec4<T>& U_mid, T W_mid, const Vec4<T>& U_end, T W_end,
                    const Vec6<T>& d, const VehicleFactors<T>& f, PlantModel model, T dt, const Vec3<T>& air = Vec3<T>::Zero()) {
  const T h = dt / T(2);
  const EulerTrig<T> trig(x[idx::phi], x[idx::theta], x[idx::psi]);
  // Per lane, so that a lane's result never depends on its pack mates' increments.
  const auto stage_trig = [&trig](const Vec12<T>& xs, const Vec3<T>& delta) {
    EulerTrig<T> r = trig.shifted(delta);
    const auto small = EulerTrig<T>::small_shift(delta);
    if (!lanes::all(small)) r = EulerTrig<T>::select(small, r, EulerTrig<T>(xs[idx::phi], xs[idx::theta], xs[idx::psi]));
    return r;
  };
  const Vec12<T> k1 = plant_derivative(x, trig, U0, W0, d, f, model, air);
  const Vec12<T> x2 = x + h * k1;
  const Vec12<T> k2 = plant_derivative<T>(x2, stage_trig(x2, h * k1.template segment<3>(3)), U_mid, W_mid, d, f, model, air);
  const Vec12<T> x3 = x + h * k2;
  const Vec12<T> k3 = plant_derivative<T>(x3, stage_trig(x3, h * k2.template segment<3>(3)), U_mid, W_mid, d, f, model, air);
  const Vec12<T> x4 = x + dt * k3;
  const Vec12<T> k4 = plant_derivative<T>(x4, stage_trig(x4, dt * k3.template segment<3>(3)), U_end, W_end, d, f, model, air);
  return x + (dt / T(6)) * (k1 + T(2) * k2 + T(2) * k3 + k4);
}

/// One classical RK4 step of the plant with U, Ω_r and the disturbance held over [t, t + dt].
template <class T>
Vec12<T> rk4_step(const Vec12<T>& x, const Vec4<T>& U, T Omega_r, const Vec6<T>& d, const VehicleFactors<T>& f, PlantModel model,
                  T dt, const Vec3<T>& air = Vec3<T>::Zero()) {
  return rk4_stages(x, U, Omega_r, U, Omega_r, U, Omega_r, d, f, model, dt, air);
}

template <class T>
Vec12<T> rk4_step(const Vec12<T>& x, const Vec4<T>& U, T Omega_r, const Vec6<T>& d, const QuadParams<T>& p, PlantModel model,
                  T dt, const Vec3<T>& air = Vec3<T>::Zero()) {
  return rk4_step(x, U, Omega_r, d, VehicleFactors<T>(p), model, dt, air);
}

/// Euler rates (φ̇, θ̇, ψ̇) of a state, whichever model it belongs to: what controllers receive.
template <class T> Vec3<T> euler_rates_of(const Vec12<T>& x, PlantModel model) {
  const Vec3<T> r = x.template segment<3>(9);
  return model == PlantModel::paper ? r : euler_rates(x[idx::phi], x[idx::theta], r);
}

}  // namespace quadsmc
