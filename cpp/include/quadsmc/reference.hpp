// Reference trajectories of docs/theory.md#references. Each returns position, velocity, acceleration and yaw with
// its first two derivatives.
#pragma once

#include <algorithm>
#include <vector>

#include "types.hpp"

namespace quadsmc {

template <class T> struct ReferenceSample {
  Vec3<T> position = Vec3<T>::Zero();
  Vec3<T> velocity = Vec3<T>::Zero();
  Vec3<T> acceleration = Vec3<T>::Zero();
  T yaw = T(0), yaw_rate = T(0), yaw_acceleration = T(0);
};

/// Natural cubic spline through user samples (the `sampled` reference). Coefficients are
/// computed once by `build()` (set-up, may allocate); `evaluate()` never allocates.
template <class T> class CubicSpline {
 public:
  /// `t` strictly increasing, `y` the same length, at least 2 points. Returns false otherwise.
  bool build(const std::vector<T>& t, const std::vector<T>& y) {
    const std::size_t n = t.size();
    if (n < 2 || y.size() != n) return false;
    for (std::size_t i = 1; i < n; ++i)
      if (!(t[i] > t[i - 1])) return false;
    t_ = t;
    y_ = y;
    m_.assign(n, T(0));  // second derivatives; natural end conditions m_0 = m_{n-1} = 0
    if (n > 2) {
      // Thomas algorithm on the tridiagonal system for the interior second derivatives.
      std::vector<T> c(n, T(0)), d(n, T(0));
      for (std::size_t i = 1; i + 1 < n; ++i) {
        const T h0 = t[i] - t[i - 1], h1 = t[i + 1] - t[i];
        const T a = h0, b = T(2) * (h0 + h1), cc = h1;
        const T rhs = T(6) * ((y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0);
        const T denom = b - a * c[i - 1];
        c[i] = cc / denom;
        d[i] = (rhs - a * d[i - 1]) / denom;
      }
      for (std::size_t i = n - 2; i >= 1; --i) {
        m_[i] = d[i] - c[i] * m_[i + 1];
        if (i == 1) break;
      }
    }
    return true;
  }

  bool empty() const { return t_.empty(); }
  T t_begin() const { return t_.front(); }
  T t_end() const { return t_.back(); }

  /// Value, first and second derivative at `t`; held constant (zero derivatives) outside the data.
  void evaluate(T t, T& value, T& slope, T& curvature) const {
    if (t <= t_.front() || t >= t_.back()) {
      value = t <= t_.front() ? y_.front() : y_.back();
      slope = curvature = T(0);
      return;
    }
    const std::size_t i = static_cast<std::size_t>(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin()) - 1;
    const T h = t_[i + 1] - t_[i];
    const T a = (t_[i + 1] - t) / h, b = (t - t_[i]) / h;
    value = a * y_[i] + b * y_[i + 1] + ((a * a * a - a) * m_[i] + (b * b * b - b) * m_[i + 1]) * h * h / T(6);
    slope = (y_[i + 1] - y_[i]) / h + ((T(1) - T(3) * a * a) * m_[i] + (T(3) * b * b - T(1)) * m_[i + 1]) * h / T(6);
    curvature = a * m_[i] + b * m_[i + 1];
  }

 private:
  std::vector<T> t_, y_, m_;
};

enum class ReferenceKind { spiral, hover, circle, lemniscate, sampled, external };

inline const char* to_string(ReferenceKind k) {
  switch (k) {
    case ReferenceKind::spiral: return "spiral";
    case ReferenceKind::hover: return "hover";
    case ReferenceKind::circle: return "circle";
    case ReferenceKind::lemniscate: return "lemniscate";
    case ReferenceKind::sampled: return "sampled";
    case ReferenceKind::external: return "external";
  }
  return "?";
}

/// Samples of the `sampled` kind: natural cubic splines through x, y, z (and yaw). Built once at
/// set-up (allocates); a Reference points to it, so the Reference itself stays plain data.
template <class T> struct SampledTrajectory {
  CubicSpline<T> x, y, z, yaw;

  /// Times strictly increasing, one x, y, z (and optionally yaw) per time. Returns a failed
  /// Check naming the problem.
  Check build(const std::vector<T>& t, const std::vector<T>& xs, const std::vector<T>& ys, const std::vector<T>& zs,
              const std::vector<T>& yaws) {
    Check c;
    for (T v : t)
      if (!detail::finite(v)) { c.fail_text("reference.times must be finite"); return c; }
    for (const auto* arr : {&xs, &ys, &zs, &yaws})
      for (T v : *arr)
        if (!detail::finite(v)) { c.fail_text("reference.positions and reference.yaw_samples must be finite"); return c; }
    if (!x.build(t, xs) || !y.build(t, ys) || !z.build(t, zs)) {
      c.fail_text("reference.times must be strictly increasing with at least 2 samples, one position row per time");
      return c;
    }
    if (!yaws.empty() && !yaw.build(t, yaws)) c.fail_text("reference.yaw_samples must have one value per time");
    return c;
  }
};

/// One description for every reference kind; fields a kind does not use are ignored.
///  spiral:     x = cx + A sin(ωt), y = cy + A cos(ωt), z = cz + v_z t   (docs/theory.md#references defaults)
///  circle:     the spiral with v_z = 0 (constant altitude cz)
///  lemniscate: x = cx + A sin(ωt), y = cy + (A/2) sin(2ωt), z = cz      (figure eight of Gerono)
///  hover:      p = center
///  sampled:    cubic splines through user samples (`samples`, owned by the caller)
///  external:   supplied per step by the caller (FMU input); evaluate() gives the hover point
template <class T> struct Reference {
  ReferenceKind kind = ReferenceKind::spiral;
  T amplitude = T(1);                    // m, A
  T angular_rate = T(1);                 // rad/s, ω
  T climb_rate = T(0.5);                 // m/s, v_z
  Vec3<T> center = Vec3<T>::Zero();      // m
  T yaw = T(0.5);                        // rad, ψ0
  const SampledTrajectory<T>* samples = nullptr;  // the `sampled` kind's data (not owned)

  ReferenceSample<T> evaluate(T t) const {
    ReferenceSample<T> r;
    r.yaw = yaw;
    const T A = amplitude, w = angular_rate;
    switch (kind) {
      case ReferenceKind::spiral:
      case ReferenceKind::circle: {
        const T s = std::sin(w * t), c = std::cos(w * t);
        const T vz = kind == ReferenceKind::spiral ? climb_rate : T(0);
        r.position = center + Vec3<T>(A * s, A * c, vz * t);
        r.velocity = Vec3<T>(A * w * c, -A * w * s, vz);
        r.acceleration = Vec3<T>(-A * w * w * s, -A * w * w * c, T(0));
        break;
      }
      case ReferenceKind::lemniscate: {
        const T s = std::sin(w * t), c = std::cos(w * t), s2 = std::sin(T(2) * w * t), c2 = std::cos(T(2) * w * t);
        r.position = center + Vec3<T>(A * s, T(0.5) * A * s2, T(0));
        r.velocity = Vec3<T>(A * w * c, A * w * c2, T(0));
        r.acceleration = Vec3<T>(-A * w * w * s, T(-2) * A * w * w * s2, T(0));
        break;
      }
      case ReferenceKind::sampled: {
        if (!samples) { r.position = center; break; }
        samples->x.evaluate(t, r.position[0], r.velocity[0], r.acceleration[0]);
        samples->y.evaluate(t, r.position[1], r.velocity[1], r.acceleration[1]);
        samples->z.evaluate(t, r.position[2], r.velocity[2], r.acceleration[2]);
        if (!samples->yaw.empty()) samples->yaw.evaluate(t, r.yaw, r.yaw_rate, r.yaw_acceleration);
        break;
      }
      case ReferenceKind::hover:
      case ReferenceKind::external:
        r.position = center;
        break;
    }
    return r;
  }
};

template <class T> Check validate(const Reference<T>& r, const char* prefix = "reference") {
  using detail::Name;
  Check c;
  detail::require_finite(c, Name(prefix, "amplitude"), r.amplitude);
  detail::require_finite(c, Name(prefix, "angular_rate"), r.angular_rate);
  detail::require_finite(c, Name(prefix, "climb_rate"), r.climb_rate);
  detail::require_each(c, Name(prefix, "center"), r.center, detail::require_finite<T>);
  detail::require_finite(c, Name(prefix, "yaw"), r.yaw);
  if (c.ok && r.kind == ReferenceKind::sampled && (!r.samples || r.samples->x.empty()))
    c.fail_text("reference.kind 'sampled' needs times and positions");
  return c;
}

}  // namespace quadsmc
