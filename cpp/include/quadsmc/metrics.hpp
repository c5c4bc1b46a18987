// Streaming metrics of docs/theory.md §9 (paper Tables 2 and 3, and ours), updated at every integration
// sample inside the time loop, so they do not depend on how many samples are logged.
#pragma once

#include "types.hpp"

namespace quadsmc {

template <class T> struct MetricSettings {
  T tol_position = T(0.01);                          // m, settling band for x, y, z
  T tol_yaw = T(0.01);                               // rad, settling band for ψ
  T error_window_start = T(0);                       // s, RMSE / IAE / ITAE window
  T error_window_end = std::numeric_limits<T>::infinity();
  T variation_window_start = T(1);                   // s, control total variation (chattering index)
  T variation_window_end = T(5);
};

template <class T> Check validate(const MetricSettings<T>& m, const char* prefix = "metrics") {
  using detail::Name;
  Check c;
  detail::require_positive(c, Name(prefix, "tol_position"), m.tol_position);
  detail::require_positive(c, Name(prefix, "tol_yaw"), m.tol_yaw);
  detail::require_nonnegative(c, Name(prefix, "error_window_start"), m.error_window_start);
  if (!(m.error_window_end > m.error_window_start))
    c.fail(Name(prefix, "error_window_end"), "> error_window_start (may be inf)", static_cast<double>(m.error_window_end));
  detail::require_nonnegative(c, Name(prefix, "variation_window_start"), m.variation_window_start);
  if (!(m.variation_window_end > m.variation_window_start))
    c.fail(Name(prefix, "variation_window_end"), "> variation_window_start (may be inf)", static_cast<double>(m.variation_window_end));
  return c;
}

/// Final figures. Channels are (x, y, z, ψ); inputs are (U1, U2, U3, U4).
/// A figure whose window holds no sample (e.g. the disturbance error of a run without
/// disturbance) is NaN by definition: "not applicable", not a numerical failure.
template <class T> struct Metrics {
  Vec4<T> settling_time;              // s, inf if never settled before the disturbance
  Vec4<T> max_disturbance_error;      // m / rad over [t_on, T]
  Vec4<T> rmse, iae, itae;            // over the error window
  Vec4<T> control_variation;          // Σ|u_{k+1} − u_k| over the variation window
  Vec4<T> peak_abs_U;                 // over the whole run
  T peak_rotor_speed = T(0);          // rad/s
  long long saturated_steps = 0;      // samples where the rotor speeds were clipped
  long long tilt_limited_steps = 0;   // samples where the tilt limit was active
};

template <class T> class MetricsAccumulator {
 public:
  MetricsAccumulator(const MetricSettings<T>& s, T t_on, T dt) : s_(s), t_on_(t_on), dt_(dt) {}

  /// One sample: time, tracking error (ex, ey, ez, eψ), applied U, rotor speeds, flags.
  void add(T t, const Vec4<T>& e, const Vec4<T>& U, const Vec4<T>& omega, bool saturated, bool tilt_limited) {
    const Vec4<T> ae = e.cwiseAbs();
    if (t < t_on_) {
      for (int i = 0; i < 4; ++i) {
        const T tol = i < 3 ? s_.tol_position : s_.tol_yaw;
        if (ae[i] > tol) last_violation_[i] = samples_before_on_;
      }
      ++samples_before_on_;
    } else {
      any_after_on_ = true;
      max_dist_ = max_dist_.cwiseMax(ae);
    }
    if (t >= s_.error_window_start && t <= s_.error_window_end) {
      ++error_samples_;
      sq_ += ae.cwiseProduct(ae);
      iae_ += ae * dt_;
      itae_ += ae * (t * dt_);
    }
    if (t >= s_.variation_window_start && t <= s_.variation_window_end) {
      if (has_prev_U_) tv_ += (U - prev_U_).cwiseAbs();
      prev_U_ = U;
      has_prev_U_ = true;
    }
    peak_U_ = peak_U_.cwiseMax(U.cwiseAbs());
    peak_omega_ = std::max(peak_omega_, omega.maxCoeff());
    saturated_ += saturated ? 1 : 0;
    tilt_ += tilt_limited ? 1 : 0;
  }

  Metrics<T> result() const {
    const T nan = std::numeric_limits<T>::quiet_NaN(), inf = std::numeric_limits<T>::infinity();
    Metrics<T> m;
    for (int i = 0; i < 4; ++i) {
      // Smallest t with |e(τ)| ≤ tol for every sample τ in [t, t_on) (docs/theory.md §9).
      if (samples_before_on_ == 0) m.settling_time[i] = nan;
      else if (last_violation_[i] < 0) m.settling_time[i] = T(0);
      else if (last_violation_[i] == samples_before_on_ - 1) m.settling_time[i] = inf;
      else m.settling_time[i] = T(last_violation_[i] + 1) * dt_;
    }
    m.max_disturbance_error = any_after_on_ ? max_dist_ : Vec4<T>::Constant(nan);
    if (error_samples_ > 0) {
      m.rmse = (sq_ / T(error_samples_)).cwiseSqrt();
      m.iae = iae_;
      m.itae = itae_;
    } else {
      m.rmse = m.iae = m.itae = Vec4<T>::Constant(nan);
    }
    m.control_variation = has_prev_U_ ? tv_ : Vec4<T>::Constant(nan);
    m.peak_abs_U = peak_U_;
    m.peak_rotor_speed = peak_omega_;
    m.saturated_steps = saturated_;
    m.tilt_limited_steps = tilt_;
    return m;
  }

 private:
  MetricSettings<T> s_;
  T t_on_, dt_;
  long long samples_before_on_ = 0, error_samples_ = 0, saturated_ = 0, tilt_ = 0;
  long long last_violation_[4] = {-1, -1, -1, -1};
  bool any_after_on_ = false, has_prev_U_ = false;
  Vec4<T> max_dist_ = Vec4<T>::Zero(), sq_ = Vec4<T>::Zero(), iae_ = Vec4<T>::Zero(), itae_ = Vec4<T>::Zero();
  Vec4<T> tv_ = Vec4<T>::Zero(), prev_U_ = Vec4<T>::Zero(), peak_U_ = Vec4<T>::Zero();
  T peak_omega_ = T(0);
};

}  // namespace quadsmc
