// Wind disturbance of docs/theory.md#disturbances (paper §4.1): a steady part plus zero-order-held Gaussian noise,
// switched on over [t_on, t_off).
#pragma once

#include "noise.hpp"
#include "types.hpp"

namespace quadsmc {

template <class T> struct DisturbanceParams {
  bool enabled = true;
  T t_on = T(5);                                         // s
  T t_off = std::numeric_limits<T>::infinity();          // s, never off by default
  Vec3<T> steady_position = Vec3<T>::Constant(T(1));     // m/s², c_i ("proportional to the mass")
  T sigma_position = T(0.2);                             // m/s², noise standard deviation
  Vec3<T> steady_attitude = Vec3<T>::Zero();             // rad/s²
  T sigma_attitude = T(0);                               // rad/s²
  T sample_time = T(0.01);                               // s, noise hold time T_s
  std::uint64_t seed = 0;

  bool active(T t) const { return enabled && t >= t_on && t < t_off; }

  /// (d_x, d_y, d_z, d_φ, d_θ, d_ψ) at time t. Noise stream j is axis j; sample index
  /// k = floor((t − t_on)/T_s). The tiny offset keeps t = t_on + k T_s computed as n·dt from
  /// rounding down into sample k − 1.
  Vec6<T> evaluate(T t) const { return active(t) ? at_sample(sample_index(t)) : Vec6<T>::Zero(); }

  /// Index k of the held noise sample at time t (t inside [t_on, t_off)).
  std::uint64_t sample_index(T t) const {
    const double phase = (static_cast<double>(t) - static_cast<double>(t_on)) / static_cast<double>(sample_time);
    return static_cast<std::uint64_t>(std::floor(phase + 1e-9));
  }

  /// A time until which evaluate() keeps its value at t: the start, the next noise sample or the
  /// end, whichever comes first (infinity when nothing changes any more). The batch engine
  /// re-evaluates a lane's disturbance only then (one step early, against rounding).
  double holds_until(T t) const {
    const double inf = std::numeric_limits<double>::infinity(), now = static_cast<double>(t);
    if (!enabled || !(now < static_cast<double>(t_off))) return inf;
    if (now < static_cast<double>(t_on)) return static_cast<double>(t_on);
    const double next = static_cast<double>(t_on) + static_cast<double>(sample_index(t) + 1) * static_cast<double>(sample_time);
    return next < static_cast<double>(t_off) ? next : static_cast<double>(t_off);
  }

  /// The disturbance while active, during noise sample k.
  Vec6<T> at_sample(std::uint64_t k) const {
    Vec6<T> d;
    for (int j = 0; j < 3; ++j) {
      d[j] = steady_position[j] + (sigma_position != T(0) ? sigma_position * T(gaussian_sample(seed, j, k)) : T(0));
      d[3 + j] = steady_attitude[j] + (sigma_attitude != T(0) ? sigma_attitude * T(gaussian_sample(seed, 3 + j, k)) : T(0));
    }
    return d;
  }
};

/// Remembers the last noise sample, so a time loop evaluates the noise once per hold period
/// instead of once per step (bit-identical to DisturbanceParams::evaluate).
template <class T> struct DisturbanceCache {
  bool valid = false;
  std::uint64_t k = 0;
  Vec6<T> value = Vec6<T>::Zero();

  Vec6<T> get(const DisturbanceParams<T>& p, T t) {
    if (!p.active(t)) return Vec6<T>::Zero();
    const std::uint64_t index = p.sample_index(t);
    if (!valid || index != k) {
      value = p.at_sample(index);
      k = index;
      valid = true;
    }
    return value;
  }
};

template <class T> Check validate(const DisturbanceParams<T>& p, const char* prefix = "disturbance") {
  using detail::Name;
  Check c;
  if (!(p.t_on >= T(0)) || std::isnan(static_cast<double>(p.t_on)))
    c.fail(Name(prefix, "t_on"), ">= 0 (may be inf)", static_cast<double>(p.t_on));
  if (!(p.t_off >= p.t_on)) c.fail(Name(prefix, "t_off"), ">= t_on (may be inf)", static_cast<double>(p.t_off));
  detail::require_each(c, Name(prefix, "steady_position"), p.steady_position, detail::require_finite<T>);
  detail::require_each(c, Name(prefix, "steady_attitude"), p.steady_attitude, detail::require_finite<T>);
  detail::require_nonnegative(c, Name(prefix, "sigma_position"), p.sigma_position);
  detail::require_nonnegative(c, Name(prefix, "sigma_attitude"), p.sigma_attitude);
  detail::require_positive(c, Name(prefix, "sample_time"), p.sample_time);
  return c;
}

}  // namespace quadsmc
