// A pack of N doubles, one vehicle per lane, for the batch engine (docs/design.md#batch-engine).
//
// Arithmetic and comparisons use GCC/Clang vector extensions, so the compiler emits the widest
// instructions the translation unit is built for (SSE2 for N = 2, AVX2 + FMA for N = 4, AVX-512
// for N = 8). exp, log, sin, cos, tan, asin and atan2 come from glibc's vector math library
// (libmvec, part of the toolchain: no extra dependency), through the x86-64 vector function ABI
// names, when QUADSMC_LIBMVEC is defined and the ISA of the width is enabled; otherwise lane by
// lane from libm (correct, not fast). libmvec's functions are accurate to a few ulp, not
// correctly rounded like glibc's scalar ones: lanes agree with the scalar engine to rounding,
// not bit for bit (docs/design.md#batch-agreement says how close, and tests/integration/test_batch.py checks it).
#pragma once

#include <cstdint>
#include <cstring>
#include <limits>

#include <Eigen/Core>

#include "lanes.hpp"

namespace quadsmc {
namespace simd {

template <int N> struct Mask;

/// The vector types of each width (GCC does not take a template-dependent vector_size).
template <int N> struct VectorTypes;
template <> struct VectorTypes<2> {
  typedef double V __attribute__((vector_size(16)));
  typedef std::int64_t MV __attribute__((vector_size(16)));
};
template <> struct VectorTypes<4> {
  typedef double V __attribute__((vector_size(32)));
  typedef std::int64_t MV __attribute__((vector_size(32)));
};
template <> struct VectorTypes<8> {
  typedef double V __attribute__((vector_size(64)));
  typedef std::int64_t MV __attribute__((vector_size(64)));
};

template <int N> struct Pack {
  static_assert(N == 2 || N == 4 || N == 8, "packs of 2, 4 or 8 doubles");
  typedef typename VectorTypes<N>::V V;
  typedef typename VectorTypes<N>::MV MV;
  V v;

  Pack() = default;  // uninitialised, like a double (Eigen's Matrix<Pack> then skips zeroing)
  Pack(double x) : v(V{} + x) {}  // broadcast: lets every formula keep writing T(2), T(0.5) ...
  static Pack from(V x) {
    Pack p;
    p.v = x;
    return p;
  }
  double operator[](int j) const { return v[j]; }

  friend Pack operator+(Pack a, Pack b) { return from(a.v + b.v); }
  friend Pack operator-(Pack a, Pack b) { return from(a.v - b.v); }
  friend Pack operator*(Pack a, Pack b) { return from(a.v * b.v); }
  friend Pack operator/(Pack a, Pack b) { return from(a.v / b.v); }
  friend Pack operator-(Pack a) { return from(-a.v); }
  Pack& operator+=(Pack b) { v += b.v; return *this; }
  Pack& operator-=(Pack b) { v -= b.v; return *this; }
  Pack& operator*=(Pack b) { v *= b.v; return *this; }
  Pack& operator/=(Pack b) { v /= b.v; return *this; }
  friend Mask<N> operator<(Pack a, Pack b) { return Mask<N>::from(a.v < b.v); }
  friend Mask<N> operator<=(Pack a, Pack b) { return Mask<N>::from(a.v <= b.v); }
  friend Mask<N> operator>(Pack a, Pack b) { return Mask<N>::from(a.v > b.v); }
  friend Mask<N> operator>=(Pack a, Pack b) { return Mask<N>::from(a.v >= b.v); }
  friend Mask<N> operator==(Pack a, Pack b) { return Mask<N>::from(a.v == b.v); }
  friend Mask<N> operator!=(Pack a, Pack b) { return Mask<N>::from(a.v != b.v); }
};

/// Per-lane truth: all bits set (true) or clear (false), as vector comparisons give it.
template <int N> struct Mask {
  typedef typename Pack<N>::MV MV;
  MV m;
  Mask() = default;
  Mask(bool b) : m(MV{} - static_cast<std::int64_t>(b)) {}  // broadcast
  static Mask from(MV x) {
    Mask r;
    r.m = x;
    return r;
  }
  bool operator[](int j) const { return m[j] != 0; }
  friend Mask operator&&(Mask a, Mask b) { return from(a.m & b.m); }
  friend Mask operator||(Mask a, Mask b) { return from(a.m | b.m); }
  friend Mask operator&(Mask a, Mask b) { return from(a.m & b.m); }
  friend Mask operator|(Mask a, Mask b) { return from(a.m | b.m); }
  friend Mask operator!(Mask a) { return from(~a.m); }
  Mask& operator|=(Mask b) { m |= b.m; return *this; }
  Mask& operator&=(Mask b) { m &= b.m; return *this; }
};

namespace detail {
typedef VectorTypes<2>::V V2;
typedef VectorTypes<4>::V V4;
typedef VectorTypes<8>::V V8;
}  // namespace detail

}  // namespace simd
}  // namespace quadsmc

#if defined(QUADSMC_LIBMVEC) && defined(__x86_64__)
// glibc >= 2.35 (asin, atan2 and tan arrived then). b = SSE, d = AVX2, e = AVX-512.
extern "C" {
#define QUADSMC_MVEC_DECLARE(isa, n, V)                                             \
  V _ZGV##isa##N##n##v_exp(V);                                                   \
  V _ZGV##isa##N##n##v_log(V);                                                   \
  V _ZGV##isa##N##n##v_sin(V);                                                   \
  V _ZGV##isa##N##n##v_cos(V);                                                   \
  V _ZGV##isa##N##n##v_tan(V);                                                   \
  V _ZGV##isa##N##n##v_asin(V);                                                  \
  V _ZGV##isa##N##n##vv_atan2(V, V);
QUADSMC_MVEC_DECLARE(b, 2, quadsmc::simd::detail::V2)
#if defined(__AVX2__) && defined(__FMA__)
QUADSMC_MVEC_DECLARE(d, 4, quadsmc::simd::detail::V4)
#endif
#if defined(__AVX512F__)
QUADSMC_MVEC_DECLARE(e, 8, quadsmc::simd::detail::V8)
#endif
#undef QUADSMC_MVEC_DECLARE
}
#endif

namespace quadsmc {
namespace simd {
namespace detail {

/// Vector math for one width: libmvec where this translation unit can call it, libm per lane otherwise.
template <int N> struct Math {
  typedef typename Pack<N>::V V;
  template <class F> static V each(V x, F f) {
    V r;
    for (int j = 0; j < N; ++j) r[j] = f(x[j]);
    return r;
  }
  static V exp(V x) { return each(x, [](double a) { return std::exp(a); }); }
  static V log(V x) { return each(x, [](double a) { return std::log(a); }); }
  static V sin(V x) { return each(x, [](double a) { return std::sin(a); }); }
  static V cos(V x) { return each(x, [](double a) { return std::cos(a); }); }
  static void sincos(V x, V& s, V& c) { s = sin(x), c = cos(x); }
  static V tan(V x) { return each(x, [](double a) { return std::tan(a); }); }
  static V asin(V x) { return each(x, [](double a) { return std::asin(a); }); }
  static V atan2(V y, V x) {
    V r;
    for (int j = 0; j < N; ++j) r[j] = std::atan2(y[j], x[j]);
    return r;
  }
  static constexpr const char* library = "libm, lane by lane";
};

#if defined(QUADSMC_LIBMVEC) && defined(__x86_64__)
#define QUADSMC_MVEC_MATH(isa, n)                                                 \
  template <> struct Math<n> {                                                    \
    typedef Pack<n>::V V;                                                         \
    static V exp(V x) { return _ZGV##isa##N##n##v_exp(x); }                       \
    static V log(V x) { return _ZGV##isa##N##n##v_log(x); }                       \
    static V sin(V x) { return _ZGV##isa##N##n##v_sin(x); }                       \
    static V cos(V x) { return _ZGV##isa##N##n##v_cos(x); }                       \
    static V tan(V x) { return _ZGV##isa##N##n##v_tan(x); }                       \
    static V asin(V x) { return _ZGV##isa##N##n##v_asin(x); }                     \
    static V atan2(V y, V x) { return _ZGV##isa##N##n##vv_atan2(y, x); }          \
    /* sin and cos apart: libmvec's sincos writes lane by lane through pointers,       \
       and reading those stores back as one vector stalls (measured: slower) */       \
    static void sincos(V x, V& s, V& c) { s = sin(x), c = cos(x); }                 \
    static constexpr const char* library = "glibc libmvec";                      \
  };
QUADSMC_MVEC_MATH(b, 2)
#if defined(__AVX2__) && defined(__FMA__)
QUADSMC_MVEC_MATH(d, 4)
#else
/// Four lanes without AVX2: two SSE halves, each through libmvec's 2-lane functions.
template <> struct Math<4> {
  typedef Pack<4>::V V;
  typedef Pack<2>::V H;
  template <class F> static V halves(V x, F f) {
    const H lo = f(H{x[0], x[1]}), hi = f(H{x[2], x[3]});
    return V{lo[0], lo[1], hi[0], hi[1]};
  }
  static V exp(V x) { return halves(x, [](H h) { return _ZGVbN2v_exp(h); }); }
  static V log(V x) { return halves(x, [](H h) { return _ZGVbN2v_log(h); }); }
  static V sin(V x) { return halves(x, [](H h) { return _ZGVbN2v_sin(h); }); }
  static V cos(V x) { return halves(x, [](H h) { return _ZGVbN2v_cos(h); }); }
  static V tan(V x) { return halves(x, [](H h) { return _ZGVbN2v_tan(h); }); }
  static V asin(V x) { return halves(x, [](H h) { return _ZGVbN2v_asin(h); }); }
  static V atan2(V y, V x) {
    const H lo = _ZGVbN2vv_atan2(H{y[0], y[1]}, H{x[0], x[1]}), hi = _ZGVbN2vv_atan2(H{y[2], y[3]}, H{x[2], x[3]});
    return V{lo[0], lo[1], hi[0], hi[1]};
  }
  static void sincos(V x, V& s, V& c) { s = sin(x), c = cos(x); }
  static constexpr const char* library = "glibc libmvec (two SSE halves)";
};
#endif
#if defined(__AVX512F__)
QUADSMC_MVEC_MATH(e, 8)
#endif
#undef QUADSMC_MVEC_MATH
#endif

}  // namespace detail
}  // namespace simd

namespace lanes {

template <int N> struct Ops<simd::Pack<N>> {
  using P = simd::Pack<N>;
  using V = typename P::V;
  using MV = typename P::MV;
  using Mask = simd::Mask<N>;
  using Scalar = double;
  using Math = simd::detail::Math<N>;
  static constexpr int width = N;
  static P exp(P x) { return P::from(Math::exp(x.v)); }
  static P log(P x) { return P::from(Math::log(x.v)); }
  static P sin(P x) { return P::from(Math::sin(x.v)); }
  static P cos(P x) { return P::from(Math::cos(x.v)); }
  static void sincos(P x, P& s, P& c) { Math::sincos(x.v, s.v, c.v); }
  static P tan(P x) { return P::from(Math::tan(x.v)); }
  static P asin(P x) { return P::from(Math::asin(x.v)); }
  static P atan2(P y, P x) { return P::from(Math::atan2(y.v, x.v)); }
  static P sqrt(P x) {
    V r;
    for (int j = 0; j < N; ++j) r[j] = __builtin_sqrt(x.v[j]);  // vectorised to vsqrtpd (exact, like std::sqrt)
    return P::from(r);
  }
  static P floor(P x) {
    V r;
    for (int j = 0; j < N; ++j) r[j] = __builtin_floor(x.v[j]);
    return P::from(r);
  }
  static P pow(P x, P y) {  // set-up only (ε^(γ2−1)): libm per lane, exactly the scalar value
    V r;
    for (int j = 0; j < N; ++j) r[j] = std::pow(x.v[j], y.v[j]);
    return P::from(r);
  }
  static P abs(P x) {  // clear the sign bit, as std::abs does (also for −0 and NaN)
    return P::from(reinterpret_cast_v(reinterpret_cast_m(x.v) & (MV{} + std::int64_t(0x7fffffffffffffffLL))));
  }
  static Mask isfinite(P x) { return abs(x) <= P(std::numeric_limits<double>::max()); }
  static P select(Mask m, P a, P b) { return P::from(m.m ? a.v : b.v); }
  static double lane(const P& x, int j) { return x.v[j]; }
  static void set_lane(P& x, int j, double v) { x.v[j] = v; }

 private:
  static MV reinterpret_cast_m(V x) { return (MV)x; }
  static V reinterpret_cast_v(MV x) { return (V)x; }
};

namespace detail_mask {
/// OR of all lanes by halving shuffles (a few vector instructions instead of one test per lane).
inline bool any_set(simd::VectorTypes<2>::MV m) { return (m[0] | m[1]) != 0; }
inline bool any_set(simd::VectorTypes<4>::MV m) {
  const simd::VectorTypes<2>::MV h = __builtin_shufflevector(m, m, 0, 1) | __builtin_shufflevector(m, m, 2, 3);
  return any_set(h);
}
inline bool any_set(simd::VectorTypes<8>::MV m) {
  const simd::VectorTypes<4>::MV h = __builtin_shufflevector(m, m, 0, 1, 2, 3) | __builtin_shufflevector(m, m, 4, 5, 6, 7);
  return any_set(h);
}
}  // namespace detail_mask

template <int N> struct Ops<simd::Mask<N>> {
  using Scalar = bool;
  static bool any(simd::Mask<N> m) { return detail_mask::any_set(m.m); }
  static bool all(simd::Mask<N> m) { return !detail_mask::any_set(~m.m); }
  static bool lane(simd::Mask<N> m, int j) { return m.m[j] != 0; }
  static void set_lane(simd::Mask<N>& m, int j, bool v) { m.m[j] = v ? -1 : 0; }
};

}  // namespace lanes
}  // namespace quadsmc

namespace std {
/// Limits of a pack are the limits of its lanes (the structures' defaults use infinity()).
template <int N> struct numeric_limits<quadsmc::simd::Pack<N>> : numeric_limits<double> {
  static quadsmc::simd::Pack<N> infinity() { return numeric_limits<double>::infinity(); }
  static quadsmc::simd::Pack<N> quiet_NaN() { return numeric_limits<double>::quiet_NaN(); }
  static quadsmc::simd::Pack<N> max() { return numeric_limits<double>::max(); }
  static quadsmc::simd::Pack<N> lowest() { return numeric_limits<double>::lowest(); }
  static quadsmc::simd::Pack<N> epsilon() { return numeric_limits<double>::epsilon(); }
};
}  // namespace std

namespace Eigen {
/// Lets Eigen's fixed-size vectors hold packs (Vec3<Pack<8>>: three channels, eight vehicles).
template <int N> struct NumTraits<quadsmc::simd::Pack<N>> : GenericNumTraits<double> {
  typedef quadsmc::simd::Pack<N> Real;
  typedef quadsmc::simd::Pack<N> NonInteger;
  typedef quadsmc::simd::Pack<N> Nested;
  typedef quadsmc::simd::Pack<N> Literal;
  enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 0, ReadCost = 1, AddCost = 1, MulCost = 1 };
};
}  // namespace Eigen
