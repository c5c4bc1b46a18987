// The channel laws of docs/theory.md#laws. Each works per axis on the error e and its rate ė of three
// channels and returns the correction v (added to the reference acceleration) and the sliding
// variable s. Every gain is a per-axis triple; a scalar gain is a triple of equal entries. The
// sliding-mode laws are made of the surfaces and reaching laws of sliding.hpp: four named
// compositions (GFTSMC, NTSMC, SMC, STSMC) and the Composite law, which takes any surface with
// any reaching law it is compatible with.
// (Over 500 lines on purpose: every named law is a few lines over sliding.hpp's pieces, and the
// channel-law switch, its per-lane evaluation and the validation sit next to the laws they switch
// over, so that adding a law touches one header.)
#pragma once

#include <type_traits>

#include "lanes.hpp"
#include "parameters.hpp"
#include "sliding.hpp"
#include "types.hpp"

// With the channel packs (channel_packs.hpp), one vehicle's terminal laws take their three
// channels as one pack (ChannelLaw::evaluate_channels).
#include "channel_packs.hpp"
#include "geometric.hpp"

namespace quadsmc {

/// The built-in laws. The last four are geometric (geometric.hpp): they act on the whole attitude,
/// and a controller runs one of them in both loops or none.
enum class LawKind { gftsmc, ntsmc, smc, pid, stsmc, composite, mellinger, se3, indi, l1 };

constexpr bool is_geometric(LawKind k) { return k == LawKind::mellinger || k == LawKind::se3 || k == LawKind::indi || k == LawKind::l1; }

/// The law kinds compiled in (docs/embedding.md#law-set): bit k stands for the LawKind of value k.
/// Every kind by default; a flight build that flies one law defines QUADSMC_LAWS to its bit (1 for
/// GFTSMC, 1 << 8 for INDI), so that the others' code is left out of its flash, and validation
/// refuses a kind that is not compiled in.
#ifndef QUADSMC_LAWS
#define QUADSMC_LAWS 0x3FF
#endif
constexpr bool compiled(LawKind k) { return ((QUADSMC_LAWS) >> static_cast<int>(k)) & 1; }
constexpr bool geometric_compiled() {
  return compiled(LawKind::mellinger) || compiled(LawKind::se3) || compiled(LawKind::indi) || compiled(LawKind::l1);
}

inline const char* to_string(LawKind k) {
  switch (k) {
    case LawKind::gftsmc: return "gftsmc";
    case LawKind::ntsmc: return "ntsmc";
    case LawKind::smc: return "smc";
    case LawKind::pid: return "pid";
    case LawKind::stsmc: return "stsmc";
    case LawKind::composite: return "composite";
    case LawKind::mellinger: return "mellinger";
    case LawKind::se3: return "se3";
    case LawKind::indi: return "indi";
    case LawKind::l1: return "l1";
  }
  return "?";
}

/// What a law carries from one update to the next, per axis: the integral of the error (PID,
/// the integral surface, Mellinger), the super-twisting term w and the last measured rate (Mellinger's
/// rate difference; `started` once it holds one). Zero at the start and after a reset.
template <class T> struct LawState {
  Vec3<T> integral = Vec3<T>::Zero();
  Vec3<T> twist = Vec3<T>::Zero();
  Vec3<T> rate = Vec3<T>::Zero();
  bool started = false;
  void reset() { integral.setZero(), twist.setZero(), rate.setZero(), started = false; }
};

// --- The pieces of a sliding-mode law --------------------------------------------------------
// Each declares its parameters once (parameters.hpp): validation, copies, the Python classes and
// the FMU variables read these lists. The named laws below are made of these pieces.

/// s = ė + c e (sliding.hpp, surface::linear).
template <class T> struct LinearSurface {
  Vec3<T> c = Vec3<T>::Constant(T(2));
  static constexpr std::array<Param<LinearSurface, T>, 1> params() {
    return {{{"c", &LinearSurface::c, Range::gain, Unit::rate, "surface slope: s = de + c e"}}};
  }
};
/// s = ė + c e + c_i ∫e, the integral clamped to ±i_max (surface::integral).
template <class T> struct IntegralSurface {
  Vec3<T> c = Vec3<T>::Constant(T(2)), ci = Vec3<T>::Constant(T(1)), i_max = Vec3<T>::Constant(T(1));
  static constexpr std::array<Param<IntegralSurface, T>, 3> params() {
    return {{{"c", &IntegralSurface::c, Range::gain, Unit::rate, "weight of e"},
             {"ci", &IntegralSurface::ci, Range::gain0, Unit::none, "weight of the integral of e"},
             {"i_max", &IntegralSurface::i_max, Range::gain0, Unit::none, "clamp of the integral of e"}}};
  }
};
/// s = e + (1/β) sig^(p/q)(ė), p and q odd, 1 < p/q < 2 (surface::nonsingular_terminal).
template <class T> struct TerminalSurface {
  Vec3<T> beta = Vec3<T>::Constant(T(1)), p = Vec3<T>::Constant(T(5)), q = Vec3<T>::Constant(T(3));
  static constexpr std::array<Param<TerminalSurface, T>, 3> params() {
    return {{{"beta", &TerminalSurface::beta, Range::width, Unit::none, "weight: s = e + sig^(p/q)(de)/beta"},
             {"p", &TerminalSurface::p, Range::odd_integer, Unit::one, "numerator of the power p/q, with 1 < p/q < 2"},
             {"q", &TerminalSurface::q, Range::odd_integer, Unit::one, "denominator of the power p/q"}}};
  }
};
/// s = ė + α sig^γ1(e) + β ψ_ε(e) (surface::fast_terminal).
template <class T> struct FastTerminalSurface {
  Vec3<T> alpha = Vec3<T>::Constant(T(2)), beta = Vec3<T>::Constant(T(1));
  Vec3<T> gamma1 = Vec3<T>::Constant(T(1.4)), gamma2 = Vec3<T>::Constant(T(0.6)), eps = Vec3<T>::Constant(T(0.01));
  static constexpr std::array<Param<FastTerminalSurface, T>, 5> params() {
    return {{{"alpha", &FastTerminalSurface::alpha, Range::gain, Unit::none, "weight of sig^gamma1(e)"},
             {"beta", &FastTerminalSurface::beta, Range::gain, Unit::none, "weight of psi_eps(e)"},
             {"gamma1", &FastTerminalSurface::gamma1, Range::high_exponent, Unit::one, "exponent of the far term"},
             {"gamma2", &FastTerminalSurface::gamma2, Range::low_exponent, Unit::one, "exponent of the near term"},
             {"eps", &FastTerminalSurface::eps, Range::width, Unit::none, "singularity-avoidance threshold"}}};
  }
};
/// v = v_eq − k s − η sat(s/Φ) (reaching::exponential).
template <class T> struct ExponentialReaching {
  Vec3<T> k = Vec3<T>::Constant(T(5)), eta = Vec3<T>::Constant(T(1)), phi = Vec3<T>::Constant(T(0.1));
  static constexpr std::array<Param<ExponentialReaching, T>, 3> params() {
    return {{{"k", &ExponentialReaching::k, Range::gain0, Unit::none, "linear reaching gain of s"},
             {"eta", &ExponentialReaching::eta, Range::gain0, Unit::acceleration, "switching gain"},
             {"phi", &ExponentialReaching::phi, Range::width, Unit::none, "boundary layer"}}};
  }
};
/// v = v_eq − k1 sig^ρ1(s) − k2 sig^ρ2(s) − η sat(s/Φ) (reaching::double_power); `form` says which
/// terms the boundary layer smooths.
template <class T> struct PowerReaching {
  Vec3<T> k1 = Vec3<T>::Constant(T(2)), k2 = Vec3<T>::Constant(T(2));
  Vec3<T> rho1 = Vec3<T>::Constant(T(1.4)), rho2 = Vec3<T>::Constant(T(0.6));
  Vec3<T> eta = Vec3<T>::Constant(T(1)), phi = Vec3<T>::Constant(T(0.1));
  Reaching form = Reaching::paper;
  static constexpr std::array<Param<PowerReaching, T>, 6> params() {
    return {{{"k1", &PowerReaching::k1, Range::gain, Unit::none, "reaching gain of |s|^rho1"},
             {"k2", &PowerReaching::k2, Range::gain, Unit::none, "reaching gain of |s|^rho2"},
             {"rho1", &PowerReaching::rho1, Range::high_exponent, Unit::one, "reaching exponent of the far term"},
             {"rho2", &PowerReaching::rho2, Range::low_exponent, Unit::one, "reaching exponent of the near term"},
             {"eta", &PowerReaching::eta, Range::gain0, Unit::acceleration, "constant reaching (switching) gain"},
             {"phi", &PowerReaching::phi, Range::width, Unit::none, "boundary layer"}}};
  }
};
/// v = v_eq − k1 sig^½(s) + w, ẇ = −k2 sign(s) (reaching::super_twisting).
template <class T> struct SuperTwisting {
  Vec3<T> k1 = Vec3<T>::Constant(T(3)), k2 = Vec3<T>::Constant(T(2));
  static constexpr std::array<Param<SuperTwisting, T>, 2> params() {
    return {{{"k1", &SuperTwisting::k1, Range::gain, Unit::none, "gain of sig^(1/2)(s)"},
             {"k2", &SuperTwisting::k2, Range::gain, Unit::none, "gain of the integral of sign(s)"}}};
  }
};

// Each piece's ranges; `prefix` names the piece in the messages ("position.surface.c[0] must be ...").
template <class T> Check validate(const LinearSurface<T>& g, const char* prefix) { return validate_params(g, prefix); }
template <class T> Check validate(const IntegralSurface<T>& g, const char* prefix) { return validate_params(g, prefix); }
template <class T> Check validate(const FastTerminalSurface<T>& g, const char* prefix) { return validate_params(g, prefix); }
template <class T> Check validate(const ExponentialReaching<T>& g, const char* prefix) { return validate_params(g, prefix); }
template <class T> Check validate(const SuperTwisting<T>& g, const char* prefix) { return validate_params(g, prefix); }
/// p and q odd integers with 1 < p/q < 2 on every axis.
template <class T> Check validate(const TerminalSurface<T>& g, const char* prefix) {
  Check c = validate_params(g, prefix);
  char name[128];
  for (int i = 0; i < 3 && c.ok; ++i) {
    const double r = static_cast<double>(g.p[i]) / static_cast<double>(g.q[i]);
    std::snprintf(name, sizeof(name), "%s[%d]", static_cast<const char*>(detail::Name(prefix, "p/q")), i);
    if (!(r > 1.0 && r < 2.0)) c.fail(name, "in (1, 2)", r);
  }
  return c;
}
template <class T> Check validate(const PowerReaching<T>& g, const char* prefix) {
  Check c = validate_params(g, prefix);
  if (c && g.form != Reaching::paper && g.form != Reaching::saturated) {
    std::snprintf(c.message, sizeof(c.message), "%s must be 'paper' or 'saturated'",
                  static_cast<const char*>(detail::Name(prefix, "form")));
    c.ok = false;
  }
  return c;
}

/// A named law made of a surface S and a reaching law R (docs/theory.md#composable-laws): their parameters,
/// side by side, are the law's; its ranges are theirs.
template <class T, template <class> class S, template <class> class R> struct Composed : S<T>, R<T> {
  using Surface = S<T>;
  using ReachingLaw = R<T>;
  const Surface& surface_piece() const { return *this; }
  const ReachingLaw& reaching_piece() const { return *this; }
};
template <class Law> Check validate_composed(const Law& g, const char* prefix) {
  Check c = validate(g.surface_piece(), prefix);
  return c ? validate(g.reaching_piece(), prefix) : c;
}

/// Global fast terminal SMC, docs/theory.md#gftsmc (paper eqs. 11–16, 26–29): the fast terminal
/// surface with the double-power reaching law,
///   s = ė + α sig^γ1(e) + β ψ_ε(e),  v = −α γ1 |e|^(γ1−1) ė − β ψ_ε'(e) ė − k1 sig^ρ1(s) − k2 sig^ρ2(s) − η sat(s/Φ)
/// with ψ_ε the C¹ quadratic continuation of sig^γ2 inside |e| ≤ ε (singularity avoidance), and
/// the reaching law's alternative form chosen by `form`.
template <class T> struct GFTSMC : Composed<T, FastTerminalSurface, PowerReaching> {
  /// The pieces' parameters in the paper's order, ε last (the order every repr, and so every
  /// stored study's definition, has).
  static constexpr auto params() {
    return reorder_params(join_params<GFTSMC, T>(FastTerminalSurface<T>::params(), PowerReaching<T>::params()),
                          {0, 1, 2, 3, 5, 6, 7, 8, 9, 10, 4});
  }

  /// What the law divides by or takes a power of that depends on its gains only, per axis: made
  /// once per gain set (a Controller does it at construction) instead of at every update
  /// (docs/design.md#step-cost). The standalone evaluate() below makes it per call.
  struct Constants {
    Vec3<T> inv_phi;  // 1/Φ
    Vec3<T> l1, l2;   // ψ_ε inside |e| <= ε: l1 = (2−γ2) ε^(γ2−1), l2 = (γ2−1) ε^(γ2−2)
  };
  Constants constants() const {
    Constants c;
    for (int i = 0; i < 3; ++i) {
      c.inv_phi[i] = T(1) / this->phi[i];
      surface::fast_terminal_constants(this->gamma2[i], this->eps[i], c.l1[i], c.l2[i]);
    }
    return c;
  }

  void evaluate(const Vec3<T>& e, const Vec3<T>& de, Vec3<T>& v, Vec3<T>& s) const { evaluate(e, de, constants(), v, s); }
  void evaluate(const Vec3<T>& e, const Vec3<T>& de, const Constants& k, Vec3<T>& v, Vec3<T>& s) const {
    for (int i = 0; i < 3; ++i) axis(i, e[i], de[i], k, v[i], s[i]);
  }

  /// One channel: the gains of axis i on error e and rate de (sliding.hpp).
  void axis(int i, T e, T de, const Constants& k, T& v, T& s) const {
    const FastTerminalSurface<T>& f = *this;
    const PowerReaching<T>& r = *this;
    T v_eq;
    surface::fast_terminal(f.alpha[i], f.beta[i], f.gamma1[i], f.gamma2[i], f.eps[i], k.l1[i], k.l2[i], e, de, s, v_eq);
    v = reaching::double_power(r.k1[i], r.k2[i], r.rho1[i], r.rho2[i], r.eta[i], k.inv_phi[i], r.form, s, v_eq);
  }
};

/// Every per-axis gain of a law, paired between two instances (e.g. a pack and a scalar one), and
/// its options copied: the one list of its fields (params()), for code that copies or rearranges gains.
template <class A, class B, class F> void for_each_gain(GFTSMC<A>& a, const GFTSMC<B>& b, F&& f) {
  for_each_param(a, b, f);
  a.form = b.form;
}
template <class A, class B, class F> void for_each_constant(typename GFTSMC<A>::Constants& a, const typename GFTSMC<B>::Constants& b, F&& f) {
  f(a.inv_phi, b.inv_phi), f(a.l1, b.l1), f(a.l2, b.l2);
}

template <class T> Check validate(const GFTSMC<T>& g, const char* prefix = "gftsmc") { return validate_composed(g, prefix); }

/// Nonsingular terminal SMC, docs/theory.md#ntsmc: the nonsingular terminal surface with the
/// exponential reaching law,
///   s = e + (1/β) sig^(p/q)(ė),  v = −β (q/p) sig^(2−p/q)(ė) − k s − η sat(s/Φ),  p, q odd, 1 < p/q < 2.
template <class T> struct NTSMC : Composed<T, TerminalSurface, ExponentialReaching> {
  static constexpr auto params() {
    return join_params<NTSMC, T>(TerminalSurface<T>::params(), ExponentialReaching<T>::params());
  }

  /// The law's quotients of gains, per axis (see GFTSMC::Constants).
  struct Constants {
    Vec3<T> r, inv_beta, rate_gain, inv_phi;  // p/q, 1/β, −β q/p, 1/Φ
  };
  Constants constants() const {
    Constants c;
    for (int i = 0; i < 3; ++i) {
      c.r[i] = this->p[i] / this->q[i];
      c.inv_beta[i] = T(1) / this->beta[i];
      c.rate_gain[i] = -this->beta[i] * (this->q[i] / this->p[i]);
      c.inv_phi[i] = T(1) / this->phi[i];
    }
    return c;
  }

  void evaluate(const Vec3<T>& e, const Vec3<T>& de, Vec3<T>& v, Vec3<T>& s) const { evaluate(e, de, constants(), v, s); }
  void evaluate(const Vec3<T>& e, const Vec3<T>& de, const Constants& c, Vec3<T>& v, Vec3<T>& s) const {
    for (int i = 0; i < 3; ++i) axis(i, e[i], de[i], c, v[i], s[i]);
  }

  /// One channel: the gains of axis i on error e and rate de (sliding.hpp).
  void axis(int i, T e, T de, const Constants& c, T& v, T& s) const {
    T v_eq;
    surface::nonsingular_terminal(c.r[i], c.inv_beta[i], c.rate_gain[i], e, de, s, v_eq);
    v = reaching::exponential(this->k[i], this->eta[i], c.inv_phi[i], s, v_eq);
  }
};

template <class A, class B, class F> void for_each_gain(NTSMC<A>& a, const NTSMC<B>& b, F&& f) { for_each_param(a, b, f); }
template <class A, class B, class F> void for_each_constant(typename NTSMC<A>::Constants& a, const typename NTSMC<B>::Constants& b, F&& f) {
  f(a.r, b.r), f(a.inv_beta, b.inv_beta), f(a.rate_gain, b.rate_gain), f(a.inv_phi, b.inv_phi);
}

template <class T> Check validate(const NTSMC<T>& g, const char* prefix = "ntsmc") { return validate_composed(g, prefix); }

/// Conventional SMC, docs/theory.md#smc: the linear surface with the exponential reaching law,
/// s = ė + c e,  v = −c ė − k s − η sat(s/Φ).
template <class T> struct SMC : Composed<T, LinearSurface, ExponentialReaching> {
  static constexpr auto params() { return join_params<SMC, T>(LinearSurface<T>::params(), ExponentialReaching<T>::params()); }

  struct Constants {
    Vec3<T> inv_phi;  // 1/Φ (see GFTSMC::Constants)
  };
  Constants constants() const {
    Constants r;
    for (int i = 0; i < 3; ++i) r.inv_phi[i] = T(1) / this->phi[i];
    return r;
  }

  void evaluate(const Vec3<T>& e, const Vec3<T>& de, Vec3<T>& v, Vec3<T>& s) const { evaluate(e, de, constants(), v, s); }
  void evaluate(const Vec3<T>& e, const Vec3<T>& de, const Constants& k_, Vec3<T>& v, Vec3<T>& s) const {
    for (int i = 0; i < 3; ++i) {
      T v_eq;
      surface::linear(this->c[i], e[i], de[i], s[i], v_eq);
      v[i] = reaching::exponential(this->k[i], this->eta[i], k_.inv_phi[i], s[i], v_eq);
    }
  }
};

template <class A, class B, class F> void for_each_gain(SMC<A>& a, const SMC<B>& b, F&& f) { for_each_param(a, b, f); }

template <class T> Check validate(const SMC<T>& g, const char* prefix = "smc") { return validate_composed(g, prefix); }

/// PID, docs/theory.md#pid: I ← clamp(I + e dt, ±I_max), v = −Kp e − Ki I − Kd ė (derivative on the
/// measured rate). The integrator state lives with the caller; `s` reports the integral.
template <class T> struct PID {
  Vec3<T> kp = Vec3<T>::Constant(T(4)), ki = Vec3<T>::Constant(T(0.5)), kd = Vec3<T>::Constant(T(3));
  Vec3<T> i_max = Vec3<T>::Constant(T(1));
  static constexpr std::array<Param<PID, T>, 4> params() {
    return {{{"kp", &PID::kp, Range::gain0, Unit::none, "proportional gain"},
             {"ki", &PID::ki, Range::gain0, Unit::none, "integral gain"},
             {"kd", &PID::kd, Range::gain0, Unit::none, "derivative gain"},
             {"i_max", &PID::i_max, Range::gain0, Unit::none, "integrator clamp"}}};
  }

  void evaluate(const Vec3<T>& e, const Vec3<T>& de, T dt, Vec3<T>& integral, Vec3<T>& v) const {
    for (int i = 0; i < 3; ++i) {
      integral[i] = lanes::clamp<T>(integral[i] + e[i] * dt, -i_max[i], i_max[i]);
      v[i] = -kp[i] * e[i] - ki[i] * integral[i] - kd[i] * de[i];
    }
  }
};

template <class A, class B, class F> void for_each_gain(PID<A>& a, const PID<B>& b, F&& f) { for_each_param(a, b, f); }

template <class T> Check validate(const PID<T>& g, const char* prefix = "pid") { return validate_params(g, prefix); }

/// Super-twisting SMC, docs/theory.md#composable-laws: the linear surface s = ė + c e with the super-twisting
/// reaching law, v = −c ė − k1 sig^½(s) + w, ẇ = −k2 sign(s). The command is continuous.
template <class T> struct STSMC : Composed<T, LinearSurface, SuperTwisting> {
  static constexpr auto params() { return join_params<STSMC, T>(LinearSurface<T>::params(), SuperTwisting<T>::params()); }

  /// One channel; `w` is the axis' super-twisting state, advanced by dt.
  void axis(int i, T e, T de, T dt, T& w, T& v, T& s) const {
    T v_eq;
    surface::linear(this->c[i], e, de, s, v_eq);
    v = reaching::super_twisting(this->k1[i], this->k2[i], s, v_eq, dt, w);
  }
  void evaluate(const Vec3<T>& e, const Vec3<T>& de, T dt, Vec3<T>& twist, Vec3<T>& v, Vec3<T>& s) const {
    for (int i = 0; i < 3; ++i) axis(i, e[i], de[i], dt, twist[i], v[i], s[i]);
  }
};

template <class A, class B, class F> void for_each_gain(STSMC<A>& a, const STSMC<B>& b, F&& f) { for_each_param(a, b, f); }

template <class T> Check validate(const STSMC<T>& g, const char* prefix = "stsmc") { return validate_composed(g, prefix); }

// --- The composite law -------------------------------------------------------------------------

enum class SurfaceKind { linear, integral, nonsingular_terminal, fast_terminal };
enum class ReachingKind { exponential, double_power, super_twisting };

inline const char* to_string(SurfaceKind k) {
  switch (k) {
    case SurfaceKind::linear: return "linear";
    case SurfaceKind::integral: return "integral";
    case SurfaceKind::nonsingular_terminal: return "nonsingular_terminal";
    case SurfaceKind::fast_terminal: return "fast_terminal";
  }
  return "?";
}
inline const char* to_string(ReachingKind k) {
  switch (k) {
    case ReachingKind::exponential: return "exponential";
    case ReachingKind::double_power: return "double_power";
    case ReachingKind::super_twisting: return "super_twisting";
  }
  return "?";
}

/// A sliding surface with a reaching law (docs/theory.md#composable-laws). The named laws are compositions:
/// GFTSMC = fast_terminal + double_power, NTSMC = nonsingular_terminal + exponential,
/// SMC = linear + exponential, STSMC = linear + super_twisting, and the same pieces here give the
/// same results bit for bit. Only the pieces the kinds select are read.
template <class T> struct Composite {
  SurfaceKind surface = SurfaceKind::linear;
  ReachingKind reaching = ReachingKind::exponential;
  LinearSurface<T> linear;
  IntegralSurface<T> integral;
  TerminalSurface<T> terminal;
  FastTerminalSurface<T> fast_terminal;
  ExponentialReaching<T> exponential;
  PowerReaching<T> power;
  SuperTwisting<T> twisting;

  /// The pieces' quotients and powers of gains, per axis (see GFTSMC::Constants).
  struct Constants {
    Vec3<T> r, inv_beta, rate_gain;  // nonsingular terminal: p/q, 1/β, −β q/p
    Vec3<T> l1, l2;                  // fast terminal: ψ_ε inside |e| ≤ ε
    Vec3<T> inv_phi;                 // exponential or double power: 1/Φ
  };
  Constants constants() const {
    Constants k;
    k.r = k.inv_beta = k.rate_gain = k.l1 = k.l2 = k.inv_phi = Vec3<T>::Zero();
    for (int i = 0; i < 3; ++i) {
      if (surface == SurfaceKind::nonsingular_terminal) {
        k.r[i] = terminal.p[i] / terminal.q[i];
        k.inv_beta[i] = T(1) / terminal.beta[i];
        k.rate_gain[i] = -terminal.beta[i] * (terminal.q[i] / terminal.p[i]);
      }
      if (surface == SurfaceKind::fast_terminal)
        surface::fast_terminal_constants(fast_terminal.gamma2[i], fast_terminal.eps[i], k.l1[i], k.l2[i]);
      if (reaching == ReachingKind::exponential) k.inv_phi[i] = T(1) / exponential.phi[i];
      if (reaching == ReachingKind::double_power) k.inv_phi[i] = T(1) / power.phi[i];
    }
    return k;
  }

  /// One channel: `z` and `w` are the axis' integral and super-twisting states, advanced by dt.
  void axis(int i, T e, T de, T dt, const Constants& k, T& z, T& w, T& v, T& s) const {
    T v_eq = T(0);
    s = T(0), v = T(0);  // every kind is handled below; validate() refuses any other
    switch (surface) {
      case SurfaceKind::linear: surface::linear(linear.c[i], e, de, s, v_eq); break;
      case SurfaceKind::integral:
        z = surface::integrate(z, e, dt, integral.i_max[i]);
        surface::integral(integral.c[i], integral.ci[i], z, e, de, s, v_eq);
        break;
      case SurfaceKind::nonsingular_terminal: surface::nonsingular_terminal(k.r[i], k.inv_beta[i], k.rate_gain[i], e, de, s, v_eq); break;
      case SurfaceKind::fast_terminal: {
        const FastTerminalSurface<T>& f = fast_terminal;
        surface::fast_terminal(f.alpha[i], f.beta[i], f.gamma1[i], f.gamma2[i], f.eps[i], k.l1[i], k.l2[i], e, de, s, v_eq);
        break;
      }
    }
    switch (reaching) {
      case ReachingKind::exponential: v = reaching::exponential(exponential.k[i], exponential.eta[i], k.inv_phi[i], s, v_eq); break;
      case ReachingKind::double_power: {
        const PowerReaching<T>& r = power;
        v = reaching::double_power(r.k1[i], r.k2[i], r.rho1[i], r.rho2[i], r.eta[i], k.inv_phi[i], r.form, s, v_eq);
        break;
      }
      case ReachingKind::super_twisting: v = reaching::super_twisting(twisting.k1[i], twisting.k2[i], s, v_eq, dt, w); break;
    }
  }
  void evaluate(const Vec3<T>& e, const Vec3<T>& de, T dt, const Constants& k, LawState<T>& st, Vec3<T>& v, Vec3<T>& s) const {
    for (int i = 0; i < 3; ++i) axis(i, e[i], de[i], dt, k, st.integral[i], st.twist[i], v[i], s[i]);
  }
  /// Whether the channel pack path (ChannelLaw::evaluate_channels) pays: a surface or reaching
  /// law with powers.
  bool has_powers() const {
    return surface == SurfaceKind::nonsingular_terminal || surface == SurfaceKind::fast_terminal ||
           reaching == ReachingKind::double_power;
  }
};

template <class A, class B, class F> void for_each_gain(Composite<A>& a, const Composite<B>& b, F&& f) {
  a.surface = b.surface, a.reaching = b.reaching;
  for_each_param(a.linear, b.linear, f);
  for_each_param(a.integral, b.integral, f);
  for_each_param(a.terminal, b.terminal, f);
  for_each_param(a.fast_terminal, b.fast_terminal, f);
  for_each_param(a.exponential, b.exponential, f);
  for_each_param(a.power, b.power, f);
  a.power.form = b.power.form;
  for_each_param(a.twisting, b.twisting, f);
}
template <class A, class B, class F> void for_each_constant(typename Composite<A>::Constants& a, const typename Composite<B>::Constants& b, F&& f) {
  f(a.r, b.r), f(a.inv_beta, b.inv_beta), f(a.rate_gain, b.rate_gain), f(a.l1, b.l1), f(a.l2, b.l2), f(a.inv_phi, b.inv_phi);
}

/// The selected pieces' ranges, and the compositions without a stability argument refused:
/// super-twisting needs ṡ = v − v_eq + d, which the nonsingular terminal surface does not give
/// (docs/theory.md#composable-laws). Messages name the piece: "position.surface.c[0] must be ...".
template <class T> Check validate(const Composite<T>& g, const char* prefix = "composite") {
  const detail::Name surface(prefix, "surface"), reaching(prefix, "reaching");
  Check c;
  switch (g.surface) {
    case SurfaceKind::linear: c = validate(g.linear, surface); break;
    case SurfaceKind::integral: c = validate(g.integral, surface); break;
    case SurfaceKind::nonsingular_terminal: c = validate(g.terminal, surface); break;
    case SurfaceKind::fast_terminal: c = validate(g.fast_terminal, surface); break;
    default: c.fail_text("the composite surface must be 'linear', 'integral', 'nonsingular_terminal' or 'fast_terminal'");
  }
  if (!c) return c;
  switch (g.reaching) {
    case ReachingKind::exponential: c = validate(g.exponential, reaching); break;
    case ReachingKind::double_power: c = validate(g.power, reaching); break;
    case ReachingKind::super_twisting: c = validate(g.twisting, reaching); break;
    default: c.fail_text("the composite reaching law must be 'exponential', 'double_power' or 'super_twisting'");
  }
  if (c && g.reaching == ReachingKind::super_twisting && g.surface == SurfaceKind::nonsingular_terminal) {
    std::snprintf(c.message, sizeof(c.message),
                  "%s: the super-twisting reaching law needs a surface with ds/dt = v - v_eq + d (linear, integral or "
                  "fast_terminal); the nonsingular terminal surface scales it by (r/beta)|de|^(r-1)",
                  prefix);
    c.ok = false;
  }
  return c;
}

/// One loop's law, chosen at run time without virtual calls or heap: a tagged set of the laws.
template <class T> struct ChannelLaw {
  LawKind kind = LawKind::gftsmc;
  GFTSMC<T> gftsmc;
  NTSMC<T> ntsmc;
  SMC<T> smc;
  PID<T> pid;
  STSMC<T> stsmc;
  Composite<T> composite;
  Mellinger<T> mellinger;  // geometric (the Controller runs them, geometric.hpp)
  SE3<T> se3;
  INDI<T> indi;
  L1<T> l1;

  /// The chosen law's constants (GFTSMC::Constants); the others are left at their defaults.
  struct Constants {
    typename GFTSMC<T>::Constants gftsmc;
    typename NTSMC<T>::Constants ntsmc;
    typename SMC<T>::Constants smc;
    typename Composite<T>::Constants composite;
  };
  Constants constants() const {
    Constants c{};
    switch (kind) {
      case LawKind::gftsmc: if constexpr (compiled(LawKind::gftsmc)) c.gftsmc = gftsmc.constants(); break;
      case LawKind::ntsmc: if constexpr (compiled(LawKind::ntsmc)) c.ntsmc = ntsmc.constants(); break;
      case LawKind::smc: if constexpr (compiled(LawKind::smc)) c.smc = smc.constants(); break;
      case LawKind::composite: if constexpr (compiled(LawKind::composite)) c.composite = composite.constants(); break;
      case LawKind::pid:
      case LawKind::stsmc:
      case LawKind::mellinger:
      case LawKind::se3:
      case LawKind::indi:
      case LawKind::l1: break;
    }
    return c;
  }

  /// v and s for this loop; `state` is what the law carries between updates (LawState).
  void evaluate(const Vec3<T>& e, const Vec3<T>& de, T dt, LawState<T>& state, Vec3<T>& v, Vec3<T>& s) const {
    evaluate(e, de, dt, constants(), state, v, s);
  }
  /// The same with the constants made beforehand (Controller does this once).
  void evaluate(const Vec3<T>& e, const Vec3<T>& de, T dt, const Constants& c, LawState<T>& state, Vec3<T>& v, Vec3<T>& s) const {
#if defined(QUADSMC_CHANNEL_PACKS)
    if constexpr (std::is_same_v<T, double>) {
      if (kind == LawKind::gftsmc || kind == LawKind::ntsmc || (kind == LawKind::composite && composite.has_powers()))
        return evaluate_channels(e, de, dt, c, state, v, s);
    }
#endif
    v.setZero(), s.setZero();  // a kind not compiled in (validation refuses it) commands nothing
    switch (kind) {
      case LawKind::gftsmc: if constexpr (compiled(LawKind::gftsmc)) gftsmc.evaluate(e, de, c.gftsmc, v, s); break;
      case LawKind::ntsmc: if constexpr (compiled(LawKind::ntsmc)) ntsmc.evaluate(e, de, c.ntsmc, v, s); break;
      case LawKind::smc: if constexpr (compiled(LawKind::smc)) smc.evaluate(e, de, c.smc, v, s); break;
      case LawKind::pid:
        if constexpr (compiled(LawKind::pid)) {
          pid.evaluate(e, de, dt, state.integral, v);
          s = state.integral;
        }
        break;
      case LawKind::stsmc: if constexpr (compiled(LawKind::stsmc)) stsmc.evaluate(e, de, dt, state.twist, v, s); break;
      case LawKind::composite: if constexpr (compiled(LawKind::composite)) composite.evaluate(e, de, dt, c.composite, state, v, s); break;
      case LawKind::mellinger:
      case LawKind::se3:
      case LawKind::indi:
      case LawKind::l1: break;  // not channel laws: the Controller's geometric loops run them
    }
  }
#if defined(QUADSMC_CHANNEL_PACKS)
 private:
  /// The laws with powers on one vehicle with its three channels as the lanes of one AVX2 pack
  /// (lane i = axis i, lane 3 repeats z): the same axis() formula, one vector exp/log for three
  /// scalar ones (docs/design.md#channel-packs).
  void evaluate_channels(const Vec3<T>& e, const Vec3<T>& de, T dt, const Constants& c, LawState<T>& state, Vec3<T>& v,
                         Vec3<T>& s) const {
    using P = simd::Pack<4>;
    const auto lanes_of = [](const Vec3<double>& x) { return P::from(P::V{x[0], x[1], x[2], x[2]}); };
    const auto to_channels = [&](Vec3<P>& d, const Vec3<double>& x) { d[0] = lanes_of(x); };
    P V, S;
    if (kind == LawKind::gftsmc) {
      GFTSMC<P> g;
      typename GFTSMC<P>::Constants k;
      for_each_gain(g, gftsmc, to_channels);
      for_each_constant<P, double>(k, c.gftsmc, to_channels);
      g.axis(0, lanes_of(e), lanes_of(de), k, V, S);
    } else if (kind == LawKind::ntsmc) {
      NTSMC<P> g;
      typename NTSMC<P>::Constants k;
      for_each_gain(g, ntsmc, to_channels);
      for_each_constant<P, double>(k, c.ntsmc, to_channels);
      g.axis(0, lanes_of(e), lanes_of(de), k, V, S);
    } else {
      Composite<P> g;
      typename Composite<P>::Constants k;
      for_each_gain(g, composite, to_channels);
      for_each_constant<P, double>(k, c.composite, to_channels);
      P Z = lanes_of(state.integral), W = lanes_of(state.twist);
      g.axis(0, lanes_of(e), lanes_of(de), P(dt), k, Z, W, V, S);
      for (int i = 0; i < 3; ++i) state.integral[i] = Z[i], state.twist[i] = W[i];
    }
    for (int i = 0; i < 3; ++i) v[i] = V[i], s[i] = S[i];
  }
#endif
};

/// The chosen law's ranges; messages name the loop and the law as the FMU variables and the C API's
/// fields do: "position.smc.k[0] must be ...".
template <class T> Check validate(const ChannelLaw<T>& law, const char* loop) {
  const detail::Name prefix(loop, to_string(law.kind));
  if (!compiled(law.kind)) {
    Check c;
    char text[160];
    std::snprintf(text, sizeof(text), "%s law %s is not compiled into this build (QUADSMC_LAWS = 0x%X)", loop, to_string(law.kind),
                  static_cast<unsigned>(QUADSMC_LAWS));
    c.fail_text(text);
    return c;
  }
  switch (law.kind) {  // only the compiled-in kinds get here (above)
    case LawKind::gftsmc: if constexpr (compiled(LawKind::gftsmc)) return validate(law.gftsmc, prefix); break;
    case LawKind::ntsmc: if constexpr (compiled(LawKind::ntsmc)) return validate(law.ntsmc, prefix); break;
    case LawKind::smc: if constexpr (compiled(LawKind::smc)) return validate(law.smc, prefix); break;
    case LawKind::pid: if constexpr (compiled(LawKind::pid)) return validate(law.pid, prefix); break;
    case LawKind::stsmc: if constexpr (compiled(LawKind::stsmc)) return validate(law.stsmc, prefix); break;
    case LawKind::composite: if constexpr (compiled(LawKind::composite)) return validate(law.composite, prefix); break;
    case LawKind::mellinger: if constexpr (compiled(LawKind::mellinger)) return validate(law.mellinger, prefix); break;
    case LawKind::se3: if constexpr (compiled(LawKind::se3)) return validate(law.se3, prefix); break;
    case LawKind::indi: if constexpr (compiled(LawKind::indi)) return validate(law.indi, prefix); break;
    case LawKind::l1: if constexpr (compiled(LawKind::l1)) return validate(law.l1, prefix); break;
  }
  Check c;
  c.fail_text("unknown law kind");
  return c;
}

}  // namespace quadsmc
