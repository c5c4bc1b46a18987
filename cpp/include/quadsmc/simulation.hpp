// Fixed-step RK4 closed-loop simulation of SPEC §8 with early stop on divergence.
#pragma once

#include "actuators.hpp"
#include "controller.hpp"
#include "disturbance.hpp"
#include "metrics.hpp"
#include "plant.hpp"
#include "reference.hpp"

namespace quadsmc {

/// Bounds beyond which a run is declared diverged (SPEC §8: "leaves sane bounds").
template <class T> struct DivergenceBounds {
  T max_position = T(1e3);   // m, any axis
  T max_speed = T(1e3);      // m/s, any axis
  T max_tilt = T(1.5);       // rad, |φ| and |θ|; the rigid-body Euler map is singular at π/2
  T max_rate = T(1e3);       // rad/s, any rate state
};

/// One complete simulation problem: vehicle, plant, actuators, reference, disturbance, timing.
template <class T> struct Scenario {
  QuadParams<T> vehicle;
  PlantModel plant = PlantModel::paper;
  ActuatorParams<T> actuators;
  Reference<T> reference;
  DisturbanceParams<T> disturbance;
  T dt = T(1e-4);            // s, integration step
  T duration = T(10);        // s
  int control_every = 1;     // controller runs every n-th integration step
  Vec12<T> initial_state = Vec12<T>::Zero();
  MetricSettings<T> metrics;
  DivergenceBounds<T> bounds;

  /// Number of integration steps, round(duration / dt).
  long long steps() const { return static_cast<long long>(std::llround(static_cast<double>(duration) / static_cast<double>(dt))); }
};

template <class T> Check validate(const Scenario<T>& s) {
  Check c = validate(s.vehicle);
  if (!c) return c;
  if (!(c = validate(s.actuators))) return c;
  if (!(c = validate(s.reference))) return c;
  if (!(c = validate(s.disturbance))) return c;
  if (!(c = validate(s.metrics))) return c;
  detail::require_positive(c, "dt", s.dt);
  if (c.ok && !(detail::finite(s.duration) && s.duration >= s.dt))
    c.fail("duration", "finite and >= dt", static_cast<double>(s.duration));
  if (c.ok && !(static_cast<double>(s.duration) / static_cast<double>(s.dt) <= 2e9))
    c.fail("duration", "at most 2e9 steps of dt", static_cast<double>(s.duration));
  if (c.ok && s.control_every < 1) c.fail("control_every", "an integer >= 1", s.control_every);
  if (c.ok && !s.initial_state.allFinite()) c.fail_text("initial_state must be 12 finite numbers");
  detail::require_positive(c, "bounds.max_position", s.bounds.max_position);
  detail::require_positive(c, "bounds.max_speed", s.bounds.max_speed);
  detail::require_positive(c, "bounds.max_rate", s.bounds.max_rate);
  if (c.ok && !(s.bounds.max_tilt > T(0) && s.bounds.max_tilt < T(1.5708)))
    c.fail("bounds.max_tilt", "in (0, pi/2) rad", static_cast<double>(s.bounds.max_tilt));
  return c;
}

enum class SimStatus { ok, diverged };

/// Why a run stopped early (SimStatus::diverged), for the message.
enum class DivergenceReason { none, non_finite, position, speed, tilt, rate, controller };

inline const char* to_string(DivergenceReason r) {
  switch (r) {
    case DivergenceReason::none: return "";
    case DivergenceReason::non_finite: return "state is no longer finite";
    case DivergenceReason::position: return "position left bounds.max_position";
    case DivergenceReason::speed: return "speed left bounds.max_speed";
    case DivergenceReason::tilt: return "roll or pitch left bounds.max_tilt (Euler singularity near pi/2)";
    case DivergenceReason::rate: return "an angular rate left bounds.max_rate";
    case DivergenceReason::controller: return "controller received a non-finite input";
  }
  return "";
}

/// What one logged sample holds (SPEC §10 Result).
template <class T> struct LogSample {
  T t;
  const Vec12<T>* state;                 // as integrated (body rates for rigid_body)
  const ReferenceSample<T>* reference;
  Vec4<T> error;                         // (ex, ey, ez, eψ) = actual − reference, eψ wrapped
  const Vec4<T>* U;                      // applied to the plant at t
  const Vec4<T>* omega;                  // rotor speeds at t, rad/s
  const ControlOutput<T>* control;       // the latest control update
};

template <class T> struct SimOutcome {
  SimStatus status = SimStatus::ok;
  DivergenceReason reason = DivergenceReason::none;
  T stop_time = T(0);               // time of the last valid sample
  long long samples = 0;            // integration samples visited, t = 0 included
  Metrics<T> metrics;
};

/// A sink that ignores every sample, for runs that only need the metrics.
struct NoLog {
  template <class S> void operator()(const S&) {}
};

namespace detail {
template <class T> DivergenceReason check_state(const Vec12<T>& x, const DivergenceBounds<T>& b) {
  if (!x.allFinite()) return DivergenceReason::non_finite;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(x[i]) > b.max_position) return DivergenceReason::position;
    if (std::abs(x[6 + i]) > b.max_speed) return DivergenceReason::speed;
    if (std::abs(x[9 + i]) > b.max_rate) return DivergenceReason::rate;
  }
  if (std::abs(x[idx::phi]) > b.max_tilt || std::abs(x[idx::theta]) > b.max_tilt) return DivergenceReason::tilt;
  return DivergenceReason::none;
}
}  // namespace detail

/// Runs `scenario` with `controller` (reset first). The controller runs every
/// `control_every` steps with controls held over each RK4 step; `sink` receives every
/// `log_every`-th sample (t = 0 included); metrics use every sample. The set-up must have
/// passed validate(scenario) and controller.validate(). No allocation inside the loop.
template <class T, class Sink>
SimOutcome<T> simulate(const Scenario<T>& sc, Controller<T>& controller, Sink&& sink, long long log_every = 1) {
  const QuadParams<T>& p = sc.vehicle;
  const ActuatorParams<T>& act = sc.actuators;
  const bool rotors = act.model == ActuatorModel::rotors;
  const T dt = sc.dt;
  const long long n_steps = sc.steps();
  const T t_on = sc.disturbance.enabled ? sc.disturbance.t_on : std::numeric_limits<T>::infinity();
  const T control_dt = dt * T(sc.control_every);
  const T lag = act.motor_time_constant;
  // With a lag, ω(τ) = ω_target + (ω_k − ω_target) e^{−τ/τ_m} exactly over a step (target held).
  const T decay_half = rotors && lag > T(0) ? std::exp(-(dt / T(2)) / lag) : T(0);
  const T decay_full = decay_half * decay_half;

  controller.reset();
  SimOutcome<T> out;
  MetricsAccumulator<T> acc(sc.metrics, t_on, dt);
  Vec12<T> x = sc.initial_state;
  ControlOutput<T> ctl;
  ReferenceSample<T> ref;
  Vec4<T> omega = Vec4<T>::Constant(rotors ? p.hover_rotor_speed() : T(0));  // actual rotor speeds
  Vec4<T> omega_target = omega, U_plant = Vec4<T>::Zero();
  T Omega_r_prev = omega_r(omega);
  bool saturated = false;

  for (long long k = 0;; ++k) {
    const T t = T(k) * dt;  // n·dt, not accumulated, so long runs do not drift
    ref = sc.reference.evaluate(t);
    if (k % sc.control_every == 0) {
      const Vec12<T> xe = [&] {
        Vec12<T> v = x;
        v.template segment<3>(9) = euler_rates_of(x, sc.plant);
        return v;
      }();
      if (controller.update(xe, ref, Omega_r_prev, control_dt, ctl) != ControlStatus::ok) {
        out.status = SimStatus::diverged;
        out.reason = DivergenceReason::controller;
        break;
      }
      if (rotors) {
        omega_target = rotor_targets(ctl.U, p, act, saturated);
        if (!(lag > T(0))) omega = omega_target;
      } else {
        omega = mix(ctl.U, p, &saturated);
        omega_target = omega;
      }
      Omega_r_prev = omega_r(omega);
    }
    U_plant = rotors ? unmix(omega, p) : ctl.U;

    // Log and measure the sample at t (state, reference, the U applied from t on).
    Vec4<T> e;
    e.template head<3>() = x.template head<3>() - ref.position;
    e[3] = detail::wrap_angle(x[idx::psi] - ref.yaw);
    acc.add(t, e, U_plant, omega, saturated, ctl.tilt_limited);
    if (k % log_every == 0) sink(LogSample<T>{t, &x, &ref, e, &U_plant, &omega, &ctl});
    out.stop_time = t;
    out.samples = k + 1;
    if (k == n_steps) break;

    // RK4 over [t, t + dt] with the disturbance sample and the command held (SPEC §8).
    const Vec6<T> d = sc.disturbance.evaluate(t);
    Vec12<T> k1, k2, k3, k4;
    if (rotors && lag > T(0)) {
      const Vec4<T> w_mid = omega_target + (omega - omega_target) * decay_half;
      const Vec4<T> w_end = omega_target + (omega - omega_target) * decay_full;
      const Vec4<T> U_mid = unmix(w_mid, p), U_end = unmix(w_end, p);
      k1 = plant_derivative(x, U_plant, omega_r(omega), d, p, sc.plant);
      k2 = plant_derivative<T>(x + (dt / T(2)) * k1, U_mid, omega_r(w_mid), d, p, sc.plant);
      k3 = plant_derivative<T>(x + (dt / T(2)) * k2, U_mid, omega_r(w_mid), d, p, sc.plant);
      k4 = plant_derivative<T>(x + dt * k3, U_end, omega_r(w_end), d, p, sc.plant);
      omega = w_end;
    } else {
      const T Wr = omega_r(omega);
      k1 = plant_derivative(x, U_plant, Wr, d, p, sc.plant);
      k2 = plant_derivative<T>(x + (dt / T(2)) * k1, U_plant, Wr, d, p, sc.plant);
      k3 = plant_derivative<T>(x + (dt / T(2)) * k2, U_plant, Wr, d, p, sc.plant);
      k4 = plant_derivative<T>(x + dt * k3, U_plant, Wr, d, p, sc.plant);
    }
    const Vec12<T> x_next = x + (dt / T(6)) * (k1 + T(2) * k2 + T(2) * k3 + k4);
    const DivergenceReason why = detail::check_state(x_next, sc.bounds);
    if (why != DivergenceReason::none) {
      out.status = SimStatus::diverged;
      out.reason = why;
      break;  // x keeps the last valid state; nothing non-finite reaches the log
    }
    x = x_next;
  }
  out.metrics = acc.result();
  return out;
}

}  // namespace quadsmc
