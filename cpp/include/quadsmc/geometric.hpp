// The geometric tracking laws of docs/theory.md#geometric: the Crazyflie firmware's Mellinger controller,
// the SE(3) controller of Lee, Leok and McClamroch (2010) as RotorPy's SE3Control writes it, incremental
// nonlinear dynamic inversion (INDI) and the L1-adaptive augmentation of SE(3). All turn a desired
// force F into a thrust along the current body axis and a desired rotation R_d, and a rotation error
// on SO(3) into moments; unlike the channel laws of laws.hpp they act on the whole attitude, not on
// three Euler channels. The formulas are written once here, on a scalar or a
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

/// INDI (Smeur, Chu and de Croon 2016; Tal and Karaman 2021; docs/theory.md#indi): a reference
/// acceleration a_ref = −kp e − kd ė (+ p̈_d) or α_ref = −kp e_R − kd (ω − ω_d), and the command the
/// increment u = u_f + B⁻¹ (a_ref − a_f) on the filtered measured acceleration a_f (the derivative
/// of the measured velocity or body rate through a second-order Butterworth low-pass at `cutoff`)
/// and the filtered applied command u_f (the last commands through a first-order actuator model
/// with time constant `lag`, then through the same low-pass). Where the vehicle measures its rotor
/// speeds (Controller::measure_rotor_speeds), `rotor_feedback` of the applied command is taken from
/// them through the model's rotor curves instead (motor-speed feedback, docs/theory.md#indi).
/// Defaults: SE3's RotorPy position gains and an 8 Hz filter with no actuator lag modelled and no
/// rotor feedback (default_controller gives the tuned sets).
template <class T> struct INDI {
  Vec3<T> kp = Vec3<T>(T(6.5), T(6.5), T(15));
  Vec3<T> kd = Vec3<T>(T(4), T(4), T(9));
  Vec3<T> cutoff = Vec3<T>::Constant(T(50.26548245743669));
  Vec3<T> lag = Vec3<T>::Zero();
  Vec3<T> rotor_feedback = Vec3<T>::Zero();
  static constexpr std::array<Param<INDI, T>, 5> params() {
    return {{{"kp", &INDI::kp, Range::gain0, Unit::rate2, "proportional gain of the reference acceleration"},
             {"kd", &INDI::kd, Range::gain0, Unit::rate, "rate gain of the reference acceleration"},
             {"cutoff", &INDI::cutoff, Range::gain, Unit::rate, "cut-off of the low-pass on the measured and applied signals (rad/s)"},
             {"lag", &INDI::lag, Range::gain0, Unit::time, "time constant of the actuator model (0: commands apply at once)"},
             {"rotor_feedback", &INDI::rotor_feedback, Range::share, Unit::one,
              "share of the applied command taken from the measured rotor speeds (1: motor-speed feedback, 0: the actuator model alone)"}}};
  }
};

/// The L1-adaptive augmentation of SE(3) (after L1Quad, Wu et al. 2023; docs/theory.md#l1): SE3's
/// a = −kp e − kd ė per loop, less the low-passed estimate σ̂ of what the model misses. A state
/// predictor of the velocity (or body rate) with pole −`predictor` runs on the model's acceleration
/// under the last commands (through a first-order actuator model with time constant `lag`, as
/// INDI's); σ̂ is the piecewise-constant adaptation law on the prediction error, and the
/// compensation σ̂ through a first-order low-pass at `cutoff`. Defaults: SE3's RotorPy position
/// gains, L1Quad's predictor pole 1 1/s, AdaptiveQuadBench's 50 rad/s cut-off and no lag.
template <class T> struct L1 {
  Vec3<T> kp = Vec3<T>(T(6.5), T(6.5), T(15));
  Vec3<T> kd = Vec3<T>(T(4), T(4), T(9));
  Vec3<T> predictor = Vec3<T>::Constant(T(1));
  Vec3<T> cutoff = Vec3<T>::Constant(T(50));
  Vec3<T> lag = Vec3<T>::Zero();
  static constexpr std::array<Param<L1, T>, 5> params() {
    return {{{"kp", &L1::kp, Range::gain0, Unit::rate2, "proportional gain on the error"},
             {"kd", &L1::kd, Range::gain0, Unit::rate, "gain on the error's rate"},
             {"predictor", &L1::predictor, Range::gain, Unit::rate, "the state predictor's pole, -predictor"},
             {"cutoff", &L1::cutoff, Range::gain, Unit::rate, "cut-off of the low-pass on the estimate (rad/s)"},
             {"lag", &L1::lag, Range::gain0, Unit::time, "time constant of the predictor's actuator model (0: commands apply at once)"}}};
  }
};

/// What INDI or L1 carries in one loop from one update to the next (zero at a reset). Both:
/// `actuated` the actuator model's output (position: U1 in entry 0; attitude: INDI's moments, L1's α).
///   INDI: `measured` the low-passed measured rate (v or ω) and `measured_rate` its derivative;
///   `filtered` and `filtered_rate` the actuated command through the same low-pass; `command` the last command.
///   L1: `measured` the predicted rate, `measured_rate` the prediction error, `estimate` σ̂,
///   `filtered` the low-passed σ̂, `command` the model's acceleration under the actuated command.
template <class T> struct GeometricState {
  Vec3<T> measured = Vec3<T>::Zero(), measured_rate = Vec3<T>::Zero();
  Vec3<T> actuated = Vec3<T>::Zero(), estimate = Vec3<T>::Zero(), filtered = Vec3<T>::Zero(), filtered_rate = Vec3<T>::Zero();
  Vec3<T> command = Vec3<T>::Zero();
  bool started = false;
  void reset() { *this = GeometricState{}; }
};

template <class A, class B, class F> void for_each_gain(INDI<A>& a, const INDI<B>& b, F&& f) { for_each_param(a, b, f); }
template <class A, class B, class F> void for_each_gain(L1<A>& a, const L1<B>& b, F&& f) { for_each_param(a, b, f); }
template <class T> Check validate(const INDI<T>& g, const char* prefix = "indi") { return validate_params(g, prefix); }
template <class T> Check validate(const L1<T>& g, const char* prefix = "l1") { return validate_params(g, prefix); }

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

/// 1 − e^(−x) for x ≥ 0 without the cancellation of the direct formula at small x (a loop period
/// over a time constant is ~1e-4): its series to x⁵ below 0.01 (relative error < 2e-13).
template <class T> T one_minus_exp_neg(T x) {
  const T series = x * (T(1) - x * (T(0.5) - x * (T(1) / T(6) - x * (T(1) / T(24) - x * (T(1) / T(120))))));
  return lanes::select<T>(x < T(0.01), series, T(1) - lanes::exp(-x));
}

/// One step of the second-order low-pass y'' = ω² (u − y) − 2ζω y' (ζ = 1/√2, Butterworth) by the
/// trapezoidal rule, as the command filter (docs/theory.md#indi): y and y' advance over dt.
template <class T> void low_pass2(const Vec3<T>& u, const Vec3<T>& w, T dt, Vec3<T>& y, Vec3<T>& dy) {
  const T h = dt / T(2), two_zeta = T(1.4142135623730951);
  for (int i = 0; i < 3; ++i) {
    const T w2 = w[i] * w[i], x = y[i], v = dy[i];
    const T a = w2 * (u[i] - x) - two_zeta * w[i] * v;
    const T v_next = (v + h * a + h * w2 * (u[i] - x - h * v)) / (T(1) + h * h * w2 + two_zeta * w[i] * h);
    y[i] = x + h * (v + v_next);
    dy[i] = v_next;
  }
}

}  // namespace geometric
}  // namespace quadsmc
