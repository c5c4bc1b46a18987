// Fixed-step RK4 closed-loop simulation of docs/theory.md §8 with early stop on divergence.
#pragma once

#include "actuators.hpp"
#include "controller.hpp"
#include "disturbance.hpp"
#include "metrics.hpp"
#include "plant.hpp"
#include "reference.hpp"
#include "wind.hpp"

namespace quadsmc {

/// Bounds beyond which a run is declared diverged (docs/theory.md §8: "leaves sane bounds").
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
  WindField wind;            // the air's velocity, acting through the vehicle's air drag (§3.5, §4.2)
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
  if (!(c = validate(s.wind))) return c;
  if (!(c = validate(s.metrics))) return c;
  detail::require_positive(c, "dt", s.dt);
  if (c.ok && !(detail::finite(s.duration) && s.duration >= s.dt))
    c.fail("duration", "finite and >= dt", static_cast<double>(s.duration));
  if (c.ok && !(static_cast<double>(s.duration) / static_cast<double>(s.dt) <= 2e9))
    c.fail("duration", "at most 2e9 * dt (s), 2e9 steps", static_cast<double>(s.duration));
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
    case DivergenceReason::controller: return "the controller's input or command is no longer finite";
  }
  return "";
}

/// What one logged sample holds (the rows of Python's Result).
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

// The steps of one closed-loop sample (docs/theory.md §8), shared by ClosedLoop (one vehicle) and
// BatchLoop (a pack of vehicles, batch.hpp), so that both engines run the same formulas.

/// Per lane: the state left the bounds or is no longer finite (check_state tells which).
template <class T> lanes::Mask<T> leaves_bounds(const Vec12<T>& x, const DivergenceBounds<T>& b) {
  lanes::Mask<T> bad = !detail::all_finite(x);
  for (int i = 0; i < 3; ++i)
    bad = bad || lanes::abs(x[i]) > b.max_position || lanes::abs(x[6 + i]) > b.max_speed || lanes::abs(x[9 + i]) > b.max_rate;
  return bad || lanes::abs(x[idx::phi]) > b.max_tilt || lanes::abs(x[idx::theta]) > b.max_tilt;
}

/// A new command to rotor speeds (docs/theory.md §3.4): `rotors` mixes with the controller's
/// model (`mixer`: the flight controller knows only its nominal thrust and drag coefficients)
/// and clips, and jumps to the target unless the motors lag; `ideal` mixes with the plant's own
/// coefficients `f` only to report the speeds (the plant receives U exactly).
template <class T>
void command_rotors(const Vec4<T>& U, const VehicleFactors<T>& f, const VehicleFactors<T>& mixer, const ActuatorParams<T>& a,
                    bool lagged, Vec4<T>& omega, Vec4<T>& omega_target, lanes::Mask<T>& saturated) {
  if (a.model == ActuatorModel::rotors) {
    omega_target = rotor_targets(U, mixer, a, saturated);
    if (!lagged) omega = omega_target;
  } else {
    omega = mix(U, f, &saturated);
    omega_target = omega;
  }
}

/// The input the plant receives: the rotors' thrusts and torques, or the command itself (`ideal`).
template <class T> Vec4<T> plant_input(const Vec4<T>& U, const Vec4<T>& omega, const QuadParams<T>& p, ActuatorModel m) {
  return m == ActuatorModel::rotors ? unmix(omega, p) : U;
}

/// (ex, ey, ez, eψ) = actual − reference, eψ wrapped to [−π, π).
template <class T> Vec4<T> tracking_error(const Vec12<T>& x, const ReferenceSample<T>& ref) {
  Vec4<T> e;
  e.template head<3>() = x.template head<3>() - ref.position;
  e[3] = detail::wrap_angle(x[idx::psi] - ref.yaw);
  return e;
}

/// One RK4 step over [t, t + dt] with the command and the disturbance held (docs/theory.md §8).
/// With lagged motors, ω(τ) = ω_target + (ω_k − ω_target) e^{−τ/τ_m}, exact for a held target;
/// U and Ω_r follow ω through the RK4 stages and `omega` moves to its value at t + dt.
template <class T>
Vec12<T> step_plant(const Vec12<T>& x, const Vec4<T>& U_plant, Vec4<T>& omega, const Vec4<T>& omega_target, const Vec6<T>& d,
                    const QuadParams<T>& p, const VehicleFactors<T>& f, PlantModel plant, bool lagged, T tau, T dt,
                    const Vec3<T>& air = Vec3<T>::Zero()) {
  if (!lagged) return rk4_step(x, U_plant, omega_r(omega), d, f, plant, dt, air);
  const T decay_half = lanes::exp(-(dt / T(2)) / tau), decay_full = decay_half * decay_half;
  const Vec4<T> w_mid = omega_target + (omega - omega_target) * decay_half;
  const Vec4<T> w_end = omega_target + (omega - omega_target) * decay_full;
  const Vec4<T> U_mid = unmix(w_mid, p), U_end = unmix(w_end, p);
  const T W0 = omega_r(omega);
  omega = w_end;
  return rk4_stages(x, U_plant, W0, U_mid, omega_r(w_mid), U_end, omega_r(w_end), d, f, plant, dt, air);
}

/// The closed loop of docs/theory.md §8 as a stepping object: plant state, actuator state, controller and
/// metrics, all plain data (copying it copies a snapshot, which the FMUs use for get/set state).
/// Each sample k (t = k dt) is first `sample()`d — reference, control when due, applied input,
/// metrics — then `advance()`d by one RK4 step with the command and the disturbance held.
/// The set-up must have passed validate(scenario) and controller.validate(). No allocation.
/// `Ctl` is the dual-loop Controller, or any class with its reset(), update() and model_factors()
/// (a user's own controller: the bindings run a Python one through it).
template <class T, class Ctl = Controller<T>> class ClosedLoop {
 public:
  ClosedLoop() = default;
  ClosedLoop(const Scenario<T>& sc, const Ctl& controller)
      : sc_(sc), factors_(sc.vehicle), controller_(controller), acc_(sc.metrics, t_on(sc), sc.dt), wind_(sc.wind) {
    reset();
  }

  /// Back to t = 0: initial state, rotors at hover speed (`rotors`) or at rest, controller and
  /// metrics restarted.
  void reset() {
    const bool rotors = sc_.actuators.model == ActuatorModel::rotors;
    controller_.reset();
    acc_ = MetricsAccumulator<T>(sc_.metrics, t_on(sc_), sc_.dt);
    x_ = sc_.initial_state;
    omega_ = Vec4<T>::Constant(rotors ? sc_.vehicle.hover_rotor_speed() : T(0));
    omega_target_ = omega_;
    U_plant_ = Vec4<T>::Zero();
    Omega_r_prev_ = omega_r(omega_);
    saturated_ = false;
    k_ = 0;
    status_ = SimStatus::ok;
    reason_ = DivergenceReason::none;
    ctl_ = ControlOutput<T>{};
    ref_ = ReferenceSample<T>{};
    noise_ = DisturbanceCache<T>{};
    error_.setZero();
    wind_.reset();
  }

  /// Evaluates sample k: the reference (or `external` when given), the controller when due,
  /// the input applied from t on, the tracking error and the metrics. Returns false if the
  /// controller refused its input (the run is then diverged).
  bool sample(const ReferenceSample<T>* external = nullptr) {
    const Scenario<T>& sc = sc_;
    const QuadParams<T>& p = sc.vehicle;
    const T t = time();
    ref_ = external ? *external : sc.reference.evaluate(t);
    if (k_ % sc.control_every == 0) {
      Vec12<T> xe = x_;
      xe.template segment<3>(9) = euler_rates_of(x_, sc.plant);
      if (controller_.update(xe, ref_, Omega_r_prev_, sc.dt * T(sc.control_every), ctl_) != ControlStatus::ok ||
          !ctl_.U.allFinite()) {
        // Nothing non-finite is ever logged or applied: the run stops here instead.
        status_ = SimStatus::diverged;
        reason_ = DivergenceReason::controller;
        return false;
      }
      command_rotors(ctl_.U, factors_, controller_.model_factors(), sc.actuators, lagged(), omega_, omega_target_, saturated_);
      Omega_r_prev_ = omega_r(omega_);
    }
    U_plant_ = plant_input(ctl_.U, omega_, p, sc.actuators.model);
    if (!omega_.allFinite() || !U_plant_.allFinite()) {  // e.g. a vehicle whose numbers overflow
      status_ = SimStatus::diverged;
      reason_ = DivergenceReason::controller;
      return false;
    }
    error_ = tracking_error(x_, ref_);
    acc_.add(t, error_, U_plant_, omega_, saturated_, ctl_.tilt_limited);
    return true;
  }

  /// One RK4 step over [t, t + dt] with the command and the disturbance (plus `extra_wind`,
  /// m/s²) held (docs/theory.md §8). On divergence the state keeps its last valid value, the status turns
  /// `diverged` and false is returned.
  bool advance(const Vec3<T>& extra_wind = Vec3<T>::Zero()) {
    const Scenario<T>& sc = sc_;
    const QuadParams<T>& p = sc.vehicle;
    Vec6<T> d = noise_.get(sc.disturbance, time());
    d.template head<3>() += extra_wind;
    Vec4<T> omega_next = omega_;
    const Vec3<T> air = wind_.velocity(static_cast<double>(time())).template cast<T>();
    const Vec12<T> x_next = step_plant(x_, U_plant_, omega_next, omega_target_, d, p, factors_, sc.plant, lagged(),
                                       sc.actuators.motor_time_constant, sc.dt, air);
    const DivergenceReason why = detail::check_state(x_next, sc.bounds);
    if (why != DivergenceReason::none) {
      status_ = SimStatus::diverged;
      reason_ = why;
      return false;
    }
    x_ = x_next;
    omega_ = omega_next;
    ++k_;
    if (wind_.active()) wind_.advance(static_cast<double>(sc.dt), x_.template segment<3>(6).template cast<double>(), static_cast<double>(time()));
    return true;
  }

  /// The state a step of `tau` (0 < tau <= dt) from the current sample would reach, with the
  /// command and the disturbance held, leaving the loop where it is: what an FMU reports at a
  /// communication point between two samples.
  Vec12<T> state_after(T tau, const Vec3<T>& extra_wind = Vec3<T>::Zero()) const {
    DisturbanceCache<T> noise = noise_;
    Vec6<T> d = noise.get(sc_.disturbance, time());
    d.template head<3>() += extra_wind;
    Vec4<T> omega = omega_;
    WindState wind = wind_;
    const Vec3<T> air = wind.velocity(static_cast<double>(time())).template cast<T>();
    return step_plant(x_, U_plant_, omega, omega_target_, d, sc_.vehicle, factors_, sc_.plant, lagged(), sc_.actuators.motor_time_constant,
                      tau, air);
  }

  T time() const { return T(k_) * sc_.dt; }  // k·dt, not accumulated, so long runs do not drift
  long long step_index() const { return k_; }
  const Scenario<T>& scenario() const { return sc_; }
  const Ctl& controller() const { return controller_; }
  const Vec12<T>& state() const { return x_; }
  const ReferenceSample<T>& reference() const { return ref_; }
  const Vec4<T>& error() const { return error_; }
  const Vec4<T>& applied_input() const { return U_plant_; }
  const Vec4<T>& rotor_speeds() const { return omega_; }
  const ControlOutput<T>& control() const { return ctl_; }
  SimStatus status() const { return status_; }
  DivergenceReason reason() const { return reason_; }
  Metrics<T> metrics() const { return acc_.result(); }
  LogSample<T> log_sample() const { return LogSample<T>{time(), &x_, &ref_, error_, &U_plant_, &omega_, &ctl_}; }

 private:
  bool lagged() const { return sc_.actuators.model == ActuatorModel::rotors && sc_.actuators.motor_time_constant > T(0); }
  static T t_on(const Scenario<T>& sc) {
    return sc.disturbance.enabled ? sc.disturbance.t_on : std::numeric_limits<T>::infinity();
  }

  Scenario<T> sc_;
  VehicleFactors<T> factors_;  // of sc_.vehicle
  Ctl controller_;
  MetricsAccumulator<T> acc_{MetricSettings<T>{}, T(0), T(1)};
  Vec12<T> x_ = Vec12<T>::Zero();
  Vec4<T> omega_ = Vec4<T>::Zero(), omega_target_ = Vec4<T>::Zero(), U_plant_ = Vec4<T>::Zero(), error_ = Vec4<T>::Zero();
  T Omega_r_prev_ = T(0);
  bool saturated_ = false;
  long long k_ = 0;
  SimStatus status_ = SimStatus::ok;
  DivergenceReason reason_ = DivergenceReason::none;
  ControlOutput<T> ctl_;
  ReferenceSample<T> ref_;
  DisturbanceCache<T> noise_;
  WindState wind_;
};

/// Runs `scenario` with `controller` (which is reset first). The controller runs every
/// `control_every` steps with controls held over each RK4 step; `sink` receives every
/// `log_every`-th sample (t = 0 included); metrics use every sample. The set-up must have
/// passed validate(scenario) and controller.validate(). No allocation inside the loop.
template <class T, class Ctl, class Sink>
SimOutcome<T> simulate(const Scenario<T>& sc, Ctl& controller, Sink&& sink, long long log_every = 1) {
  ClosedLoop<T, Ctl> loop(sc, controller);
  const long long n_steps = sc.steps();
  SimOutcome<T> out;
  for (;;) {
    if (!loop.sample()) break;
    const long long k = loop.step_index();
    if (k % log_every == 0) sink(loop.log_sample());
    out.stop_time = loop.time();
    out.samples = k + 1;
    if (k == n_steps || !loop.advance()) break;
  }
  out.status = loop.status();
  out.reason = loop.reason();
  out.metrics = loop.metrics();
  controller = loop.controller();
  return out;
}

}  // namespace quadsmc
