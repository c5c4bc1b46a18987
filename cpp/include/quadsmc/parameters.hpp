// One description per law parameter (docs/theory.md#parameter-ranges): each piece of a sliding-mode law and
// each named law lists its per-axis parameters once — name, member, allowed range, unit and a
// one-line doc — in a static `params()`. Validation, the copies between scalar and pack laws, the
// Python classes and the FMU variables are written once over these lists, so a new law declares
// its parameters in one place.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>

#include "types.hpp"

namespace quadsmc {

/// The allowed range of a parameter (docs/theory.md#parameter-ranges): finite, per axis, and
///   gain (0, 1e6], gain0 [0, 1e6], width [1e-6, 1e6] (a boundary layer, ε, NTSMC's β),
///   high_exponent (1, 3], low_exponent (0, 1), odd_integer an odd integer in [1, 999],
///   limit (0, 1e6] or +inf (a clamp that may be absent).
enum class Range { gain, gain0, width, high_exponent, low_exponent, odd_integer, limit, share };

/// The unit of a parameter; `rate` and `acceleration` depend on the loop: 1/s in both, and m/s² for
/// the position loop, rad/s² for the attitude loop. `rate2`, `rate3`: 1/s², 1/s³ (the gains of a
/// geometric law on the error, its rate and its integral); `integral`: m s or rad s; `time`: s.
enum class Unit { none, one, rate, acceleration, rate2, rate3, integral, time };

inline const char* range_text(Range r) {
  switch (r) {
    case Range::gain: return "in (0, 1e6]";
    case Range::gain0: return "in [0, 1e6]";
    case Range::width: return "in [1e-6, 1e6]";
    case Range::high_exponent: return "in (1, 3]";
    case Range::low_exponent: return "in (0, 1)";
    case Range::odd_integer: return "an odd integer in [1, 999]";
    case Range::limit: return "in (0, 1e6] or inf";
    case Range::share: return "in [0, 1]";
  }
  return "?";
}

/// The unit's text in a loop (0 position, 1 attitude), as the FMU variables give it.
inline const char* unit_text(Unit u, int loop) {
  switch (u) {
    case Unit::none: return "";
    case Unit::one: return "1";
    case Unit::rate: return "1/s";
    case Unit::acceleration: return loop == 0 ? "m/s2" : "rad/s2";
    case Unit::rate2: return "1/s2";
    case Unit::rate3: return "1/s3";
    case Unit::integral: return loop == 0 ? "m.s" : "rad.s";
    case Unit::time: return "s";
  }
  return "";
}

/// One per-axis parameter of the law piece S.
template <class S, class T> struct Param {
  const char* name;
  Vec3<T> S::*member;
  Range range;
  Unit unit;
  const char* doc;
};

namespace detail {
// Ranges in which finite errors and rates with |e|, |ė| <= 1e6 give finite outputs for every law
// (docs/theory.md#parameter-ranges): gains at most 1e6, high exponents at most 3, Φ, ε and NTSMC's β at least
// 1e-6. The worst case is GFTSMC's k1 |s|^ρ1 with |s| <= ~1e24, i.e. about 1e78.
constexpr double gain_max = 1e6;
constexpr double exponent_max = 3.0;
constexpr double width_min = 1e-6;

inline bool in_range(double x, Range r) {
  if (r == Range::limit && std::isinf(x) && x > 0) return true;
  if (!std::isfinite(x)) return false;
  switch (r) {
    case Range::gain: return x > 0 && x <= gain_max;
    case Range::gain0: return x >= 0 && x <= gain_max;
    case Range::width: return x >= width_min && x <= gain_max;
    case Range::high_exponent: return x > 1 && x <= exponent_max;
    case Range::low_exponent: return x > 0 && x < 1;
    case Range::odd_integer: return x >= 1 && x <= 999 && x == std::floor(x) && std::fmod(x, 2.0) == 1.0;
    case Range::limit: return x > 0 && x <= gain_max;
    case Range::share: return x >= 0 && x <= 1;
  }
  return false;
}

/// Each axis of v in the range r; the message names the axis: "position.smc.k[2] must be ...".
template <class T> void require(Check& c, const char* name, const Vec3<T>& v, Range r) {
  char full[128];
  for (int i = 0; i < 3; ++i) {
    const double x = static_cast<double>(v[i]);
    if (in_range(x, r)) continue;
    std::snprintf(full, sizeof(full), "%s[%d]", name, i);
    c.fail(full, range_text(r), x);
  }
}
}  // namespace detail

/// Every parameter of S in its range; `prefix` names the piece in the messages.
template <class S> Check validate_params(const S& s, const char* prefix) {
  Check c;
  for (const auto& p : S::params()) detail::require(c, detail::Name(prefix, p.name), s.*(p.member), p.range);
  return c;
}

/// f(a.x, b.x) for every parameter x of two instances of one law of different number types (a
/// pack and a scalar, a float and a double): the one list of its fields, for code that copies or
/// rearranges gains. Both lists come from one template, so position k is the same parameter.
template <class A, class B, class F> void for_each_param(A& a, const B& b, F&& f) {
  constexpr auto pa = A::params();
  constexpr auto pb = B::params();
  static_assert(pa.size() == pb.size(), "one law's parameter lists have one length");
  for (std::size_t k = 0; k < pa.size(); ++k) f(a.*(pa[k].member), b.*(pb[k].member));
}

/// The parameter lists of the pieces S1, S2 as one list of Derived's (a law made of two pieces).
template <class Derived, class T, class S1, std::size_t N1, class S2, std::size_t N2>
constexpr std::array<Param<Derived, T>, N1 + N2> join_params(const std::array<Param<S1, T>, N1>& a,
                                                            const std::array<Param<S2, T>, N2>& b) {
  std::array<Param<Derived, T>, N1 + N2> out{};
  for (std::size_t k = 0; k < N1; ++k)
    out[k] = {a[k].name, static_cast<Vec3<T> Derived::*>(a[k].member), a[k].range, a[k].unit, a[k].doc};
  for (std::size_t k = 0; k < N2; ++k)
    out[N1 + k] = {b[k].name, static_cast<Vec3<T> Derived::*>(b[k].member), b[k].range, b[k].unit, b[k].doc};
  return out;
}

/// The list `a` in the order `order` (order[k] is the position in `a` of the k-th parameter).
template <class S, class T, std::size_t N>
constexpr std::array<Param<S, T>, N> reorder_params(const std::array<Param<S, T>, N>& a, const std::array<std::size_t, N>& order) {
  std::array<Param<S, T>, N> out{};
  for (std::size_t k = 0; k < N; ++k) out[k] = a[order[k]];
  return out;
}

// ---------------------------------------------------------------------------------------------
// Scalar settings (the controller's options, the sensors, the estimator): each declared once with
// its allowed interval, unit and doc, in a static `settings()` of its struct.

/// The allowed values of a scalar setting, and the words a message gives for them.
struct Interval {
  double lo, hi;
  bool lo_open, hi_open;
  bool infinite_ok;  // +inf is allowed (a full scale, "no limit")
  const char* text;

  bool contains(double v) const {
    if (std::isnan(v)) return false;
    if (std::isinf(v)) return v > 0 && infinite_ok;
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
};

namespace intervals {
constexpr double inf = std::numeric_limits<double>::infinity();
constexpr Interval nonnegative{0.0, inf, false, true, false, "finite and >= 0"};
constexpr Interval positive{0.0, inf, true, true, false, "finite and > 0"};
constexpr Interval positive_or_inf{0.0, inf, true, true, true, "> 0 (may be inf)"};
}  // namespace intervals

/// One scalar setting of S. `scheduled`: also checked against a run's plant step elsewhere (a
/// rate, a latency); `added_later`: a field a later release added (the Python repr leaves it out
/// at its default, so stored studies keep their definitions).
template <class S, class T> struct Setting {
  const char* name;
  T S::*member;
  Interval allowed;
  const char* unit;
  const char* doc;
  bool scheduled = false;
  bool added_later = false;
};

/// Every setting of `part` in its interval, named "<prefix>.<name>" in the messages (scheduled
/// ones are left to the caller, which knows the schedule). Every failing setting is reported to
/// `c`, which keeps the first.
template <class S> void check_settings(Check& c, const S& part, const char* prefix) {
  for (const auto& s : S::settings()) {
    if (s.scheduled) continue;
    const double v = static_cast<double>(part.*(s.member));
    if (!s.allowed.contains(v)) c.fail(detail::Name(prefix, s.name), s.allowed.text, v);
  }
}

}  // namespace quadsmc
