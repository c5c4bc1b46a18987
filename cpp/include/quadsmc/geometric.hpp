// The geometric tracking laws of docs/theory.md#geometric: the Crazyflie firmware's Mellinger controller
// and the SE(3) controller of Lee, Leok and McClamroch (2010) as RotorPy's SE3Control writes it. Both
// turn a desired force F into a thrust along the current body axis and a desired rotation R_d, and
// a rotation error on SO(3) into moments; unlike the channel laws of laws.hpp they act on the whole
// attitude, not on three Euler channels. The formulas are written once here, on a scalar or a
// pack (lanes.hpp); the Controller (controller.hpp) calls them from its two loops.
#pragma once

#include "parameters.hpp"
#include "types.hpp"

namespace quadsmc {

/// Mellinger's law (Mellinger and Kumar 2011) as the Crazyflie firmware runs it, in acceleration
/// units (docs/theory.md#mellinger): per loop, a = −kp e − kd ė − ki z − kdd ṙ, clamped to ±limit,
/// with z the clamped integral of e and ṙ the backward difference of the loop's measured rate
/// (the velocity, the body rate). Position loop: e = p − p_d, a added to p̈_d + g e3; attitude loop:
/// e = e_R, the rate the body rate (desired rate zero, as in the firmware), no gyroscopic feedforward.
/// The struct's defaults are the firmware's position gains for the cf2x_L250 (mellinger_firmware gives
/// both loops' for any variant; default_controller the tuned sets).
template <class T> struct Mellinger {
  Vec3<T> kp = Vec3<T>(T(13.793103448275863), T(13.793103448275863), T(43.10344827586207));
  Vec3<T> kd = Vec3<T>(T(6.896551724137931), T(6.896551724137931), T(17.241379310344829));
  Vec3<T> ki = Vec3<T>::Constant(T(1.7241379310344829));
  Vec3<T> i_max = Vec3<T>(T(2), T(2), T(0.4));
  Vec3<T> kdd = Vec3<T>::Zero();
  Vec3<T> limit = Vec3<T>::Constant(std::numeric_limits<T>::infinity());
  static constexpr std::array<Param<Mellinger, T>, 6> params() {
    return {{{"kp", &Mellinger::kp, Range::gain0, Unit::rate2, "proportional gain on the error"},
             {"kd", &Mellinger::kd, Range::gain0, Unit::rate, "gain on the error's rate"},
             {"ki", &Mellinger::ki, Range::gain0, Unit::rate3, "gain on the error's clamped integral"},
             {"i_max", &Mellinger::i_max, Range::gain0, Unit::integral, "clamp of the integral"},
             {"kdd", &Mellinger::kdd, Range::gain0, Unit::one, "gain on the measured rate's backward difference"},
             {"limit", &Mellinger::limit, Range::limit, Unit::acceleration, "clamp of the correction a (inf: none)"}}};
  }
};

/// The SE(3) law (Lee, Leok and McClamroch 2010; RotorPy's SE3Control, docs/theory.md#se3): position
/// a = −kp e − kd ė added to p̈_d + g e3; attitude α = −kp e_R − kd (ω − ω_d), ω_d = (0, 0, ψ̇_d),
/// and M = J α + ω × J ω. Defaults: RotorPy's position gains for its Crazyflie (its attitude gains
/// are kp = 310, kd = 57 on every axis; default_controller gives the tuned sets).
template <class T> struct SE3 {
  Vec3<T> kp = Vec3<T>(T(6.5), T(6.5), T(15));
  Vec3<T> kd = Vec3<T>(T(4), T(4), T(9));
  static constexpr std::array<Param<SE3, T>, 2> params() {
    return {{{"kp", &SE3::kp, Range::gain0, Unit::rate2, "proportional gain on the error"},
             {"kd", &SE3::kd, Range::gain0, Unit::rate, "gain on the error's rate"}}};
  }
};

template <class A, class B, class F> void for_each_gain(Mellinger<A>& a, const Mellinger<B>& b, F&& f) { for_each_param(a, b, f); }
template <class A, class B, class F> void for_each_gain(SE3<A>& a, const SE3<B>& b, F&& f) { for_each_param(a, b, f); }

template <class T> Check validate(const Mellinger<T>& g, const char* prefix = "mellinger") { return validate_params(g, prefix); }
template <class T> Check validate(const SE3<T>& g, const char* prefix = "se3") { return validate_params(g, prefix); }

namespace geometric {

template <class T> using Columns = std::array<Vec3<T>, 3>;  // a rotation matrix by its columns

template <class T> Vec3<T> cross(const Vec3<T>& a, const Vec3<T>& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
template <class T> T dot(const Vec3<T>& a, const Vec3<T>& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/// R = Rz(ψ) Ry(θ) Rx(φ) (docs/theory.md#frames) by its columns.
template <class T> Columns<T> rotation(T phi, T theta, T psi) {
  T sf, cf, st, ct, sp, cp;
  lanes::sincos(phi, sf, cf), lanes::sincos(theta, st, ct), lanes::sincos(psi, sp, cp);
  return {Vec3<T>(ct * cp, ct * sp, -st), Vec3<T>(sf * st * cp - cf * sp, sf * st * sp + cf * cp, sf * ct),
          Vec3<T>(cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct)};
}

/// The ZYX Euler angles of R (θ from the clamped −R31).
template <class T> Vec3<T> euler(const Columns<T>& R) {
  return {lanes::atan2(R[1][2], R[2][2]), lanes::asin(lanes::clamp(-R[0][2], T(-1), T(1))), lanes::atan2(R[0][1], R[0][0])};
}

/// The desired rotation of docs/theory.md#geometric: b3_d along F, b2_d = b3_d × c1 / |b3_d × c1| with
/// c1 = (cos ψ_d, sin ψ_d, 0), b1_d = b2_d × b3_d. A zero F points b3_d up.
template <class T> Columns<T> desired_rotation(const Vec3<T>& F, T psi_d) {
  const T n = lanes::sqrt(dot(F, F));
  const auto none = !(n > T(0));
  const T inv = T(1) / lanes::select<T>(none, T(1), n);
  Vec3<T> b3(F[0] * inv, F[1] * inv, F[2] * inv);
  b3[0] = lanes::select<T>(none, T(0), b3[0]), b3[1] = lanes::select<T>(none, T(0), b3[1]);
  b3[2] = lanes::select<T>(none, T(1), b3[2]);
  T s, c;
  lanes::sincos(psi_d, s, c);
  Vec3<T> b2 = cross(b3, Vec3<T>(c, s, T(0)));
  const T inv2 = T(1) / lanes::sqrt(dot(b2, b2));
  b2 = Vec3<T>(b2[0] * inv2, b2[1] * inv2, b2[2] * inv2);
  return {cross(b2, b3), b2, b3};
}

/// e_R = ½ vee(R_dᵀ R − Rᵀ R_d) (docs/theory.md#geometric): entry (i, j) of R_dᵀ R is b_d,i · b_j.
template <class T> Vec3<T> rotation_error(const Columns<T>& Rd, const Columns<T>& R) {
  const auto m = [&](int i, int j) { return dot(Rd[i], R[j]); };
  return {T(0.5) * (m(2, 1) - m(1, 2)), T(0.5) * (m(0, 2) - m(2, 0)), T(0.5) * (m(1, 0) - m(0, 1))};
}

}  // namespace geometric
}  // namespace quadsmc
