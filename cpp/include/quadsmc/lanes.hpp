// The scalar-or-pack vocabulary every formula is written in (docs/design.md#batch-engine).
//
// The laws, the plant, the mixing, the controller and the metrics are templates on a "lane" type T:
// a plain float or double (one vehicle, the scalar engine, the FMUs and the firmware) or a SIMD
// pack of doubles (one vehicle per lane, the batch engine of batch.hpp). Code written against this
// header never branches on a value: a comparison gives a mask (bool for scalars) and `select`
// chooses per lane. Branches that only save work are written `if (lanes::any(m))`, which for a
// scalar is the same `if` as before. Transcendental functions go through lanes::exp and friends,
// which are std:: for scalars and vector math (simd_pack.hpp) for packs.
#pragma once

#include <cmath>
#include <type_traits>

namespace quadsmc {
namespace lanes {

/// Operations on a lane type. The primary template is the scalar one; simd_pack.hpp specialises
/// it for packs. Looked up at instantiation, so packs declared after this header still work.
template <class T, class Enable = void> struct Ops {
  using Mask = bool;
  using Scalar = T;
  static constexpr int width = 1;
  static T exp(T x) { return std::exp(x); }
  static T log(T x) { return std::log(x); }
  static T sqrt(T x) { return std::sqrt(x); }
  static T sin(T x) { return std::sin(x); }
  static T cos(T x) { return std::cos(x); }
  static void sincos(T x, T& s, T& c) { s = std::sin(x), c = std::cos(x); }  // the compiler fuses these
  static T tan(T x) { return std::tan(x); }
  static T asin(T x) { return std::asin(x); }
  static T atan2(T y, T x) { return std::atan2(y, x); }
  static T floor(T x) { return std::floor(x); }
  static T pow(T x, T y) { return std::pow(x, y); }
  static T abs(T x) { return std::abs(x); }
  static T select(bool m, T a, T b) { return m ? a : b; }
  static bool any(bool m) { return m; }
  static bool all(bool m) { return m; }
  static bool isfinite(T x) { return std::isfinite(x); }  // float stays float: no soft double on an M4
  static Scalar lane(T x, int) { return x; }
  static void set_lane(T& x, int, Scalar v) { x = v; }
};

template <class T> using Mask = typename Ops<T>::Mask;
template <class T> using ScalarOf = typename Ops<T>::Scalar;
template <class T> constexpr int width = Ops<T>::width;

template <class T> T exp(T x) { return Ops<T>::exp(x); }
template <class T> T log(T x) { return Ops<T>::log(x); }
template <class T> T sqrt(T x) { return Ops<T>::sqrt(x); }
template <class T> T sin(T x) { return Ops<T>::sin(x); }
template <class T> T cos(T x) { return Ops<T>::cos(x); }
/// sin and cos of one angle (one range reduction for a pack).
template <class T> void sincos(T x, T& s, T& c) { Ops<T>::sincos(x, s, c); }
template <class T> T tan(T x) { return Ops<T>::tan(x); }
template <class T> T asin(T x) { return Ops<T>::asin(x); }
template <class T> T atan2(T y, T x) { return Ops<T>::atan2(y, x); }
template <class T> T floor(T x) { return Ops<T>::floor(x); }
template <class T> T pow(T x, T y) { return Ops<T>::pow(x, y); }
template <class T> T abs(T x) { return Ops<T>::abs(x); }
template <class T> Mask<T> isfinite(T x) { return Ops<T>::isfinite(x); }

/// Per lane: m ? a : b (both sides are evaluated; use it on values, not on work).
template <class T> T select(Mask<T> m, T a, T b) { return Ops<T>::select(m, a, b); }
template <class M> bool any(M m) { return Ops<M>::any(m); }
inline bool any(bool m) { return m; }
template <class M> bool all(M m) { return Ops<M>::all(m); }
inline bool all(bool m) { return m; }

template <class T> T max(T a, T b) { return select<T>(b > a, b, a); }
template <class T> T clamp(T x, T lo, T hi) { return select<T>(x > hi, hi, select<T>(x < lo, lo, x)); }
/// 1 where the mask holds, 0 elsewhere (counting samples per lane).
template <class T> T one_if(Mask<T> m) { return select<T>(m, T(1), T(0)); }

template <class T> ScalarOf<T> lane(const T& x, int j) { return Ops<T>::lane(x, j); }
template <class T> void set_lane(T& x, int j, ScalarOf<T> v) { Ops<T>::set_lane(x, j, v); }

}  // namespace lanes
}  // namespace quadsmc
