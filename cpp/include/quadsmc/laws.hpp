// The four channel laws of docs/theory.md §7. Each works per axis on the error e and its rate ė of three
// channels and returns the correction v (added to the reference acceleration) and the sliding
// variable s. Every gain is a per-axis triple; a scalar gain is a triple of equal entries.
#pragma once

#include <type_traits>

#include "lanes.hpp"
#include "types.hpp"

// With glibc's vector math and AVX2 in this translation unit, one vehicle's terminal laws take
// their three channels as one pack (ChannelLaw::evaluate_channels).
#if defined(QUADSMC_LIBMVEC) && defined(__x86_64__) && defined(__AVX2__) && defined(__FMA__)
#define QUADSMC_CHANNEL_PACKS 1
#include "simd_pack.hpp"
#endif

namespace quadsmc {

namespace detail {
/// sat(x) = clamp(x, −1, 1)
template <class T> T sat(T x) { return lanes::clamp(x, T(-1), T(1)); }
template <class T> T clamp_unit(T x) { return sat(x); }

template <class T> void require_exponent(Check& c, const char* name, const Vec3<T>& v, T lo, T hi, const char* allowed) {
  char full[128];
  for (int i = 0; i < 3; ++i) {
    std::snprintf(full, sizeof(full), "%s[%d]", name, i);
    require_open(c, full, v[i], lo, hi, allowed);
  }
}

// Ranges in which finite errors and rates with |e|, |ė| <= 1e6 give finite outputs for every law
// (docs/theory.md §7.5): gains at most 1e6, high exponents at most 3, Φ, ε and NTSMC's β at least
// 1e-6. The worst case is GFTSMC's k1 |s|^ρ1 with |s| <= ~1e24, i.e. about 1e78.
constexpr double gain_max = 1e6;
constexpr double exponent_max = 3.0;
constexpr double width_min = 1e-6;

/// Each axis in (lo, hi], or [lo, hi] when `closed_below`; `allowed` is the human-readable range.
template <class T> void require_range(Check& c, const char* name, const Vec3<T>& v, double lo, double hi, bool closed_below,
                                      const char* allowed) {
  char full[128];
  for (int i = 0; i < 3; ++i) {
    std::snprintf(full, sizeof(full), "%s[%d]", name, i);
    const double x = static_cast<double>(v[i]);
    const bool above = closed_below ? x >= lo : x > lo;
    if (!std::isfinite(x) || !above || !(x <= hi)) c.fail(full, allowed, x);
  }
}
template <class T> void require_gain(Check& c, const char* name, const Vec3<T>& v) {
  require_range(c, name, v, 0.0, gain_max, false, "in (0, 1e6]");
}
template <class T> void require_gain0(Check& c, const char* name, const Vec3<T>& v) {
  require_range(c, name, v, 0.0, gain_max, true, "in [0, 1e6]");
}
template <class T> void require_width(Check& c, const char* name, const Vec3<T>& v) {
  require_range(c, name, v, width_min, gain_max, true, "in [1e-6, 1e6]");
}
template <class T> void require_high_exponent(Check& c, const char* name, const Vec3<T>& v) {
  require_range(c, name, v, 1.0, exponent_max, false, "in (1, 3]");
}
template <class T> T sign(T x) { return lanes::select<T>(x > T(0), T(1), lanes::select<T>(x < T(0), T(-1), T(0))); }
}  // namespace detail

enum class LawKind { gftsmc, ntsmc, smc, pid };

/// Which terms of GFTSMC's reaching law are smoothed by the boundary layer (docs/theory.md §7.1).
///   paper:     −k1 sig^ρ1(s) − k2 sig^ρ2(s) − η sat(s/Φ)   (only the switching term; the default)
///   saturated: −(k1 |s|^ρ1 + k2 |s|^ρ2 + η) sat(s/Φ)      (every term; kept for the ablation)
enum class Reaching { paper, saturated };

inline const char* to_string(Reaching r) { return r == Reaching::paper ? "paper" : "saturated"; }

inline const char* to_string(LawKind k) {
  switch (k) {
    case LawKind::gftsmc: return "gftsmc";
    case LawKind::ntsmc: return "ntsmc";
    case LawKind::smc: return "smc";
    case LawKind::pid: return "pid";
  }
  return "?";
}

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
      const T eps_pow = lanes::pow(eps[i], gamma2[i] - T(1));
      c.inv_phi[i] = T(1) / phi[i];
      c.l1[i] = (T(2) - gamma2[i]) * eps_pow;
      c.l2[i] = (gamma2[i] - T(1)) * eps_pow / eps[i];
    }
    return c;
  }

  /// ψ_ε(e) and ψ_ε'(e) for axis i (docs/theory.md §7.1); `log_ae` = log|e|.
  void psi_eps(int i, T e, T log_ae, const Constants& k, T& value, T& slope) const {
    const T g2 = gamma2[i], ae = lanes::abs(e);
    const auto outside = ae > eps[i];
    T v_out = T(0), s_out = T(0), v_in = T(0), s_in = T(0);
    if (lanes::any(outside)) {
      const T m = lanes::exp((g2 - T(1)) * log_ae);  // |e|^(γ2−1); |e|^γ2 = m |e|
      v_out = lanes::select<T>(e > T(0), m * ae, -m * ae);
      s_out = g2 * m;
    }
    if (!lanes::all(outside)) {
      v_in = k.l1[i] * e + k.l2[i] * e * ae;
      s_in = k.l1[i] + T(2) * k.l2[i] * ae;
    }
    value = lanes::select<T>(outside, v_out, v_in);
    slope = lanes::select<T>(outside, s_out, s_in);
  }

  void evaluate(const Vec3<T>& e, const Vec3<T>& de, Vec3<T>& v, Vec3<T>& s) const { evaluate(e, de, constants(), v, s); }

  // Powers are taken as exp(γ log x): one log per base and one exp per power, instead of a
  // pow each (pow dominated the closed-loop step). Agreement with the plain formula to 1e-12
  // relative is tested (tests/test_laws.py). A zero base gives log = −inf, exp(−inf) = 0, and
  // the select keeps the exact 0 (docs/theory.md §12).
  void evaluate(const Vec3<T>& e, const Vec3<T>& de, const Constants& k, Vec3<T>& v, Vec3<T>& s) const {
    for (int i = 0; i < 3; ++i) axis(i, e[i], de[i], k, v[i], s[i]);
  }

  /// One channel: the gains of axis i on error e and rate de.
  void axis(int i, T e, T de, const Constants& k, T& v, T& s) const {
    const T ae = lanes::abs(e);
    const auto nonzero = ae > T(0);
    const T log_ae = lanes::select<T>(nonzero, lanes::log(ae), T(0));
    const T m1 = lanes::select<T>(nonzero, lanes::exp((gamma1[i] - T(1)) * log_ae), T(0));  // |e|^(γ1−1), γ1 > 1
    const T sig1 = lanes::select<T>(e >= T(0), m1 * ae, -m1 * ae);                           // sig^γ1(e)
    T pv, ps;
    psi_eps(i, e, log_ae, k, pv, ps);
    s = de + alpha[i] * sig1 + beta[i] * pv;
    const T as = lanes::abs(s);
    const T log_as = lanes::log(as);
    // k1 |s|^ρ1 + k2 |s|^ρ2
    const T powers = lanes::select<T>(as > T(0), k1[i] * lanes::exp(rho1[i] * log_as) + k2[i] * lanes::exp(rho2[i] * log_as), T(0));
    const T sat_s = detail::sat(s * k.inv_phi[i]);
    // paper: sig^ρ(s) is continuous for ρ > 0, so only η sign(s) is smoothed
    const T reach = reaching == Reaching::paper ? detail::sign(s) * powers + eta[i] * sat_s : (powers + eta[i]) * sat_s;
    v = -alpha[i] * gamma1[i] * m1 * de - beta[i] * ps * de - reach;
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

  /// One channel: the gains of axis i on error e and rate de.
  void axis(int i, T e, T de, const Constants& c, T& v, T& s) const {
    const T r = c.r[i], ade = lanes::abs(de);
    // sig^(p/q)(ė) and sig^(2−p/q)(ė) from one log|ė| (see GFTSMC::evaluate)
    const auto nonzero = ade > T(0), negative = de < T(0);
    const T l = lanes::log(ade);
    const T pow_r = lanes::select<T>(nonzero, lanes::exp(r * l), T(0));
    const T pow_2r = lanes::select<T>(nonzero, lanes::exp((T(2) - r) * l), T(0));
    const T sig_r = lanes::select<T>(negative, -pow_r, pow_r), sig_2r = lanes::select<T>(negative, -pow_2r, pow_2r);
    s = e + sig_r * c.inv_beta[i];
    v = c.rate_gain[i] * sig_2r - k[i] * s - eta[i] * detail::sat(s * c.inv_phi[i]);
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
  char name[128];
  for (int i = 0; i < 3 && c.ok; ++i) {
    const double p = static_cast<double>(g.p[i]), q = static_cast<double>(g.q[i]);
    const auto odd_integer = [](double x) { return std::isfinite(x) && x >= 1 && x <= 999 && x == std::floor(x) && std::fmod(x, 2.0) == 1.0; };
    std::snprintf(name, sizeof(name), "%s[%d]", static_cast<const char*>(Name(prefix, "p")), i);
    if (!odd_integer(p)) c.fail(name, "an odd integer in [1, 999]", p);
    std::snprintf(name, sizeof(name), "%s[%d]", static_cast<const char*>(Name(prefix, "q")), i);
    if (!odd_integer(q)) c.fail(name, "an odd integer in [1, 999]", q);
    std::snprintf(name, sizeof(name), "%s[%d]", static_cast<const char*>(Name(prefix, "p/q")), i);
    if (c.ok && !(p / q > 1.0 && p / q < 2.0)) c.fail(name, "in (1, 2)", p / q);
  }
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
      s[i] = de[i] + c[i] * e[i];
      v[i] = -c[i] * de[i] - k[i] * s[i] - eta[i] * detail::sat(s[i] * k_.inv_phi[i]);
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

/// One loop's law, chosen at run time without virtual calls or heap: a tagged set of the four.
template <class T> struct ChannelLaw {
  LawKind kind = LawKind::gftsmc;
  GFTSMC<T> gftsmc;
  NTSMC<T> ntsmc;
  SMC<T> smc;
  PID<T> pid;

  /// The chosen law's constants (GFTSMC::Constants); the others are left at their defaults.
  struct Constants {
    typename GFTSMC<T>::Constants gftsmc;
    typename NTSMC<T>::Constants ntsmc;
    typename SMC<T>::Constants smc;
  };
  Constants constants() const {
    Constants c{};
    switch (kind) {
      case LawKind::gftsmc: c.gftsmc = gftsmc.constants(); break;
      case LawKind::ntsmc: c.ntsmc = ntsmc.constants(); break;
      case LawKind::smc: c.smc = smc.constants(); break;
      case LawKind::pid: break;
    }
    return c;
  }

  /// v and s for this loop; `integral` is the PID state (untouched by the sliding-mode laws).
  void evaluate(const Vec3<T>& e, const Vec3<T>& de, T dt, Vec3<T>& integral, Vec3<T>& v, Vec3<T>& s) const {
    evaluate(e, de, dt, constants(), integral, v, s);
  }
  /// The same with the constants made beforehand (Controller does this once).
  void evaluate(const Vec3<T>& e, const Vec3<T>& de, T dt, const Constants& c, Vec3<T>& integral, Vec3<T>& v, Vec3<T>& s) const {
#if defined(QUADSMC_CHANNEL_PACKS)
    if constexpr (std::is_same_v<T, double>) {
      if (kind == LawKind::gftsmc || kind == LawKind::ntsmc) return evaluate_channels(e, de, c, v, s);
    }
#endif
    switch (kind) {
      case LawKind::gftsmc: gftsmc.evaluate(e, de, c.gftsmc, v, s); break;
      case LawKind::ntsmc: ntsmc.evaluate(e, de, c.ntsmc, v, s); break;
      case LawKind::smc: smc.evaluate(e, de, c.smc, v, s); break;
      case LawKind::pid:
        pid.evaluate(e, de, dt, integral, v);
        s = integral;
        break;
    }
  }
#if defined(QUADSMC_CHANNEL_PACKS)
 private:
  /// The terminal laws on one vehicle with its three channels as the lanes of one AVX2 pack
  /// (lane i = axis i, lane 3 repeats z): the same axis() formula, one vector exp/log for three
  /// scalar ones (docs/theory.md §12.4).
  void evaluate_channels(const Vec3<T>& e, const Vec3<T>& de, const Constants& c, Vec3<T>& v, Vec3<T>& s) const {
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
    } else {
      NTSMC<P> g;
      typename NTSMC<P>::Constants k;
      for_each_gain(g, ntsmc, to_channels);
      for_each_constant<P, double>(k, c.ntsmc, to_channels);
      g.axis(0, lanes_of(e), lanes_of(de), k, V, S);
    }
    for (int i = 0; i < 3; ++i) v[i] = V[i], s[i] = S[i];
  }
#endif
};

template <class T> Check validate(const ChannelLaw<T>& law, const char* prefix) {
  switch (law.kind) {
    case LawKind::gftsmc: return validate(law.gftsmc, prefix);
    case LawKind::ntsmc: return validate(law.ntsmc, prefix);
    case LawKind::smc: return validate(law.smc, prefix);
    case LawKind::pid: return validate(law.pid, prefix);
  }
  Check c;
  c.fail_text("unknown law kind");
  return c;
}

}  // namespace quadsmc
