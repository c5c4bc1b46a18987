// Streaming metrics of docs/methods.md#metrics (paper Tables 2 and 3, and ours), updated at every integration
// sample inside the time loop, so they do not depend on how many samples are logged.
#pragma once

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "lanes.hpp"
#include "types.hpp"

namespace quadsmc {

template <class T> struct MetricSettings {
  T tol_position = T(0.01);                          // m, settling band for x, y, z
  T tol_yaw = T(0.01);                               // rad, settling band for ψ
  T error_window_start = T(0);                       // s, RMSE / IAE / ITAE window
  T error_window_end = std::numeric_limits<T>::infinity();
  T variation_window_start = T(1);                   // s, control total variation (chattering index)
  T variation_window_end = T(5);
  T chatter_frequency = T(20);                       // Hz, f_c of the high-frequency share (docs/methods.md#chattering-metrics)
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
  detail::require_positive(c, Name(prefix, "chatter_frequency"), m.chatter_frequency);
  return c;
}

/// Final figures. Channels are (x, y, z, ψ); inputs are (U1, U2, U3, U4).
/// A figure whose window holds no sample (e.g. the disturbance error of a run without
/// disturbance) is NaN by definition: "not applicable", not a numerical failure.
template <class T> struct Metrics {
  Vec4<T> settling_time = Vec4<T>::Zero();          // s, inf if never settled before the disturbance
  Vec4<T> max_disturbance_error = Vec4<T>::Zero();  // m / rad over [t_on, T]
  Vec4<T> mean_disturbance_error = Vec4<T>::Zero(); // m / rad, signed mean over [t_on, T]: the steady offset
  Vec4<T> rmse = Vec4<T>::Zero(), iae = Vec4<T>::Zero(), itae = Vec4<T>::Zero();  // over the error window
  Vec4<T> control_variation = Vec4<T>::Zero();      // Σ|u_{k+1} − u_k| over the variation window
  Vec4<T> peak_abs_U = Vec4<T>::Zero();             // over the whole run
  T peak_rotor_speed = T(0);          // rad/s
  long long saturated_steps = 0;      // samples where the rotor speeds were clipped
  long long tilt_limited_steps = 0;   // samples where the tilt limit was active
  // Chattering (docs/methods.md#chattering-metrics), over the variation window:
  Vec3<T> high_frequency_share = Vec3<T>::Zero();  // of U2, U3, U4's power above chatter_frequency
  T rotor_command_variation = T(0);   // rad/s per s: Σ over rotors of |Δω_cmd|, per second of window
  T saturation_share = T(0);          // saturated_steps over all samples
  // Estimation error (docs/theory.md#kalman-filter), RMS per axis over the estimates the controller was fed
  // (one per IMU tick that reached a control update); 0 on the true state:
  Vec3<T> estimation_rms_position = Vec3<T>::Zero();  // m
  Vec3<T> estimation_rms_velocity = Vec3<T>::Zero();  // m/s
  Vec3<T> estimation_rms_attitude = Vec3<T>::Zero();  // rad, of the rotation vector of q_true⁻¹ ⊗ q_est
};

namespace detail {
/// Sample counters: exact integers for one vehicle, one count per lane (exact doubles) for a pack.
template <class T> using Count = std::conditional_t<lanes::width<T> == 1, long long, T>;
inline void count_if(long long& c, bool m) { c += m ? 1 : 0; }
// A sample instant k·dt as the double nearest its decimal value (0.5186 s, not 0.5186000000000001
// s): rounded to the nanosecond, far below any step of 1 µs or more; a float, or a finer step, as is.
template <class T, class K> T sample_instant(K k, T dt) {
  const T t = T(k) * dt;
  if constexpr (std::is_same_v<T, double>) {
    if (dt >= 1e-6 && std::abs(t) < 1e9) return std::round(t * 1e9) / 1e9;
  }
  return t;
}
template <class T, class M> void count_if(T& c, M m) { c += lanes::one_if<T>(m); }
inline void assign_if(long long& dst, bool m, long long v) { if (m) dst = v; }
template <class T, class M> void assign_if(T& dst, M m, T v) { dst = lanes::select<T>(m, v, dst); }
}  // namespace detail

template <class T> class MetricsAccumulator {
  using M = lanes::Mask<T>;
  using Count = detail::Count<T>;

 public:
  MetricsAccumulator(const MetricSettings<T>& s, T t_on, T dt) : s_(s), t_on_(t_on), dt_(dt) {
    // second-order Butterworth high-pass at f_c, bilinear transform at the sample period dt
    const T K = lanes::tan(T(3.14159265358979323846) * s.chatter_frequency * dt), r2 = T(1.4142135623730951);
    const T norm = T(1) / (T(1) + r2 * K + K * K);
    hp_b0_ = norm;
    hp_a1_ = T(2) * (K * K - T(1)) * norm;
    hp_a2_ = (T(1) - r2 * K + K * K) * norm;
  }

  /// The chattering figures' inputs at one sample of the variation window: the attitude
  /// command (U2, U3, U4) and the rotor-speed command (docs/methods.md#chattering-metrics).
  void add_command(T t, const Vec4<T>& U, const Vec4<T>& omega_command, M active = M(true)) {
    const M in = active && t >= s_.variation_window_start && t <= s_.variation_window_end;
    if (!lanes::any(in)) return;
    const M first = in && !has_cmd_;
    for (int i = 0; i < 3; ++i) {
      const T u = U[1 + i];
      // first sample: the filter starts at rest on it, so the level itself is not "high frequency"
      hp_x1_[i] = lanes::select<T>(first, u, hp_x1_[i]), hp_x2_[i] = lanes::select<T>(first, u, hp_x2_[i]);
      u0_[i] = lanes::select<T>(first, u, u0_[i]);
      const T y = hp_b0_ * (u - T(2) * hp_x1_[i] + hp_x2_[i]) - hp_a1_ * hp_y1_[i] - hp_a2_ * hp_y2_[i];
      hp_x2_[i] = lanes::select<T>(in, hp_x1_[i], hp_x2_[i]), hp_x1_[i] = lanes::select<T>(in, u, hp_x1_[i]);
      hp_y2_[i] = lanes::select<T>(in, hp_y1_[i], hp_y2_[i]), hp_y1_[i] = lanes::select<T>(in, y, hp_y1_[i]);
      const T du = u - u0_[i];
      hp_energy_[i] += lanes::select<T>(in, y * y, T(0));
      cmd_sum_[i] += lanes::select<T>(in, du, T(0));
      cmd_sq_[i] += lanes::select<T>(in, du * du, T(0));
    }
    for (int i = 0; i < 4; ++i) {
      rotor_tv_ += lanes::select<T>(in && has_cmd_, lanes::abs(omega_command[i] - prev_omega_cmd_[i]), T(0));
      prev_omega_cmd_[i] = lanes::select<T>(in, omega_command[i], prev_omega_cmd_[i]);
    }
    detail::count_if(cmd_samples_, in);
    has_cmd_ = has_cmd_ || in;
  }

  /// The estimation error at an IMU tick: position, velocity and attitude (rotation vector).
  void add_estimate(const Vec3<T>& ep, const Vec3<T>& ev, const Vec3<T>& ea, M active = M(true)) {
    for (int i = 0; i < 3; ++i) {
      est_sq_[i] += lanes::select<T>(active, ep[i] * ep[i], T(0));
      est_sq_[3 + i] += lanes::select<T>(active, ev[i] * ev[i], T(0));
      est_sq_[6 + i] += lanes::select<T>(active, ea[i] * ea[i], T(0));
    }
    detail::count_if(est_samples_, active);
  }

  /// One sample: time, tracking error (ex, ey, ez, eψ), applied U, rotor speeds, flags.
  /// `active` leaves out the lanes of a pack whose run has stopped (always true for one vehicle).
  void add(T t, const Vec4<T>& e, const Vec4<T>& U, const Vec4<T>& omega, M saturated, M tilt_limited, M active = M(true)) {
    Vec4<T> ae;
    for (int i = 0; i < 4; ++i) ae[i] = lanes::abs(e[i]);
    const M before = active && t < t_on_, after = active && !(t < t_on_);
    if (lanes::any(before)) {
      for (int i = 0; i < 4; ++i) {
        const T tol = i < 3 ? s_.tol_position : s_.tol_yaw;
        detail::assign_if(last_violation_[i], before && ae[i] > tol, samples_before_on_);
      }
      detail::count_if(samples_before_on_, before);
    }
    if (lanes::any(after)) {
      any_after_on_ = any_after_on_ || after;
      detail::count_if(samples_after_on_, after);
      for (int i = 0; i < 4; ++i) {
        max_dist_[i] = lanes::select<T>(after, lanes::max(max_dist_[i], ae[i]), max_dist_[i]);
        sum_dist_[i] = lanes::select<T>(after, sum_dist_[i] + e[i], sum_dist_[i]);
      }
    }
    const M in_error = active && t >= s_.error_window_start && t <= s_.error_window_end;
    if (lanes::any(in_error)) {
      detail::count_if(error_samples_, in_error);
      for (int i = 0; i < 4; ++i) {  // adding an exact 0 leaves a sum of non-negative terms unchanged
        sq_[i] += lanes::select<T>(in_error, ae[i] * ae[i], T(0));
        iae_[i] += lanes::select<T>(in_error, ae[i] * dt_, T(0));
        itae_[i] += lanes::select<T>(in_error, ae[i] * (t * dt_), T(0));
      }
    }
    const M in_variation = active && t >= s_.variation_window_start && t <= s_.variation_window_end;
    if (lanes::any(in_variation)) {
      const M has_previous = in_variation && has_prev_U_;
      for (int i = 0; i < 4; ++i) {
        tv_[i] += lanes::select<T>(has_previous, lanes::abs(U[i] - prev_U_[i]), T(0));
        prev_U_[i] = lanes::select<T>(in_variation, U[i], prev_U_[i]);
      }
      has_prev_U_ = has_prev_U_ || in_variation;
    }
    for (int i = 0; i < 4; ++i) peak_U_[i] = lanes::select<T>(active, lanes::max(peak_U_[i], lanes::abs(U[i])), peak_U_[i]);
    const T omega_max = lanes::max(lanes::max(omega[0], omega[1]), lanes::max(omega[2], omega[3]));
    peak_omega_ = lanes::select<T>(active, lanes::max(peak_omega_, omega_max), peak_omega_);
    detail::count_if(saturated_, active && saturated);
    detail::count_if(tilt_, active && tilt_limited);
    detail::count_if(samples_, active);
  }

  /// The final figures (one vehicle; a pack hands each lane to lane() first).
  Metrics<T> result() const {
    static_assert(lanes::width<T> == 1, "result() is per vehicle: use lane(j).result() on a pack");
    const T nan = std::numeric_limits<T>::quiet_NaN(), inf = std::numeric_limits<T>::infinity();
    Metrics<T> m;
    for (int i = 0; i < 4; ++i) {
      // Smallest t with |e(τ)| ≤ tol for every sample τ in [t, t_on) (docs/methods.md#metrics).
      if (samples_before_on_ == 0) m.settling_time[i] = nan;
      else if (last_violation_[i] < 0) m.settling_time[i] = T(0);
      else if (last_violation_[i] == samples_before_on_ - 1) m.settling_time[i] = inf;
      else m.settling_time[i] = detail::sample_instant(last_violation_[i] + 1, dt_);
    }
    m.max_disturbance_error = any_after_on_ ? max_dist_ : Vec4<T>::Constant(nan);
    m.mean_disturbance_error = any_after_on_ ? Vec4<T>(sum_dist_ / T(samples_after_on_)) : Vec4<T>::Constant(nan);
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
    for (int i = 0; i < 3; ++i) {
      const T n = T(cmd_samples_);
      const T var = cmd_samples_ > 0 ? cmd_sq_[i] - cmd_sum_[i] * cmd_sum_[i] / n : T(0);
      // a constant command has no power to share: 0 high-frequency share, not 0/0
      m.high_frequency_share[i] = cmd_samples_ == 0 ? nan : (var > T(0) ? std::min(T(1), hp_energy_[i] / var) : T(0));
    }
    m.rotor_command_variation = cmd_samples_ > 1 ? rotor_tv_ / (T(cmd_samples_ - 1) * dt_) : nan;
    m.saturation_share = samples_ > 0 ? T(saturated_) / T(samples_) : nan;
    for (int i = 0; i < 3; ++i) {  // a controller fed the true state has no estimation error: 0
      const T n = est_samples_ > 0 ? T(est_samples_) : T(1);
      m.estimation_rms_position[i] = std::sqrt(est_sq_[i] / n);
      m.estimation_rms_velocity[i] = std::sqrt(est_sq_[3 + i] / n);
      m.estimation_rms_attitude[i] = std::sqrt(est_sq_[6 + i] / n);
    }
    return m;
  }

  /// Lane j of a pack's accumulator as one vehicle's accumulator.
  MetricsAccumulator<lanes::ScalarOf<T>> lane(int j) const {
    using S = lanes::ScalarOf<T>;
    MetricSettings<S> settings{lanes::lane(s_.tol_position, j),           lanes::lane(s_.tol_yaw, j),
                               lanes::lane(s_.error_window_start, j),     lanes::lane(s_.error_window_end, j),
                               lanes::lane(s_.variation_window_start, j), lanes::lane(s_.variation_window_end, j),
                               lanes::lane(s_.chatter_frequency, j)};
    MetricsAccumulator<S> a(settings, lanes::lane(t_on_, j), lanes::lane(dt_, j));
    const auto count = [j](const Count& c) { return static_cast<long long>(lanes::lane(c, j)); };
    a.samples_before_on_ = count(samples_before_on_);
    a.samples_after_on_ = count(samples_after_on_);
    a.error_samples_ = count(error_samples_);
    a.saturated_ = count(saturated_);
    a.tilt_ = count(tilt_);
    a.samples_ = count(samples_);
    a.cmd_samples_ = count(cmd_samples_);
    a.est_samples_ = count(est_samples_);
    a.has_cmd_ = lanes::lane(has_cmd_, j);
    a.rotor_tv_ = lanes::lane(rotor_tv_, j);
    for (int i = 0; i < 3; ++i) {
      a.hp_energy_[i] = lanes::lane(hp_energy_[i], j), a.cmd_sum_[i] = lanes::lane(cmd_sum_[i], j);
      a.cmd_sq_[i] = lanes::lane(cmd_sq_[i], j);
    }
    for (int i = 0; i < 9; ++i) a.est_sq_[i] = lanes::lane(est_sq_[i], j);
    for (int i = 0; i < 4; ++i) {
      a.last_violation_[i] = count(last_violation_[i]);
      a.max_dist_[i] = lanes::lane(max_dist_[i], j);
      a.sum_dist_[i] = lanes::lane(sum_dist_[i], j);
      a.sq_[i] = lanes::lane(sq_[i], j);
      a.iae_[i] = lanes::lane(iae_[i], j);
      a.itae_[i] = lanes::lane(itae_[i], j);
      a.tv_[i] = lanes::lane(tv_[i], j);
      a.prev_U_[i] = lanes::lane(prev_U_[i], j);
      a.peak_U_[i] = lanes::lane(peak_U_[i], j);
    }
    a.any_after_on_ = lanes::lane(any_after_on_, j);
    a.has_prev_U_ = lanes::lane(has_prev_U_, j);
    a.peak_omega_ = lanes::lane(peak_omega_, j);
    return a;
  }

 private:
  template <class> friend class MetricsAccumulator;
  MetricSettings<T> s_;
  T t_on_, dt_;
  Count samples_before_on_ = 0, samples_after_on_ = 0, error_samples_ = 0, saturated_ = 0, tilt_ = 0;
  Count last_violation_[4] = {-1, -1, -1, -1};
  M any_after_on_ = false, has_prev_U_ = false;
  Vec4<T> max_dist_ = Vec4<T>::Zero(), sum_dist_ = Vec4<T>::Zero(), sq_ = Vec4<T>::Zero(), iae_ = Vec4<T>::Zero(), itae_ = Vec4<T>::Zero();
  Vec4<T> tv_ = Vec4<T>::Zero(), prev_U_ = Vec4<T>::Zero(), peak_U_ = Vec4<T>::Zero();
  T peak_omega_ = T(0);
  // chattering and estimation (add_command, add_estimate)
  Count samples_ = 0, cmd_samples_ = 0, est_samples_ = 0;
  M has_cmd_ = false;
  T hp_b0_ = T(1), hp_a1_ = T(0), hp_a2_ = T(0), rotor_tv_ = T(0);
  Vec3<T> hp_x1_ = Vec3<T>::Zero(), hp_x2_ = Vec3<T>::Zero(), hp_y1_ = Vec3<T>::Zero(), hp_y2_ = Vec3<T>::Zero();
  Vec3<T> u0_ = Vec3<T>::Zero(), hp_energy_ = Vec3<T>::Zero(), cmd_sum_ = Vec3<T>::Zero(), cmd_sq_ = Vec3<T>::Zero();
  Vec4<T> prev_omega_cmd_ = Vec4<T>::Zero();
  T est_sq_[9] = {T(0), T(0), T(0), T(0), T(0), T(0), T(0), T(0), T(0)};
};

}  // namespace quadsmc
