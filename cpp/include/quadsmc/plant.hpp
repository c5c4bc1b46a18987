// The two plant models of docs/theory.md §3: `paper` (eq. 6, Euler rates) and `rigid_body` (Newton–Euler, body rates).
#pragma once

#include "laws.hpp"  // QUADSMC_CHANNEL_PACKS
#include "params.hpp"

namespace quadsmc {

enum class PlantModel { paper, rigid_body };

inline const char* to_string(PlantModel m) { return m == PlantModel::paper ? "paper" : "rigid_body"; }

/// Body z axis in the inertial frame: third column of R = Rz(ψ) Ry(θ) Rx(φ) (docs/theory.md §1).
template <class T> Vec3<T> thrust_direction(T phi, T theta, T psi) {
  T cf, sf, ct, st, cp, sp;
#if defined(QUADSMC_CHANNEL_PACKS)
  if constexpr (std::is_same_v<T, double>) {  // one vehicle: the three angles as one pack (laws.hpp)
    using P = simd::Pack<4>;
    P sines, cosines;
    lanes::sincos(P::from(P::V{phi, theta, psi, psi}), sines, cosines);
    sf = sines[0], st = sines[1], sp = sines[2], cf = cosines[0], ct = cosines[1], cp = cosines[2];
  } else
#endif
  {
    lanes::sincos(phi, sf, cf), lanes::sincos(theta, st, ct), lanes::sincos(psi, sp, cp);
  }
  return {cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct};
}

/// Euler-rate map η̇ = W(η) ω of docs/theory.md §3.2 (singular at |θ| = π/2).
template <class T> Vec3<T> euler_rates(T phi, T theta, const Vec3<T>& body_rate) {
  T cf, sf;
  lanes::sincos(phi, sf, cf);
  const T ct = lanes::cos(theta), tt = lanes::tan(theta);
  const T p = body_rate[0], q = body_rate[1], r = body_rate[2];
  return {p + sf * tt * q + cf * tt * r, cf * q - sf * r, (sf * q + cf * r) / ct};
}

/// Inverse map ω = W(η)⁻¹ η̇.
template <class T> Vec3<T> body_rates(T phi, T theta, const Vec3<T>& eta_dot) {
  T cf, sf, ct, st;
  lanes::sincos(phi, sf, cf), lanes::sincos(theta, st, ct);
  return {eta_dot[0] - st * eta_dot[2], cf * eta_dot[1] + sf * ct * eta_dot[2], -sf * eta_dot[1] + cf * ct * eta_dot[2]};
}

/// State derivative. `U` = (U1..U4), `Omega_r` the net rotor speed, `dist` = (d_x, d_y, d_z,
/// d_φ, d_θ, d_ψ) as accelerations. The last three states are Euler rates for `paper` and body
/// rates for `rigid_body` (docs/theory.md §1).
template <class T>
inline __attribute__((always_inline)) Vec12<T> plant_derivative(const Vec12<T>& x, const Vec4<T>& U, T Omega_r, const Vec6<T>& dist,
                                                               const QuadParams<T>& p, PlantModel model) {
  const T phi = x[idx::phi], theta = x[idx::theta], psi = x[idx::psi];
  Vec12<T> dx;
  // Translation, docs/theory.md §3.1 (shared by both models).
  const Vec3<T> b3 = thrust_direction(phi, theta, psi);
  const T a_thrust = U[0] / p.mass;
  dx.template segment<3>(0) = x.template segment<3>(6);
  dx[idx::vx] = b3[0] * a_thrust + dist[0];
  dx[idx::vy] = b3[1] * a_thrust + dist[1];
  dx[idx::vz] = b3[2] * a_thrust - p.gravity + dist[2];

  const T r1 = x[idx::r1], r2 = x[idx::r2], r3 = x[idx::r3];
  const T l = p.arm_length, Jr = p.rotor_inertia;
  if (model == PlantModel::paper) {
    // docs/theory.md §3.1, paper eq. (6): r = (φ̇, θ̇, ψ̇).
    dx[idx::phi] = r1;
    dx[idx::theta] = r2;
    dx[idx::psi] = r3;
    // Each inertia ratio is a factor of its own: they depend on the vehicle only, so the four
    // RK4 stages inlined into rk4_step share one division each (a pack's divisions are slow).
    dx[idx::r1] = ((p.Iyy - p.Izz) / p.Ixx) * r2 * r3 - (Jr / p.Ixx) * r2 * Omega_r + (l / p.Ixx) * U[1] + dist[3];
    dx[idx::r2] = ((p.Izz - p.Ixx) / p.Iyy) * r1 * r3 + (Jr / p.Iyy) * r1 * Omega_r + (l / p.Iyy) * U[2] + dist[4];
    dx[idx::r3] = ((p.Ixx - p.Iyy) / p.Izz) * r1 * r2 + (T(1) / p.Izz) * U[3] + dist[5];
  } else {
    // docs/theory.md §3.2: I ω̇ = −ω × (I ω) − Jr Ω_r (ω × e3) + τ + I d_η, with ω × e3 = (q, −p, 0).
    const Vec3<T> w(r1, r2, r3);
    dx.template segment<3>(3) = euler_rates(phi, theta, w);
    dx[idx::r1] = ((p.Iyy - p.Izz) * r2 * r3 - Jr * Omega_r * r2 + l * U[1]) / p.Ixx + dist[3];
    dx[idx::r2] = ((p.Izz - p.Ixx) * r1 * r3 + Jr * Omega_r * r1 + l * U[2]) / p.Iyy + dist[4];
    dx[idx::r3] = ((p.Ixx - p.Iyy) * r1 * r2 + U[3]) / p.Izz + dist[5];
  }
  return dx;
}

/// One classical RK4 step of the plant with U, Ω_r and the disturbance held over [t, t + dt].
template <class T>
Vec12<T> rk4_step(const Vec12<T>& x, const Vec4<T>& U, T Omega_r, const Vec6<T>& d, const QuadParams<T>& p, PlantModel model,
                  T dt) {
  const Vec12<T> k1 = plant_derivative(x, U, Omega_r, d, p, model);
  const Vec12<T> k2 = plant_derivative<T>(x + (dt / T(2)) * k1, U, Omega_r, d, p, model);
  const Vec12<T> k3 = plant_derivative<T>(x + (dt / T(2)) * k2, U, Omega_r, d, p, model);
  const Vec12<T> k4 = plant_derivative<T>(x + dt * k3, U, Omega_r, d, p, model);
  return x + (dt / T(6)) * (k1 + T(2) * k2 + T(2) * k3 + k4);
}

/// Euler rates (φ̇, θ̇, ψ̇) of a state, whichever model it belongs to: what controllers receive.
template <class T> Vec3<T> euler_rates_of(const Vec12<T>& x, PlantModel model) {
  const Vec3<T> r = x.template segment<3>(9);
  return model == PlantModel::paper ? r : euler_rates(x[idx::phi], x[idx::theta], r);
}

}  // namespace quadsmc
