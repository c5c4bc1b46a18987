// Wind as an air velocity (docs/theory.md#wind): Dryden turbulence of MIL-F-8785C / MIL-HDBK-1797 at
// low altitude, discretised exactly, and the standard's discrete "1 − cos" gust. Both are velocities
// (m/s) of the air; they act on a vehicle through its drag.
#pragma once

#include <cmath>
#include <cstdint>

#include "noise.hpp"
#include "types.hpp"

namespace quadsmc {

/// The standard's low-altitude model, in SI: the wind speed at 6 m (20 ft) W20 sets the intensities,
/// the altitude h the length scales (docs/theory.md#wind). Light, moderate and severe turbulence are
/// W20 = 15, 30 and 45 knots.
namespace dryden {
constexpr double ft = 0.3048;
constexpr double knot = 0.514444;
constexpr double light = 15 * knot, moderate = 30 * knot, severe = 45 * knot;  // m/s at 6 m
constexpr double altitude_min = 10 * ft, altitude_max = 1000 * ft;             // the model's range, m

/// Intensities σ (m/s) and length scales L (m) per axis (longitudinal, lateral, vertical). Below 10 ft
/// the 10 ft values are used (the standard's length L_w = h vanishes with h; docs/theory.md#wind).
inline void scales(double altitude, double w20, Vec3<double>& sigma, Vec3<double>& length) {
  const double h = std::fmax(altitude, altitude_min) / ft;  // ft
  const double k = 0.177 + 0.000823 * h;
  const double Lu = h / std::pow(k, 1.2) * ft, Lw = h * ft;
  const double sw = 0.1 * w20, su = sw / std::pow(k, 0.4);
  sigma = Vec3<double>(su, su, sw);
  length = Vec3<double>(Lu, Lu, Lw);  // L_v = L_u at low altitude (MIL-F-8785C's form of the lateral spectrum)
}
}  // namespace dryden

struct TurbulenceParams {
  bool enabled = false;
  double altitude = 5.0;                 // m, in (0, 304.8]; below 3.048 m the 3.048 m scales are used
  double wind_speed_6m = dryden::light;  // m/s, W20: light 7.72, moderate 15.4, severe 23.2
  double airspeed_floor = 1.0;           // m/s: the speed that carries the turbulence past a hovering vehicle
  double sample_time = 0.01;             // s: in a run, the turbulence is advanced and held at this period
  std::uint64_t seed = 0;
};

inline Check validate(const TurbulenceParams& p, const char* prefix = "turbulence") {
  using detail::Name;
  Check c;
  if (!std::isfinite(p.altitude) || !(p.altitude > 0.0 && p.altitude <= dryden::altitude_max))
    c.fail(Name(prefix, "altitude"), "in (0, 304.8] m (the standard's low-altitude model; below 3.048 m its 3.048 m values)", p.altitude);
  if (!std::isfinite(p.wind_speed_6m) || !(p.wind_speed_6m >= 0.0 && p.wind_speed_6m <= 100.0))
    c.fail(Name(prefix, "wind_speed_6m"), "in [0, 100] m/s (light 7.72, moderate 15.4, severe 23.2)", p.wind_speed_6m);
  if (!std::isfinite(p.airspeed_floor) || !(p.airspeed_floor >= 0.1 && p.airspeed_floor <= 100.0))
    c.fail(Name(prefix, "airspeed_floor"), "in [0.1, 100] m/s", p.airspeed_floor);
  if (!std::isfinite(p.sample_time) || !(p.sample_time >= 1e-5 && p.sample_time <= 1.0))
    c.fail(Name(prefix, "sample_time"), "in [1e-5, 1] s", p.sample_time);
  return c;
}

/// Dryden turbulence along one trajectory: the forming filters of the standard,
///   H_u = σ_u √(2 L_u/(π V)) / (1 + (L_u/V) s),
///   H_v,w = σ √(L/(π V)) (1 + √3 (L/V) s) / (1 + (L/V) s)²,
/// driven by white noise and sampled exactly: for an airspeed V held over a step h, each filter's
/// state moves by its transition matrix Φ(h) plus a Gaussian increment with the covariance
/// P − Φ P Φᵀ (P the stationary covariance), so the samples have the stationary variance σ² and the
/// autocorrelation of the continuous process at their instants whatever h is. The state starts from
/// the stationary distribution. Sample k of a run is a pure function of (seed, k): reproducible, and
/// the same in the scalar and batch engines.
class DrydenTurbulence {
 public:
  DrydenTurbulence() = default;
  explicit DrydenTurbulence(const TurbulenceParams& p) : p_(p) {
    dryden::scales(p.altitude, p.wind_speed_6m, sigma_, length_);
    reset();
  }

  const Vec3<double>& sigma() const { return sigma_; }
  const Vec3<double>& length() const { return length_; }

  /// Back to the start: a fresh draw of the state from the stationary distribution.
  void reset() {
    k_ = 0;
    u_ = normal(0, 0);
    for (int a = 0; a < 2; ++a) {  // x̃ ~ N(0, P̃), P̃ = [[1/2, 1/4], [1/4, 1/4]]: chol = [[√½, 0], [√⅛, √⅛]]
      const double n1 = normal(1 + 2 * a, 0), n2 = normal(2 + 2 * a, 0);
      x1_[a] = std::sqrt(0.5) * n1;
      x2_[a] = std::sqrt(0.125) * (n1 + n2);
    }
  }

  /// The gust velocity now (m/s: longitudinal along x, lateral along y, vertical along z).
  Vec3<double> velocity() const {
    if (!p_.enabled) return Vec3<double>::Zero();
    const double c1 = std::sqrt(3.0), c2 = 1.0 - std::sqrt(3.0);
    return Vec3<double>(sigma_[0] * u_, sigma_[1] * (c1 * x1_[0] + c2 * x2_[0]), sigma_[2] * (c1 * x1_[1] + c2 * x2_[1]));
  }

  /// Advances by h (s) at airspeed V (m/s; the floor applies).
  void step(double h, double airspeed) {
    ++k_;
    if (!p_.enabled) return;
    const double V = std::fmax(airspeed, p_.airspeed_floor);
    {  // longitudinal: first order, an Ornstein–Uhlenbeck process of unit variance
      const double a = std::exp(-h * V / length_[0]);
      u_ = a * u_ + std::sqrt(std::fmax(0.0, 1.0 - a * a)) * normal(0, k_);
    }
    for (int axis = 0; axis < 2; ++axis) {  // lateral, vertical: two cascaded lags, y = √3 x1 + (1 − √3) x2
      const double r = h * V / length_[1 + axis], e = std::exp(-r);
      // Φ = e^(−r) [[1, 0], [r, 1]]; Q = P̃ − Φ P̃ Φᵀ
      const double p11 = 0.5, p12 = 0.25, p22 = 0.25;
      const double f11 = e, f21 = e * r, f22 = e;
      const double q11 = p11 - f11 * f11 * p11;
      const double q12 = p12 - f11 * (f21 * p11 + f22 * p12);
      const double q22 = p22 - (f21 * f21 * p11 + 2 * f21 * f22 * p12 + f22 * f22 * p22);
      const double l11 = std::sqrt(std::fmax(q11, 0.0));
      const double l21 = l11 > 0 ? q12 / l11 : 0.0;
      const double l22 = std::sqrt(std::fmax(q22 - l21 * l21, 0.0));
      const double n1 = normal(1 + 2 * axis, k_), n2 = normal(2 + 2 * axis, k_);
      const double x1 = f11 * x1_[axis] + l11 * n1;
      const double x2 = f21 * x1_[axis] + f22 * x2_[axis] + l21 * n1 + l22 * n2;
      x1_[axis] = x1, x2_[axis] = x2;
    }
  }

 private:
  double normal(int stream, long long k) const { return gaussian_sample(p_.seed, 0x7D0000u + stream, std::uint64_t(k)); }

  TurbulenceParams p_;
  Vec3<double> sigma_ = Vec3<double>::Zero(), length_ = Vec3<double>::Ones();
  long long k_ = 0;
  double u_ = 0, x1_[2] = {0, 0}, x2_[2] = {0, 0};
};

/// The standard's discrete gust (MIL-F-8785C §3.7.4): over the distance x flown into it at `speed`,
///   w = 0 (x < 0),   w = (w_m/2)(1 − cos(π x / d_m)) (0 ≤ x ≤ d_m),   w = w_m (x > d_m),
/// with w_m = `amplitude` (m/s, per axis: size and direction), d_m = `length` (m), x = speed·(t − start).
struct GustParams {
  bool enabled = false;
  Vec3<double> amplitude = Vec3<double>(3.0, 0.0, 0.0);
  double length = 10.0;  // m
  double start = 5.0;    // s
  double speed = 5.0;    // m/s
};

inline Check validate(const GustParams& g, const char* prefix = "gust") {
  using detail::Name;
  Check c;
  detail::require_each(c, Name(prefix, "amplitude"), g.amplitude, [](Check& cc, const char* n, double v) {
    if (!std::isfinite(v) || std::fabs(v) > 100.0) cc.fail(n, "in [-100, 100] m/s", v);
  });
  if (!std::isfinite(g.length) || !(g.length > 0.0 && g.length <= 1e4)) c.fail(Name(prefix, "length"), "in (0, 1e4] m", g.length);
  if (!std::isfinite(g.start) || !(g.start >= 0.0)) c.fail(Name(prefix, "start"), "finite and >= 0 s", g.start);
  if (!std::isfinite(g.speed) || !(g.speed > 0.0 && g.speed <= 100.0)) c.fail(Name(prefix, "speed"), "in (0, 100] m/s", g.speed);
  return c;
}

inline Vec3<double> gust_velocity(const GustParams& g, double t) {
  if (!g.enabled) return Vec3<double>::Zero();
  const double x = g.speed * (t - g.start);
  if (x < 0.0) return Vec3<double>::Zero();
  if (x > g.length) return g.amplitude;
  const double pi = 3.14159265358979323846;
  return g.amplitude * (0.5 * (1.0 - std::cos(pi * x / g.length)));
}

/// The air's velocity over a run (docs/theory.md#wind): a steady wind plus Dryden turbulence plus a
/// discrete gust, each optional. It acts through the vehicle's air drag (theory.md#air-drag): with the default
/// drag of zero it changes nothing.
struct WindField {
  Vec3<double> steady = Vec3<double>::Zero();  // m/s
  TurbulenceParams turbulence;
  GustParams gust;

  bool any() const { return steady.squaredNorm() > 0.0 || turbulence.enabled || gust.enabled; }
};

inline Check validate(const WindField& w) {
  Check c;
  detail::require_each(c, "wind.steady", w.steady, [](Check& cc, const char* n, double v) {
    if (!std::isfinite(v) || std::fabs(v) > 100.0) cc.fail(n, "in [-100, 100] m/s", v);
  });
  if (c) c = validate(w.turbulence, "wind.turbulence");
  if (c) c = validate(w.gust, "wind.gust");
  return c;
}

/// A run's air velocity: the turbulence's state advanced step by step (its sample k is a pure
/// function of the seed and k).
class WindState {
 public:
  WindState() = default;
  explicit WindState(const WindField& w) : w_(w), turbulence_(w.turbulence) { reset(); }
  void reset() {
    turbulence_.reset();
    samples_ = 0;
    next_sample_ = w_.turbulence.sample_time;
    air_ = w_.steady + turbulence_.velocity() + gust_velocity(w_.gust, 0.0);
    gust_end_ = w_.gust.enabled ? w_.gust.start + w_.gust.length / w_.gust.speed : -1.0;
  }
  /// The air velocity at t (held over the step that starts there). It is recomputed only when it
  /// can have changed: after a turbulence update, or while the gust ramps up.
  const Vec3<double>& velocity(double t) {
    if (w_.gust.enabled && t >= w_.gust.start && t <= gust_end_ + 1e-12) air_ = w_.steady + turbulence_.velocity() + gust_velocity(w_.gust, t);
    return air_;
  }
  /// After a step ending at t_next: the turbulence moves on, at the vehicle's speed through the mean
  /// air, at each multiple of its sample time reached (exact discretisation: the held samples have
  /// the continuous process's statistics at their instants, whatever the period; docs/theory.md#wind).
  void advance(double /*h*/, const Vec3<double>& vehicle_velocity, double t_next) {
    if (!w_.turbulence.enabled || t_next < next_sample_ * (1.0 - 1e-12)) return;
    const double Ts = w_.turbulence.sample_time;
    const Vec3<double> gust = gust_velocity(w_.gust, t_next);
    while (t_next >= next_sample_ * (1.0 - 1e-12)) {  // k·dt against j·Ts, as the FMUs' grid (design.md#fmu-semantics)
      turbulence_.step(Ts, (vehicle_velocity - w_.steady - gust).norm());
      ++samples_;
      next_sample_ = double(samples_ + 1) * Ts;
    }
    air_ = w_.steady + turbulence_.velocity() + gust;
  }
  bool active() const { return w_.any(); }

 private:
  WindField w_;
  DrydenTurbulence turbulence_;
  long long samples_ = 0;     // turbulence updates made
  double next_sample_ = 0.0;  // s, the time of the next update
  double gust_end_ = -1.0;    // s, the end of the gust's ramp
  Vec3<double> air_ = Vec3<double>::Zero();
};

}  // namespace quadsmc
