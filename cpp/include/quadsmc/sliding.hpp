// The pieces a sliding-mode channel law is made of (docs/theory.md#composable-laws): a sliding surface, which
// gives the sliding variable s and the equivalent term v_eq of the law, and a reaching law, which
// adds the term that drives s to zero. Every formula is written once, per axis, on a scalar or a
// pack (lanes.hpp); the named laws of laws.hpp and the composite law are made of these functions.
#pragma once

#include "lanes.hpp"
#include "types.hpp"

// The pieces are always inlined into the law that uses them, so that a law made of pieces compiles
// to the same instructions (the same fused multiply-adds) as the law written out in one body.
#if defined(__GNUC__)
#define QUADSMC_PIECE __attribute__((always_inline)) inline
#else
#define QUADSMC_PIECE inline
#endif

namespace quadsmc {

namespace detail {
/// sat(x) = clamp(x, −1, 1)
template <class T> T sat(T x) { return lanes::clamp(x, T(-1), T(1)); }
template <class T> T clamp_unit(T x) { return sat(x); }
template <class T> T sign(T x) { return lanes::select<T>(x > T(0), T(1), lanes::select<T>(x < T(0), T(-1), T(0))); }

}  // namespace detail

/// Which terms of the double-power reaching law are smoothed by the boundary layer (docs/theory.md#gftsmc).
///   paper:     −k1 sig^ρ1(s) − k2 sig^ρ2(s) − η sat(s/Φ)   (only the switching term; the default)
///   saturated: −(k1 |s|^ρ1 + k2 |s|^ρ2 + η) sat(s/Φ)      (every term; kept for the ablation)
enum class Reaching { paper, saturated };

inline const char* to_string(Reaching r) { return r == Reaching::paper ? "paper" : "saturated"; }

/// The surfaces, per axis: each gives s and the equivalent term v_eq, the part of the correction
/// v that cancels what ṡ gets from the error dynamics ë = v + d (docs/theory.md#composable-laws).
namespace surface {

/// Linear: s = ė + c e, v_eq = −c ė, so ṡ = v − v_eq + d.
template <class T> QUADSMC_PIECE void linear(T c, T e, T de, T& s, T& v_eq) {
  s = de + c * e;
  v_eq = -c * de;
}

/// Integral: s = ė + c e + c_i z with z the clamped integral of e, v_eq = −c ė − c_i e (ṡ = v − v_eq + d).
template <class T> QUADSMC_PIECE void integral(T c, T ci, T z, T e, T de, T& s, T& v_eq) {
  s = de + c * e + ci * z;
  v_eq = -c * de - ci * e;
}
/// The integral's update before the surface reads it: z ← clamp(z + e dt, ±z_max).
template <class T> QUADSMC_PIECE T integrate(T z, T e, T dt, T z_max) { return lanes::clamp<T>(z + e * dt, -z_max, z_max); }

/// Nonsingular terminal: s = e + (1/β) sig^r(ė), v_eq = −β (1/r) sig^(2−r)(ė) with r = p/q
/// (`inv_beta` = 1/β, `rate_gain` = −β q/p); ṡ = (r/β)|ė|^(r−1) (v − v_eq + d), a non-negative
/// factor rather than 1.
template <class T> QUADSMC_PIECE void nonsingular_terminal(T r, T inv_beta, T rate_gain, T e, T de, T& s, T& v_eq) {
  const T ade = lanes::abs(de);
  // sig^(p/q)(ė) and sig^(2−p/q)(ė) from one log|ė| (see fast_terminal)
  const auto nonzero = ade > T(0), negative = de < T(0);
  const T l = lanes::log(ade);
  const T pow_r = lanes::select<T>(nonzero, lanes::exp(r * l), T(0));
  const T pow_2r = lanes::select<T>(nonzero, lanes::exp((T(2) - r) * l), T(0));
  const T sig_r = lanes::select<T>(negative, -pow_r, pow_r), sig_2r = lanes::select<T>(negative, -pow_2r, pow_2r);
  s = e + sig_r * inv_beta;
  v_eq = rate_gain * sig_2r;
}

/// ψ_ε(e) and ψ_ε'(e) of the global fast terminal surface (docs/theory.md#gftsmc): sig^γ2 outside
/// |e| ≤ ε, its C¹ quadratic continuation l1 e + l2 e|e| inside; `log_ae` = log|e|.
template <class T> QUADSMC_PIECE void psi_eps(T g2, T eps, T l1, T l2, T e, T log_ae, T& value, T& slope) {
  const T ae = lanes::abs(e);
  const auto outside = ae > eps;
  T v_out = T(0), s_out = T(0), v_in = T(0), s_in = T(0);
  if (lanes::any(outside)) {
    const T m = lanes::exp((g2 - T(1)) * log_ae);  // |e|^(γ2−1); |e|^γ2 = m |e|
    v_out = lanes::select<T>(e > T(0), m * ae, -m * ae);
    s_out = g2 * m;
  }
  if (!lanes::all(outside)) {
    v_in = l1 * e + l2 * e * ae;
    s_in = l1 + T(2) * l2 * ae;
  }
  value = lanes::select<T>(outside, v_out, v_in);
  slope = lanes::select<T>(outside, s_out, s_in);
}

/// Global fast terminal (paper eqs. 11–13): s = ė + α sig^γ1(e) + β ψ_ε(e),
/// v_eq = −α γ1 |e|^(γ1−1) ė − β ψ_ε'(e) ė (ṡ = v − v_eq + d).
// Powers are taken as exp(γ log x): one log per base and one exp per power, instead of a pow each
// (pow dominated the closed-loop step). A zero base gives log = −inf, exp(−inf) = 0, and the select
// keeps the exact 0 (docs/design.md#batch-engine).
template <class T> QUADSMC_PIECE void fast_terminal(T alpha, T beta, T gamma1, T gamma2, T eps, T l1, T l2, T e, T de, T& s, T& v_eq) {
  const T ae = lanes::abs(e);
  const auto nonzero = ae > T(0);
  const T log_ae = lanes::select<T>(nonzero, lanes::log(ae), T(0));
  const T m1 = lanes::select<T>(nonzero, lanes::exp((gamma1 - T(1)) * log_ae), T(0));  // |e|^(γ1−1), γ1 > 1
  const T sig1 = lanes::select<T>(e >= T(0), m1 * ae, -m1 * ae);                         // sig^γ1(e)
  T pv, ps;
  psi_eps(gamma2, eps, l1, l2, e, log_ae, pv, ps);
  s = de + alpha * sig1 + beta * pv;
  v_eq = -alpha * gamma1 * m1 * de - beta * ps * de;
}
/// The constants of ψ_ε inside |e| ≤ ε: l1 = (2−γ2) ε^(γ2−1), l2 = (γ2−1) ε^(γ2−2).
template <class T> QUADSMC_PIECE void fast_terminal_constants(T gamma2, T eps, T& l1, T& l2) {
  const T eps_pow = lanes::pow(eps, gamma2 - T(1));
  l1 = (T(2) - gamma2) * eps_pow;
  l2 = (gamma2 - T(1)) * eps_pow / eps;
}

}  // namespace surface

/// The reaching laws, per axis: v from the surface's s and v_eq (docs/theory.md#composable-laws).
namespace reaching {

/// Exponential (constant rate plus proportional rate): v = v_eq − k s − η sat(s/Φ); `inv_phi` = 1/Φ.
template <class T> QUADSMC_PIECE T exponential(T k, T eta, T inv_phi, T s, T v_eq) { return v_eq - k * s - eta * detail::sat(s * inv_phi); }

/// Double power (paper eq. 14): v = v_eq − k1 sig^ρ1(s) − k2 sig^ρ2(s) − η sat(s/Φ), or with every
/// term smoothed when `form` is saturated.
template <class T> QUADSMC_PIECE T double_power(T k1, T k2, T rho1, T rho2, T eta, T inv_phi, Reaching form, T s, T v_eq) {
  const T as = lanes::abs(s);
  const T log_as = lanes::log(as);
  // k1 |s|^ρ1 + k2 |s|^ρ2
  const T powers = lanes::select<T>(as > T(0), k1 * lanes::exp(rho1 * log_as) + k2 * lanes::exp(rho2 * log_as), T(0));
  const T sat_s = detail::sat(s * inv_phi);
  // paper: sig^ρ(s) is continuous for ρ > 0, so only η sign(s) is smoothed
  const T reach = form == Reaching::paper ? detail::sign(s) * powers + eta * sat_s : (powers + eta) * sat_s;
  return v_eq - reach;
}

/// Super-twisting (Levant's second-order algorithm): v = v_eq − k1 sig^½(s) + w, with the state w
/// updated after use, w ← w − k2 sign(s) dt (explicit Euler of ẇ = −k2 sign(s)). v is continuous:
/// the discontinuity sits under the integral.
template <class T> QUADSMC_PIECE T super_twisting(T k1, T k2, T s, T v_eq, T dt, T& w) {
  const T v = v_eq - k1 * lanes::sqrt(lanes::abs(s)) * detail::sign(s) + w;
  w = w - k2 * detail::sign(s) * dt;
  return v;
}

}  // namespace reaching

}  // namespace quadsmc
