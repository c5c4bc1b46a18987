// Unit quaternions and rotation vectors for the estimator of docs/theory.md#kalman-filter, written in the
// lanes vocabulary (lanes.hpp) so that one vehicle and a pack of vehicles share them. A quaternion
// is Vec4 (w, x, y, z), body to inertial, Hamilton product; R(q) as in docs/design.md#flight-adapter.
#pragma once

#include "types.hpp"

namespace quadsmc {
namespace rot {

template <class T> using Mat3 = Eigen::Matrix<T, 3, 3>;

/// Hamilton product a ⊗ b.
template <class T> Vec4<T> multiply(const Vec4<T>& a, const Vec4<T>& b) {
  return {a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3], a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
          a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1], a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
}

template <class T> Vec4<T> conjugate(const Vec4<T>& q) { return {q[0], -q[1], -q[2], -q[3]}; }

template <class T> Vec4<T> normalized(const Vec4<T>& q) {
  const T inv = T(1) / lanes::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  return {q[0] * inv, q[1] * inv, q[2] * inv, q[3] * inv};
}

/// Exp(φ): the quaternion of the rotation vector φ (angle |φ| about φ/|φ|). Below 1e-4 rad the
/// Taylor series to the first omitted term below 1e-17 replaces the sin(θ/2)/θ quotient.
template <class T> Vec4<T> exp(const Vec3<T>& phi) {
  const T t2 = phi[0] * phi[0] + phi[1] * phi[1] + phi[2] * phi[2];
  const auto small = t2 < T(1e-8);
  const T theta = lanes::sqrt(lanes::select<T>(small, T(1), t2));
  T s, c;
  lanes::sincos(theta / T(2), s, c);
  const T k = lanes::select<T>(small, T(0.5) - t2 / T(48), s / theta);
  const T w = lanes::select<T>(small, T(1) - t2 / T(8), c);
  return {w, k * phi[0], k * phi[1], k * phi[2]};
}

/// Log(q): the rotation vector of q, the shorter way round (q and −q give the same vector).
template <class T> Vec3<T> log(const Vec4<T>& q) {
  const auto flip = q[0] < T(0);
  const T w = lanes::select<T>(flip, -q[0], q[0]);
  Vec3<T> v(q[1], q[2], q[3]);
  for (int i = 0; i < 3; ++i) v[i] = lanes::select<T>(flip, -v[i], v[i]);
  const T n2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
  const auto small = n2 < T(1e-16);
  const T n = lanes::sqrt(lanes::select<T>(small, T(1), n2));
  const T k = lanes::select<T>(small, T(2) / w, T(2) * lanes::atan2(n, w) / n);
  return k * v;
}

/// R(q), body to inertial.
template <class T> Mat3<T> matrix(const Vec4<T>& q) {
  const T w = q[0], x = q[1], y = q[2], z = q[3];
  Mat3<T> R;
  R(0, 0) = T(1) - T(2) * (y * y + z * z), R(0, 1) = T(2) * (x * y - w * z), R(0, 2) = T(2) * (x * z + w * y);
  R(1, 0) = T(2) * (x * y + w * z), R(1, 1) = T(1) - T(2) * (x * x + z * z), R(1, 2) = T(2) * (y * z - w * x);
  R(2, 0) = T(2) * (x * z - w * y), R(2, 1) = T(2) * (y * z + w * x), R(2, 2) = T(1) - T(2) * (x * x + y * y);
  return R;
}

/// [v]×, so that [v]× u = v × u.
template <class T> Mat3<T> skew(const Vec3<T>& v) {
  Mat3<T> S;
  S(0, 0) = T(0), S(0, 1) = -v[2], S(0, 2) = v[1];
  S(1, 0) = v[2], S(1, 1) = T(0), S(1, 2) = -v[0];
  S(2, 0) = -v[1], S(2, 1) = v[0], S(2, 2) = T(0);
  return S;
}

/// ZYX Euler angles (φ, θ, ψ) of q (docs/design.md#flight-adapter), θ clamped into [−π/2, π/2].
template <class T> Vec3<T> euler(const Vec4<T>& q) {
  const T w = q[0], a = q[1], b = q[2], c = q[3];
  const T r11 = T(1) - T(2) * (b * b + c * c), r21 = T(2) * (a * b + w * c);
  const T r31 = T(2) * (a * c - w * b), r32 = T(2) * (b * c + w * a), r33 = T(1) - T(2) * (a * a + b * b);
  return {lanes::atan2(r32, r33), lanes::asin(lanes::clamp(-r31, T(-1), T(1))), lanes::atan2(r21, r11)};
}

/// The quaternion of ZYX Euler angles, R = Rz(ψ) Ry(θ) Rx(φ) (docs/design.md#flight-adapter).
template <class T> Vec4<T> from_euler(T phi, T theta, T psi) {
  T sr, cr, sp, cp, sy, cy;
  lanes::sincos(phi / T(2), sr, cr), lanes::sincos(theta / T(2), sp, cp), lanes::sincos(psi / T(2), sy, cy);
  return {cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy};
}

}  // namespace rot
}  // namespace quadsmc
