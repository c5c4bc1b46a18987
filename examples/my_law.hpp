// A channel law of one's own, for the library's dual loop (docs/extending.md): conventional SMC with
// a hyperbolic-tangent switching function, v = −c ė − k s − η tanh(s/Φ), instead of the boundary
// layer's sat(s/Φ). Written on a lane type T (a double, or a pack of doubles: quadsmc/lanes.hpp), so
// the same header runs in the scalar closed loop and in the batch engine.
//
// What the dual loop asks of a law: a Constants type with constants(), evaluate() as below, its
// parameters described once in params() (name, member, range, unit, doc: quadsmc/parameters.hpp),
// from which validate(law, prefix) and, for the batch engine, for_each_gain() follow; they are found
// by argument-dependent lookup (so they live in the law's namespace).
#pragma once

#include <quadsmc/quadsmc.hpp>

namespace mylaws {

template <class T> using Vec3 = quadsmc::Vec3<T>;

template <class T> struct TanhSMC {
  Vec3<T> c = Vec3<T>::Constant(T(2)), k = Vec3<T>::Constant(T(5));
  Vec3<T> eta = Vec3<T>::Constant(T(1)), phi = Vec3<T>::Constant(T(0.1));

  /// The one description of the parameters: validation and the batch engine's copies read it.
  static constexpr std::array<quadsmc::Param<TanhSMC, T>, 4> params() {
    using quadsmc::Range;
    using quadsmc::Unit;
    return {{{"c", &TanhSMC::c, Range::gain, Unit::rate, "surface slope"},
             {"k", &TanhSMC::k, Range::gain0, Unit::none, "linear reaching gain"},
             {"eta", &TanhSMC::eta, Range::gain0, Unit::acceleration, "switching gain"},
             {"phi", &TanhSMC::phi, Range::width, Unit::none, "width of the tanh switching"}}};
  }

  /// What depends on the gains only, made once when the controller is built.
  struct Constants {
    Vec3<T> inv_phi;
  };
  Constants constants() const {
    Constants r;
    for (int i = 0; i < 3; ++i) r.inv_phi[i] = T(1) / phi[i];
    return r;
  }

  /// The correction v and the sliding variable s of three channels from their errors e and rates
  /// de; `state` is what a law may carry between updates (unused here).
  void evaluate(const Vec3<T>& e, const Vec3<T>& de, T /*dt*/, const Constants& k_, quadsmc::LawState<T>& /*state*/,
                Vec3<T>& v, Vec3<T>& s) const {
    for (int i = 0; i < 3; ++i) {
      T v_eq;
      quadsmc::surface::linear(c[i], e[i], de[i], s[i], v_eq);  // the library's linear surface
      // tanh(x) = 1 − 2 / (exp(2x) + 1): finite for every x (exp overflows to inf, giving 1)
      const T x = s[i] * k_.inv_phi[i];
      const T tanh_x = T(1) - T(2) / (quadsmc::lanes::exp(T(2) * x) + T(1));
      v[i] = v_eq - k[i] * s[i] - eta[i] * tanh_x;
    }
  }
};

template <class T> quadsmc::Check validate(const TanhSMC<T>& g, const char* prefix) { return quadsmc::validate_params(g, prefix); }

/// Every field, paired between two instances (a pack and a scalar law): the batch engine fills
/// its lanes with it.
template <class A, class B, class F> void for_each_gain(TanhSMC<A>& a, const TanhSMC<B>& b, F&& f) {
  quadsmc::for_each_param(a, b, f);
}

}  // namespace mylaws
