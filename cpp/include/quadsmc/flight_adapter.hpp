// Flight-stack state to controller state (docs/design.md#flight-adapter). Flight stacks estimate attitude as
// a unit quaternion and measure body rates; the controller of theory.md#dual-loop works on ZYX Euler angles and
// Euler-angle rates (theory.md#frames). This header converts one into the other, with the singularity of the
// Euler map at |θ| = π/2 reported as a status instead of a division by cos θ ≈ 0.
#pragma once

#include "plant.hpp"
#include "types.hpp"

#include <cmath>

namespace quadsmc {

/// What a flight stack holds: inertial position and velocity (z up, theory.md#frames), the body-to-inertial
/// attitude as a quaternion (w, x, y, z) and the body rates (p, q, r) from the gyros.
template <class T> struct FlightState {
  Vec3<T> position = Vec3<T>::Zero();
  Vec3<T> velocity = Vec3<T>::Zero();
  Vec4<T> quaternion = Vec4<T>(T(1), T(0), T(0), T(0));
  Vec3<T> body_rates = Vec3<T>::Zero();
};

enum class AdapterStatus {
  ok,
  non_finite,           // an input is NaN or infinite
  not_unit_quaternion,  // | |q| − 1 | > 1e-3: not an attitude (a small drift is renormalised)
  near_singularity,     // |θ| > max_pitch: the Euler rates would need 1/cos θ
};

inline const char* to_string(AdapterStatus s) {
  switch (s) {
    case AdapterStatus::ok: return "ok";
    case AdapterStatus::non_finite: return "non-finite input";
    case AdapterStatus::not_unit_quaternion: return "quaternion is not of unit norm";
    case AdapterStatus::near_singularity: return "pitch beyond max_pitch (Euler-rate singularity)";
  }
  return "?";
}

/// The controller's 12-state (theory.md#frames: position, φ θ ψ, velocity, Euler rates) from a flight state.
/// Angles: φ = atan2(R32, R33), θ = asin(−R31), ψ = atan2(R21, R11) of the rotation matrix of q;
/// rates: η̇ = W(η) ω (theory.md#rigid-body). On any status but ok, `x` is left as it was.
template <class T> AdapterStatus to_controller_state(const FlightState<T>& in, Vec12<T>& x, T max_pitch = T(1.5)) {
  if (!in.position.allFinite() || !in.velocity.allFinite() || !in.quaternion.allFinite() || !in.body_rates.allFinite())
    return AdapterStatus::non_finite;
  const T n = in.quaternion.norm();
  if (!(std::abs(n - T(1)) <= T(1e-3))) return AdapterStatus::not_unit_quaternion;
  const T w = in.quaternion[0] / n, a = in.quaternion[1] / n, b = in.quaternion[2] / n, c = in.quaternion[3] / n;
  // the entries of R(q) that the ZYX angles need
  const T r11 = T(1) - T(2) * (b * b + c * c), r21 = T(2) * (a * b + w * c);
  const T r31 = T(2) * (a * c - w * b), r32 = T(2) * (b * c + w * a), r33 = T(1) - T(2) * (a * a + b * b);
  const T s31 = -r31 > T(1) ? T(1) : (-r31 < T(-1) ? T(-1) : -r31);
  const T theta = std::asin(s31);
  if (!(std::abs(theta) <= max_pitch)) return AdapterStatus::near_singularity;
  const T phi = std::atan2(r32, r33), psi = std::atan2(r21, r11);
  x.template segment<3>(0) = in.position;
  x[3] = phi;
  x[4] = theta;
  x[5] = psi;
  x.template segment<3>(6) = in.velocity;
  x.template segment<3>(9) = euler_rates(phi, theta, in.body_rates);  // the plant's own W(η) ω
  return AdapterStatus::ok;
}

/// The quaternion (w, x, y, z) of ZYX Euler angles, R = Rz(ψ) Ry(θ) Rx(φ): the inverse of the
/// angle part above, for tests and for flight stacks that keep Euler angles.
template <class T> Vec4<T> quaternion_from_euler(T phi, T theta, T psi) {
  const T cr = std::cos(phi / 2), sr = std::sin(phi / 2), cp = std::cos(theta / 2), sp = std::sin(theta / 2);
  const T cy = std::cos(psi / 2), sy = std::sin(psi / 2);
  return Vec4<T>(cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                 cr * cp * sy - sr * sp * cy);
}

}  // namespace quadsmc
