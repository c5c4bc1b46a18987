// The channel laws of docs/theory.md §7. Each works per axis on the error e and its rate ė of three
// channels and returns the correction v (added to the reference acceleration) and the sliding
// variable s. Every gain is a per-axis triple; a scalar gain is a triple of equal entries. The
// sliding-mode laws are made of the surfaces and reaching laws of sliding.hpp: four named
// compositions (GFTSMC, NTSMC, SMC, STSMC) and the Composite law, which takes any surface with
// any reaching law it is compatible with.
#pragma once

#include <type_traits>

#include "lanes.hpp"
#include "sliding.hpp"
#include "types.hpp"

// With glibc's vector math and AVX2 in this translation unit, one vehicle's terminal laws take
// their three channels as one pack (ChannelLaw::evaluate_channels).
#if defined(QUADSMC_LIBMVEC) && defined(__x86_64__) && defined(__AVX2__) && defined(__FMA__)
#define QUADSMC_CHANNEL_PACKS 1
#include "simd_pack.hpp"
#endif

namespace quadsmc {

enum class LawKind { gftsmc, ntsmc, smc, pid, stsmc, composite };

inline const char* to_string(LawKind k) {
  switch (k) {
    case LawKind::gftsmc: return "gftsmc";
    case LawKind::ntsmc: return "ntsmc";
    case LawKind::smc: return "smc";
    case LawKind::pid: return "pid";
    case LawKind::stsmc: return "stsmc";
    case LawKind::composite: return "composite";
  }
  return "?";
}

/// What a law carries from one update to the next, per axis: the integral of the error (PID,
/// the integral surface) and the super-twisting term w. Zero at the start and after a reset.
template <class T> struct LawState {
  Vec3<T> integral = Vec3<T>::Zero();
  Vec3<T> twist = Vec3<T>::Zero();
  void reset() { integral.setZero(), twist.setZero(); }
};

/// Global fast terminal SMC, docs/theory.md §7.1 (paper eqs. 11–16, 26–29):
///   s = ė + α sig^γ1(e) + β ψ_ε(e),  v = −α γ1 |e|^(γ1−1) ė − β ψ_ε'(e) ė − k1 sig^ρ1(s) − k2 sig^ρ2(s) − η sat(s/Φ)
/// with ψ_ε the C¹ quadratic continuation of sig^γ2 inside |e| ≤ ε (singularity avoidance), and
/// the reaching law's alternative form chosen by `reaching`.
template <class T> struct GFTSMC {
  Vec3<T> alpha = Vec3<T>::Constant(T(2)), beta = Vec3<T>::Constant(T(1));
  Vec3<T> gamma1 = Vec3<T>::Constant(T(1.4)), gamma2 = Vec3<T>::Constant(T(0.6));
  Vec3<T> k1 = Vec3<T>::Constant(T(2)), k2 = Vec3<T>::Constant(T(2));
  Vec3<T> rho1 = Vec3<T>::Constant(T(1.4)), rho2 = Vec3<T>::Constant(T(0.6));
  Vec3<T> eta = Vec3<T>::Constant(T(1)), phi = Vec3<T>::Constant(T(0.1)), eps = Vec3<T>::Constant(T(0.01));
  Reaching reaching = Reaching::paper;

  /// What the law divides by or takes a power of that depends on its gains only, per axis: made
  /// once per gain set (a Controller does it at construction) instead of at every update
  /// (docs/theory.md §12.5). The standalone evaluate() below makes it per call.
  struct Constants {
    Vec3<T> inv_phi;  // 1/Φ
    Vec3<T> l1, l2;   // ψ_ε inside |e| <= ε: l1 = (2−γ2) ε^(γ2−1), l2 = (γ2−1) ε^(γ2−2)
  };
  Constants constants() const {
    Constants c;
    for (int i = 0; i < 3; ++i) {
      c.inv_phi[i] = T(1) / phi[i];
      surface::fast_terminal_constants(gamma2[i], eps[i], c.l1[i], c.l2[i]);
    }
    return c;
  }

  void evaluate(const Vec3<T>& e, const Vec3<T>& de, Vec3<T>& v, Vec3<T>& s) const { evaluate(e, de, constants(), v, s); }
  void evaluate(const Vec3<T>& e, const Vec3<T>& de, const Constants& k, Vec3<T>& v, Vec3<T>& s) const {
    for (int i = 0; i < 3; ++i) axis(i, e[i], de[i], k, v[i], s[i]);
  }

  /// One channel: the gains of axis i on error e and rate de. The global fast terminal surface
  /// with the double-power reaching law (sliding.hpp).
  void axis(int i, T e, T de, const Constants& k, T& v, T& s) const {
    T v_eq;
    surface::fast_terminal(alpha[i], beta[i], gamma1[i], gamma2[i], eps[i], k.l1[i], k.l2[i], e, de, s, v_eq);
    v = reaching::double_power(k1[i], k2[i], rho1[i], rho2[i], eta[i], k.inv_phi[i], reaching, s, v_eq);
  }
};

/// Every per-axis gain of GFTSMC, paired between two instances (e.g. a pack and a scalar one):
/// the one list of its fields, for code that copies or rearranges gains.
template <class A, class B, class F> void for_each_gain(GFTSMC<A>& a, const GFTSMC<B>& b, F&& f) {
  f(a.alpha, b.alpha), f(a.beta, b.beta), f(a.gamma1, b.gamma1), f(a.gamma2, b.gamma2), f(a.k1, b.k1), f(a.k2, b.k2);
  f(a.rho1, b.rho1), f(a.rho2, b.rho2), f(a.eta, b.eta), f(a.phi, b.phi), f(a.eps, b.eps);
  a.reaching = b.reaching;
}
template <class A, class B, class F> void for_each_constant(typename GFTSMC<A>::Constants& a, const typename GFTSMC<B>::Constants& b, F&& f) {
  f(a.inv_phi, b.inv_phi), f(a.l1, b.l1), f(a.l2, b.l2);
}

template <class T> Check validate(const GFTSMC<T>& g, const char* prefix = "gftsmc") {
  using detail::Name;
  Check c;
  detail::require_gain(c, Name(prefix, "alpha"), g.alpha);
  detail::require_gain(c, Name(prefix, "beta"), g.beta);
  detail::require_high_exponent(c, Name(prefix, "gamma1"), g.gamma1);
  detail::require_exponent(c, Name(prefix, "gamma2"), g.gamma2, T(0), T(1), "in (0, 1)");
  detail::require_gain(c, Name(prefix, "k1"), g.k1);
  detail::require_gain(c, Name(prefix, "k2"), g.k2);
  detail::require_high_exponent(c, Name(prefix, "rho1"), g.rho1);
  detail::require_exponent(c, Name(prefix, "rho2"), g.rho2, T(0), T(1), "in (0, 1)");
  detail::require_gain0(c, Name(prefix, "eta"), g.eta);
  detail::require_width(c, Name(prefix, "phi"), g.phi);
  detail::require_width(c, Name(prefix, "eps"), g.eps);
  if (g.reaching != Reaching::paper && g.reaching != Reaching::saturated) c.fail_text("gftsmc.reaching must be 'paper' or 'saturated'");
  return c;
}

/// Nonsingular terminal SMC, docs/theory.md §7.2:
///   s = e + (1/β) sig^(p/q)(ė),  v = −β (q/p) sig^(2−p/q)(ė) − k s − η sat(s/Φ),  p, q odd, 1 < p/q < 2.
template <class T> struct NTSMC {
  Vec3<T> beta = Vec3<T>::Constant(T(1));
  Vec3<T> p = Vec3<T>::Constant(T(5)), q = Vec3<T>::Constant(T(3));
  Vec3<T> k = Vec3<T>::Constant(T(5)), eta = Vec3<T>::Constant(T(1)), phi = Vec3<T>::Constant(T(0.1));

  /// The law's quotients of gains, per axis (see GFTSMC::Constants).
  struct Constants {
    Vec3<T> r, inv_beta, rate_gain, inv_phi;  // p/q, 1/β, −β q/p, 1/Φ
  };
  Constants constants() const {
    Constants c;
    for (int i = 0; i < 3; ++i) {
      c.r[i] = p[i] / q[i];
      c.inv_beta[i] = T(1) / beta[i];
      c.rate_gain[i] = -beta[i] * (q[i] / p[i]);
      c.inv_phi[i] = T(1) / phi[i];
    }
    return c;
  }

  void evaluate(const Vec3<T>& e, const Vec3<T>& de, Vec3<T>& v, Vec3<T>& s) const { evaluate(e, de, constants(), v, s); }
  void evaluate(const Vec3<T>& e, const Vec3<T>& de, const Constants& c, Vec3<T>& v, Vec3<T>& s) const {
    for (int i = 0; i < 3; ++i) axis(i, e[i], de[i], c, v[i], s[i]);
  }

  /// One channel: the gains of axis i on error e and rate de. The nonsingular terminal surface
  /// with the exponential reaching law (sliding.hpp).
  void axis(int i, T e, T de, const Constants& c, T& v, T& s) const {
    T v_eq;
    surface::nonsingular_terminal(c.r[i], c.inv_beta[i], c.rate_gain[i], e, de, s, v_eq);
    v = reaching::exponential(k[i], eta[i], c.inv_phi[i], s, v_eq);
  }
};

template <class A, class B, class F> void for_each_gain(NTSMC<A>& a, const NTSMC<B>& b, F&& f) {
  f(a.beta, b.beta), f(a.p, b.p), f(a.q, b.q), f(a.k, b.k), f(a.eta, b.eta), f(a.phi, b.phi);
}
template <class A, class B, class F> void for_each_constant(typename NTSMC<A>::Constants& a, const typename NTSMC<B>::Constants& b, F&& f) {
  f(a.r, b.r), f(a.inv_beta, b.inv_beta), f(a.rate_gain, b.rate_gain), f(a.inv_phi, b.inv_phi);
}

template <class T> Check validate(const NTSMC<T>& g, const char* prefix = "ntsmc") {
  using detail::Name;
  Check c;
  detail::require_width(c, Name(prefix, "beta"), g.beta);
  detail::require_terminal_exponents(c, prefix, g.p, g.q);
  detail::require_gain(c, Name(prefix, "k"), g.k);
  detail::require_gain0(c, Name(prefix, "eta"), g.eta);
  detail::require_width(c, Name(prefix, "phi"), g.phi);
  return c;
}

/// Conventional SMC, docs/theory.md §7.3: s = ė + c e,  v = −c ė − k s − η sat(s/Φ).
template <class T> struct SMC {
  Vec3<T> c = Vec3<T>::Constant(T(2)), k = Vec3<T>::Constant(T(5));
  Vec3<T> eta = Vec3<T>::Constant(T(1)), phi = Vec3<T>::Constant(T(0.1));

  struct Constants {
    Vec3<T> inv_phi;  // 1/Φ (see GFTSMC::Constants)
  };
  Constants constants() const {
    Constants r;
    for (int i = 0; i < 3; ++i) r.inv_phi[i] = T(1) / phi[i];
    return r;
  }

  void evaluate(const Vec3<T>& e, const Vec3<T>& de, Vec3<T>& v, Vec3<T>& s) const { evaluate(e, de, constants(), v, s); }
  void evaluate(const Vec3<T>& e, const Vec3<T>& de, const Constants& k_, Vec3<T>& v, Vec3<T>& s) const {
    for (int i = 0; i < 3; ++i) {
      // the linear surface with the exponential reaching law (sliding.hpp)
      T v_eq;
      surface::linear(c[i], e[i], de[i], s[i], v_eq);
      v[i] = reaching::exponential(k[i], eta[i], k_.inv_phi[i], s[i], v_eq);
    }
  }
};

template <class A, class B, class F> void for_each_gain(SMC<A>& a, const SMC<B>& b, F&& f) {
  f(a.c, b.c), f(a.k, b.k), f(a.eta, b.eta), f(a.phi, b.phi);
}

template <class T> Check validate(const SMC<T>& g, const char* prefix = "smc") {
  using detail::Name;
  Check ch;
  detail::require_gain(ch, Name(prefix, "c"), g.c);
  detail::require_gain0(ch, Name(prefix, "k"), g.k);
  detail::require_gain0(ch, Name(prefix, "eta"), g.eta);
  detail::require_width(ch, Name(prefix, "phi"), g.phi);
  return ch;
}

/// PID, docs/theory.md §7.4: I ← clamp(I + e dt, ±I_max), v = −Kp e − Ki I − Kd ė (derivative on the
/// measured rate). The integrator state lives with the caller; `s` reports the integral.
template <class T> struct PID {
  Vec3<T> kp = Vec3<T>::Constant(T(4)), ki = Vec3<T>::Constant(T(0.5)), kd = Vec3<T>::Constant(T(3));
  Vec3<T> i_max = Vec3<T>::Constant(T(1));

  void evaluate(const Vec3<T>& e, const Vec3<T>& de, T dt, Vec3<T>& integral, Vec3<T>& v) const {
    for (int i = 0; i < 3; ++i) {
      integral[i] = lanes::clamp<T>(integral[i] + e[i] * dt, -i_max[i], i_max[i]);
      v[i] = -kp[i] * e[i] - ki[i] * integral[i] - kd[i] * de[i];
    }
  }
};

template <class A, class B, class F> void for_each_gain(PID<A>& a, const PID<B>& b, F&& f) {
  f(a.kp, b.kp), f(a.ki, b.ki), f(a.kd, b.kd), f(a.i_max, b.i_max);
}

template <class T> Check validate(const PID<T>& g, const char* prefix = "pid") {
  using detail::Name;
  Check c;
  detail::require_gain0(c, Name(prefix, "kp"), g.kp);
  detail::require_gain0(c, Name(prefix, "ki"), g.ki);
  detail::require_gain0(c, Name(prefix, "kd"), g.kd);
  detail::require_gain0(c, Name(prefix, "i_max"), g.i_max);
  return c;
}

/// Super-twisting SMC, docs/theory.md §7.6: the linear surface s = ė + c e with the super-twisting
/// reaching law, v = −c ė − k1 sig^½(s) + w, ẇ = −k2 sign(s). The command is continuous.
template <class T> struct STSMC {
  Vec3<T> c = Vec3<T>::Constant(T(2)), k1 = Vec3<T>::Constant(T(3)), k2 = Vec3<T>::Constant(T(2));

  /// One channel; `w` is the axis' super-twisting state, advanced by dt.
  void axis(int i, T e, T de, T dt, T& w, T& v, T& s) const {
    T v_eq;
    surface::linear(c[i], e, de, s, v_eq);
    v = reaching::super_twisting(k1[i], k2[i], s, v_eq, dt, w);
  }
  void evaluate(const Vec3<T>& e, const Vec3<T>& de, T dt, Vec3<T>& twist, Vec3<T>& v, Vec3<T>& s) const {
    for (int i = 0; i < 3; ++i) axis(i, e[i], de[i], dt, twist[i], v[i], s[i]);
  }
};

template <class A, class B, class F> void for_each_gain(STSMC<A>& a, const STSMC<B>& b, F&& f) {
  f(a.c, b.c), f(a.k1, b.k1), f(a.k2, b.k2);
}

template <class T> Check validate(const STSMC<T>& g, const char* prefix = "stsmc") {
  using detail::Name;
  Check ch;
  detail::require_gain(ch, Name(prefix, "c"), g.c);
  detail::require_gain(ch, Name(prefix, "k1"), g.k1);
  detail::require_gain(ch, Name(prefix, "k2"), g.k2);
  return ch;
}

// --- The pieces as values, for the composite law ------------------------------------------------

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

/// s = ė + c e (sliding.hpp, surface::linear).
template <class T> struct LinearSurface {
  Vec3<T> c = Vec3<T>::Constant(T(2));
};
/// s = ė + c e + c_i ∫e, the integral clamped to ±i_max (surface::integral).
template <class T> struct IntegralSurface {
  Vec3<T> c = Vec3<T>::Constant(T(2)), ci = Vec3<T>::Constant(T(1)), i_max = Vec3<T>::Constant(T(1));
};
/// s = e + (1/β) sig^(p/q)(ė), p and q odd, 1 < p/q < 2 (surface::nonsingular_terminal).
template <class T> struct TerminalSurface {
  Vec3<T> beta = Vec3<T>::Constant(T(1)), p = Vec3<T>::Constant(T(5)), q = Vec3<T>::Constant(T(3));
};
/// s = ė + α sig^γ1(e) + β ψ_ε(e) (surface::fast_terminal).
template <class T> struct FastTerminalSurface {
  Vec3<T> alpha = Vec3<T>::Constant(T(2)), beta = Vec3<T>::Constant(T(1));
  Vec3<T> gamma1 = Vec3<T>::Constant(T(1.4)), gamma2 = Vec3<T>::Constant(T(0.6)), eps = Vec3<T>::Constant(T(0.01));
};
/// v = v_eq − k s − η sat(s/Φ) (reaching::exponential).
template <class T> struct ExponentialReaching {
  Vec3<T> k = Vec3<T>::Constant(T(5)), eta = Vec3<T>::Constant(T(1)), phi = Vec3<T>::Constant(T(0.1));
};
/// v = v_eq − k1 sig^ρ1(s) − k2 sig^ρ2(s) − η sat(s/Φ) (reaching::double_power).
template <class T> struct PowerReaching {
  Vec3<T> k1 = Vec3<T>::Constant(T(2)), k2 = Vec3<T>::Constant(T(2));
  Vec3<T> rho1 = Vec3<T>::Constant(T(1.4)), rho2 = Vec3<T>::Constant(T(0.6));
  Vec3<T> eta = Vec3<T>::Constant(T(1)), phi = Vec3<T>::Constant(T(0.1));
  Reaching form = Reaching::paper;
};
/// v = v_eq − k1 sig^½(s) + w, ẇ = −k2 sign(s) (reaching::super_twisting).
template <class T> struct SuperTwisting {
  Vec3<T> k1 = Vec3<T>::Constant(T(3)), k2 = Vec3<T>::Constant(T(2));
};

/// A sliding surface with a reaching law (docs/theory.md §7.6). The named laws are compositions:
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
  f(a.linear.c, b.linear.c);
  f(a.integral.c, b.integral.c), f(a.integral.ci, b.integral.ci), f(a.integral.i_max, b.integral.i_max);
  f(a.terminal.beta, b.terminal.beta), f(a.terminal.p, b.terminal.p), f(a.terminal.q, b.terminal.q);
  f(a.fast_terminal.alpha, b.fast_terminal.alpha), f(a.fast_terminal.beta, b.fast_terminal.beta);
  f(a.fast_terminal.gamma1, b.fast_terminal.gamma1), f(a.fast_terminal.gamma2, b.fast_terminal.gamma2);
  f(a.fast_terminal.eps, b.fast_terminal.eps);
  f(a.exponential.k, b.exponential.k), f(a.exponential.eta, b.exponential.eta), f(a.exponential.phi, b.exponential.phi);
  f(a.power.k1, b.power.k1), f(a.power.k2, b.power.k2), f(a.power.rho1, b.power.rho1), f(a.power.rho2, b.power.rho2);
  f(a.power.eta, b.power.eta), f(a.power.phi, b.power.phi);
  a.power.form = b.power.form;
  f(a.twisting.k1, b.twisting.k1), f(a.twisting.k2, b.twisting.k2);
}
template <class A, class B, class F> void for_each_constant(typename Composite<A>::Constants& a, const typename Composite<B>::Constants& b, F&& f) {
  f(a.r, b.r), f(a.inv_beta, b.inv_beta), f(a.rate_gain, b.rate_gain), f(a.l1, b.l1), f(a.l2, b.l2), f(a.inv_phi, b.inv_phi);
}

// Each piece's ranges (the named laws' ranges for the same parameters); `prefix` names the piece.
template <class T> Check validate(const LinearSurface<T>& g, const char* prefix) {
  Check c;
  detail::require_gain(c, detail::Name(prefix, "c"), g.c);
  return c;
}
template <class T> Check validate(const IntegralSurface<T>& g, const char* prefix) {
  using detail::Name;
  Check c;
  detail::require_gain(c, Name(prefix, "c"), g.c);
  detail::require_gain0(c, Name(prefix, "ci"), g.ci);
  detail::require_gain0(c, Name(prefix, "i_max"), g.i_max);
  return c;
}
template <class T> Check validate(const TerminalSurface<T>& g, const char* prefix) {
  Check c;
  detail::require_width(c, detail::Name(prefix, "beta"), g.beta);
  detail::require_terminal_exponents(c, prefix, g.p, g.q);
  return c;
}
template <class T> Check validate(const FastTerminalSurface<T>& f, const char* prefix) {
  using detail::Name;
  Check c;
  detail::require_gain(c, Name(prefix, "alpha"), f.alpha);
  detail::require_gain(c, Name(prefix, "beta"), f.beta);
  detail::require_high_exponent(c, Name(prefix, "gamma1"), f.gamma1);
  detail::require_exponent(c, Name(prefix, "gamma2"), f.gamma2, T(0), T(1), "in (0, 1)");
  detail::require_width(c, Name(prefix, "eps"), f.eps);
  return c;
}
template <class T> Check validate(const ExponentialReaching<T>& r, const char* prefix) {
  using detail::Name;
  Check c;
  detail::require_gain0(c, Name(prefix, "k"), r.k);
  detail::require_gain0(c, Name(prefix, "eta"), r.eta);
  detail::require_width(c, Name(prefix, "phi"), r.phi);
  return c;
}
template <class T> Check validate(const PowerReaching<T>& r, const char* prefix) {
  using detail::Name;
  Check c;
  detail::require_gain(c, Name(prefix, "k1"), r.k1);
  detail::require_gain(c, Name(prefix, "k2"), r.k2);
  detail::require_high_exponent(c, Name(prefix, "rho1"), r.rho1);
  detail::require_exponent(c, Name(prefix, "rho2"), r.rho2, T(0), T(1), "in (0, 1)");
  detail::require_gain0(c, Name(prefix, "eta"), r.eta);
  detail::require_width(c, Name(prefix, "phi"), r.phi);
  if (r.form != Reaching::paper && r.form != Reaching::saturated) c.fail_text("the double-power form must be 'paper' or 'saturated'");
  return c;
}
template <class T> Check validate(const SuperTwisting<T>& r, const char* prefix) {
  using detail::Name;
  Check c;
  detail::require_gain(c, Name(prefix, "k1"), r.k1);
  detail::require_gain(c, Name(prefix, "k2"), r.k2);
  return c;
}

/// The selected pieces' ranges, and the compositions without a stability argument refused:
/// super-twisting needs ṡ = v − v_eq + d, which the nonsingular terminal surface does not give
/// (docs/theory.md §7.6). Messages name the piece: "position.surface.c[0] must be ...".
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
      case LawKind::gftsmc: c.gftsmc = gftsmc.constants(); break;
      case LawKind::ntsmc: c.ntsmc = ntsmc.constants(); break;
      case LawKind::smc: c.smc = smc.constants(); break;
      case LawKind::composite: c.composite = composite.constants(); break;
      case LawKind::pid:
      case LawKind::stsmc: break;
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
    switch (kind) {
      case LawKind::gftsmc: gftsmc.evaluate(e, de, c.gftsmc, v, s); break;
      case LawKind::ntsmc: ntsmc.evaluate(e, de, c.ntsmc, v, s); break;
      case LawKind::smc: smc.evaluate(e, de, c.smc, v, s); break;
      case LawKind::pid:
        pid.evaluate(e, de, dt, state.integral, v);
        s = state.integral;
        break;
      case LawKind::stsmc: stsmc.evaluate(e, de, dt, state.twist, v, s); break;
      case LawKind::composite: composite.evaluate(e, de, dt, c.composite, state, v, s); break;
    }
  }
#if defined(QUADSMC_CHANNEL_PACKS)
 private:
  /// The laws with powers on one vehicle with its three channels as the lanes of one AVX2 pack
  /// (lane i = axis i, lane 3 repeats z): the same axis() formula, one vector exp/log for three
  /// scalar ones (docs/theory.md §12.4).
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
  switch (law.kind) {
    case LawKind::gftsmc: return validate(law.gftsmc, prefix);
    case LawKind::ntsmc: return validate(law.ntsmc, prefix);
    case LawKind::smc: return validate(law.smc, prefix);
    case LawKind::pid: return validate(law.pid, prefix);
    case LawKind::stsmc: return validate(law.stsmc, prefix);
    case LawKind::composite: return validate(law.composite, prefix);
  }
  Check c;
  c.fail_text("unknown law kind");
  return c;
}

}  // namespace quadsmc
