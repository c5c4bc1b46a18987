// Fixed-step RK4 closed-loop simulation of docs/design.md#simulation with early stop on divergence.
#pragma once

#include "actuators.hpp"
#include "controller.hpp"
#include "disturbance.hpp"
#include "estimator.hpp"
#include "metrics.hpp"
#include "plant.hpp"
#include "reference.hpp"
#include "wind.hpp"

namespace quadsmc {

/// Bounds beyond which a run is declared diverged (docs/design.md#simulation: "leaves sane bounds").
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
  WindField wind;            // the air's velocity, acting through the vehicle's air drag (theory.md#air-drag, theory.md#wind)
  T dt = T(1e-4);            // s, integration step
  T duration = T(10);        // s
  int control_every = 1;     // controller runs every n-th integration step (both loops; see `stack`)
  FlightStack<T> stack;      // loop rates, delay, sensors and estimator (docs/theory.md#flight-loop); default: ideal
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
  // the efficiencies scale the rotors' curves (docs/theory.md#rotor-efficiency): ideal actuators apply U exactly
  const auto& eta = s.vehicle.rotor_efficiency;
  if (s.actuators.model == ActuatorModel::ideal && !(eta[0] == T(1) && eta[1] == T(1) && eta[2] == T(1) && eta[3] == T(1))) {
    c.fail_text("vehicle.rotor_efficiency acts through the rotors: set actuators.model = rotors (ideal actuators apply U exactly)");
    return c;
  }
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
  if (c.ok) c = validate(s.stack, static_cast<double>(s.dt), static_cast<double>(s.duration), s.control_every);
  detail::require_positive(c, "bounds.max_position", s.bounds.max_position);
  detail::require_positive(c, "bounds.max_speed", s.bounds.max_speed);
  detail::require_positive(c, "bounds.max_rate", s.bounds.max_rate);
  if (c.ok && !(s.bounds.max_tilt > T(0) && s.bounds.max_tilt < T(1.5708)))
    c.fail("bounds.max_tilt", "in (0, pi/2) rad", static_cast<double>(s.bounds.max_tilt));
  return c;
}

enum class SimStatus { ok, diverged };

/// Why a run stopped early (SimStatus::diverged), for the message.
enum class DivergenceReason { none, non_finite, position, speed, tilt, rate, controller, estimator_not_finite, estimator_refused };

inline const char* to_string(DivergenceReason r) {
  switch (r) {
    case DivergenceReason::none: return "";
    case DivergenceReason::non_finite: return "state is no longer finite";
    case DivergenceReason::position: return "position left bounds.max_position";
    case DivergenceReason::speed: return "speed left bounds.max_speed";
    case DivergenceReason::tilt: return "roll or pitch left bounds.max_tilt (Euler singularity near pi/2)";
    case DivergenceReason::rate: return "an angular rate left bounds.max_rate";
    case DivergenceReason::controller: return "the controller's input or command is no longer finite";
    case DivergenceReason::estimator_not_finite: return "the estimator's covariance is no longer finite";
    case DivergenceReason::estimator_refused:
      return "the estimator refused every position measurement (innovation beyond stack.estimator.gate) for stack.estimator.max_refused_time";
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
  const Vec12<T>* controller_state;      // what the controller was last fed (true or estimated, Euler rates)
  T nees = std::numeric_limits<T>::quiet_NaN();  // the estimator's NEES at an IMU tick without latency (theory.md#kalman-filter)
  T nis = std::numeric_limits<T>::quiet_NaN();   // the NIS of a position sample fused at this sample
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

// The steps of one closed-loop sample (docs/design.md#simulation), shared by ClosedLoop (one vehicle) and
// BatchLoop (a pack of vehicles, batch.hpp), so that both engines run the same formulas.

/// Per lane: the state left the bounds or is no longer finite (check_state tells which).
template <class T> lanes::Mask<T> leaves_bounds(const Vec12<T>& x, const DivergenceBounds<T>& b) {
  lanes::Mask<T> bad = !detail::all_finite(x);
  for (int i = 0; i < 3; ++i)
    bad = bad || lanes::abs(x[i]) > b.max_position || lanes::abs(x[6 + i]) > b.max_speed || lanes::abs(x[9 + i]) > b.max_rate;
  return bad || lanes::abs(x[idx::phi]) > b.max_tilt || lanes::abs(x[idx::theta]) > b.max_tilt;
}

/// A new command to rotor speeds (docs/theory.md#actuators): `rotors` mixes with the controller's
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

/// One RK4 step over [t, t + dt] with the command and the disturbance held (docs/design.md#simulation).
/// With lagged motors, ω(τ) = ω_target + (ω_k − ω_target) e^{−τ/τ_m}, exact for a held target;
/// U and Ω_r follow ω through the RK4 stages and `omega` moves to its value at t + dt.
template <class T>
Vec12<T> step_plant(const Vec12<T>& x, const Vec4<T>& U_plant, Vec4<T>& omega, const Vec4<T>& omega_target, const Vec6<T>& d,
                    const QuadParams<T>& p, const VehicleFactors<T>& f, PlantModel plant, bool lagged, T tau, T dt,
                    const Vec3<T>& air = Vec3<T>::Zero()) {
  if (!lagged) return rk4_step(x, U_plant, omega_r(omega, p.layout), d, f, plant, dt, air);
  const T decay_half = lanes::exp(-(dt / T(2)) / tau), decay_full = decay_half * decay_half;
  const Vec4<T> w_mid = omega_target + (omega - omega_target) * decay_half;
  const Vec4<T> w_end = omega_target + (omega - omega_target) * decay_full;
  const Vec4<T> U_mid = unmix(w_mid, p), U_end = unmix(w_end, p);
  const T W0 = omega_r(omega, p.layout);
  omega = w_end;
  return rk4_stages(x, U_plant, W0, U_mid, omega_r(w_mid, p.layout), U_end, omega_r(w_end, p.layout), d, f, plant, dt, air);
}

namespace detail {
/// Whether a controller runs its two loops separately (update_position / update_attitude), as the
/// dual-loop Controller does; a user's controller with update() alone runs at the attitude rate.
template <class C, class = void> struct splits_loops : std::false_type {};
template <class C>
struct splits_loops<C, std::void_t<decltype(std::declval<C&>().update_position(std::declval<const Vec12<double>&>(),
                                                                                 std::declval<const ReferenceSample<double>&>(), 0.0,
                                                                                 std::declval<ControlOutput<double>&>()))>>
    : std::true_type {};
/// Whether a controller takes the measured rotor speeds (Controller::measure_rotor_speeds, INDI's
/// motor-speed feedback); a user's controller without it is never given them.
template <class C, class = void> struct measures_rotors : std::false_type {};
template <class C>
struct measures_rotors<C, std::void_t<decltype(std::declval<C&>().measure_rotor_speeds(std::declval<const Vec4<double>&>()))>>
    : std::true_type {};
}  // namespace detail

/// The closed loop of docs/design.md#simulation as a stepping object: plant state, actuator state, controller and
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
    Omega_r_prev_ = omega_r(omega_, sc_.vehicle.layout);
    saturated_ = false;
    k_ = 0;
    status_ = SimStatus::ok;
    reason_ = DivergenceReason::none;
    ctl_ = ControlOutput<T>{};
    ref_ = ReferenceSample<T>{};
    noise_ = DisturbanceCache<T>{};
    error_.setZero();
    wind_.reset();
    // the flight loop of docs/theory.md#flight-loop (the schedule was computed by validate)
    validate(sc_.stack, static_cast<double>(sc_.dt), static_cast<double>(sc_.duration), sc_.control_every, &sch_);
    U_cmd_ = Vec4<T>(sc_.vehicle.mass * sc_.vehicle.gravity, T(0), T(0), T(0));  // hovering before t = 0
    pending_count_ = pending_head_ = 0;
    in_flight_count_ = in_flight_head_ = 0;
    ref_position_ = ReferenceSample<T>{};
    estimate_tick_ = fused_at_ = -1;
    xe_ = x_;
    xe_.template segment<3>(9) = euler_rates_of(x_, sc_.plant);
    if (sc_.stack.estimated()) {
      sensors_ = SensorModels<T>(sc_.stack, sch_, static_cast<double>(sc_.dt));
      const T period = T(sch_.imu_every) * sc_.dt;
      const T refused = sc_.stack.estimator.max_refused_time * sc_.stack.position_sensor.rate;
      Vec3<double> p0, v0;
      Vec4<double> q0;
      sensors_.initial_estimate(x_, p0, v0, q0);
      est_.reset(sc_.stack.estimator, sc_.stack.imu, sc_.stack.position_sensor, period, sch_.latency_ticks, p0.template cast<T>(),
                 v0.template cast<T>(), q0.template cast<T>(), sc_.vehicle.gravity, refused);
    }
  }

  /// Evaluates sample k: the reference (or `external` when given), the controller when due,
  /// the input applied from t on, the tracking error and the metrics. Returns false if the
  /// controller refused its input (the run is then diverged).
  bool sample(const ReferenceSample<T>* external = nullptr) {
    const Scenario<T>& sc = sc_;
    const QuadParams<T>& p = sc.vehicle;
    const T t = time();
    ref_ = external ? *external : sc.reference.evaluate(t);
    if (sc.stack.estimated() && k_ % sch_.imu_every == 0 && !sense()) return false;
    const bool position_due = k_ % sch_.position_every == 0, attitude_due = k_ % sch_.attitude_every == 0;
    if (position_due || attitude_due) {
      const Vec12<T>& xe = controller_input();
      if (!run_controller(xe, position_due) || !ctl_.U.allFinite()) {
        // Nothing non-finite is ever logged or applied: the run stops here instead.
        status_ = SimStatus::diverged;
        reason_ = DivergenceReason::controller;
        return false;
      }
      if (sch_.delay_steps == 0) apply_command(ctl_.U);
      else push_command(ctl_.U);
    }
    // a command computed computation_delay earlier reaches the motors now (docs/theory.md#loop-rates)
    while (pending_count_ > 0 && pending_[pending_head_].due == k_) {
      apply_command(pending_[pending_head_].U);
      pending_head_ = (pending_head_ + 1) % kPending, --pending_count_;
    }
    U_plant_ = plant_input(U_cmd_, omega_, p, sc.actuators.model);
    if (!omega_.allFinite() || !U_plant_.allFinite()) {  // e.g. a vehicle whose numbers overflow
      status_ = SimStatus::diverged;
      reason_ = DivergenceReason::controller;
      return false;
    }
    error_ = tracking_error(x_, ref_);
    acc_.add(t, error_, U_plant_, omega_, saturated_, ctl_.tilt_limited);
    acc_.add_command(t, U_cmd_, omega_target_);
    return true;
  }

  /// One RK4 step over [t, t + dt] with the command and the disturbance (plus `extra_wind`,
  /// m/s²) held (docs/design.md#simulation). On divergence the state keeps its last valid value, the status turns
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
  LogSample<T> log_sample() const {
    LogSample<T> s{time(), &x_, &ref_, error_, &U_plant_, &omega_, &ctl_, &xe_};
    if (sc_.stack.estimated() && k_ % sch_.imu_every == 0) {
      if (fused_at_ == k_) s.nis = est_.last_nis();
      // the filter's horizon is the present only without latency: then its error is known here
      if (sch_.latency_ticks == 0)
        s.nees = est_.nees(x_.template head<3>(), x_.template segment<3>(6), rot::from_euler<T>(x_[idx::phi], x_[idx::theta], x_[idx::psi]),
                           sensors_.gyro_bias().template cast<T>(), sensors_.accel_bias().template cast<T>());
    }
    return s;
  }
  /// The state the controller was last fed: the true state (Euler rates in 9..11) or the estimate.
  const Vec12<T>& controller_state() const { return xe_; }
  const StackSchedule& schedule() const { return sch_; }
  const ErrorStateKalmanFilter<T>& estimator() const { return est_; }
  const SensorModels<T>& sensors() const { return sensors_; }

 private:
  static constexpr int kPending = 66;  // commands in flight: the delay is at most 64 attitude periods
  struct Pending {
    long long due = 0;
    Vec4<T> U = Vec4<T>::Zero();
  };

  /// Runs the loops that are due on the state xe: both together when they share a rate (today's
  /// update, bit for bit), else the position loop (when due) and then the attitude loop.
  bool run_controller(const Vec12<T>& xe, bool position_due) {
    const T dt = sc_.dt;
    if constexpr (detail::measures_rotors<Ctl>::value) controller_.measure_rotor_speeds(omega_);  // the rotors' present speeds
    if constexpr (detail::splits_loops<Ctl>::value) {
      if (sch_.position_every != sch_.attitude_every) {
        if (position_due) {
          if (controller_.update_position(xe, ref_, dt * T(sch_.position_every), ctl_) != ControlStatus::ok) return false;
          ref_position_ = ref_;
        }
        return controller_.update_attitude(xe, ref_position_, Omega_r_prev_, dt * T(sch_.attitude_every), ctl_) == ControlStatus::ok;
      }
    }
    return controller_.update(xe, ref_, Omega_r_prev_, dt * T(sch_.attitude_every), ctl_) == ControlStatus::ok;
  }

  void apply_command(const Vec4<T>& U) {
    U_cmd_ = U;
    command_rotors(U, factors_, controller_.model_factors(), sc_.actuators, lagged(), omega_, omega_target_, saturated_);
    Omega_r_prev_ = omega_r(omega_, sc_.vehicle.layout);
  }
  void push_command(const Vec4<T>& U) {
    pending_[(pending_head_ + pending_count_) % kPending] = Pending{k_ + sch_.delay_steps, U};
    ++pending_count_;
  }

  /// The controller's 12-state: the true one, or the estimator's present estimate
  /// (docs/theory.md#kalman-filter) with its estimation error recorded.
  const Vec12<T>& controller_input() {
    if (!sc_.stack.estimated()) {
      xe_ = x_;
      xe_.template segment<3>(9) = euler_rates_of(x_, sc_.plant);
      return xe_;
    }
    const long long tick = est_.newest();
    if (tick == estimate_tick_) return xe_;
    estimate_tick_ = tick;
    Vec3<T> p, v, w;
    Vec4<T> q;
    est_.present(p, v, q, w);
    const Vec3<T> eta = rot::euler(q);
    xe_.template head<3>() = p;
    xe_.template segment<3>(3) = eta;
    xe_.template segment<3>(6) = v;
    xe_.template segment<3>(9) = euler_rates(eta[0], eta[1], w);
    const Vec4<T> q_true = rot::from_euler<T>(x_[idx::phi], x_[idx::theta], x_[idx::psi]);
    acc_.add_estimate(p - x_.template head<3>(), v - x_.template segment<3>(6), rot::log(rot::multiply(rot::conjugate(q_true), q)));
    return xe_;
  }

  /// One IMU tick (docs/theory.md#sensors and theory.md#kalman-filter): the IMU sample into the estimator, a position
  /// sample taken when due and fused when its latency has passed; false if the estimator failed.
  bool sense() {
    const long long tick = k_ / sch_.imu_every;
    if (tick == 0) sensors_.start(x_, sc_.plant);
    else est_.push(tick, sensors_.imu(tick, x_, sc_.plant, static_cast<double>(sc_.vehicle.gravity)));
    if (tick % sch_.source_every_ticks == 0) {
      in_flight_[(in_flight_head_ + in_flight_count_) % kMaxInFlight] = sensors_.position(tick, x_);
      ++in_flight_count_;
    }
    while (in_flight_count_ > 0 && in_flight_[in_flight_head_].tick + sch_.latency_ticks == tick) {
      est_.fuse(in_flight_[in_flight_head_]);
      fused_at_ = k_;
      in_flight_head_ = (in_flight_head_ + 1) % kMaxInFlight, --in_flight_count_;
    }
    const DivergenceReason why = !est_.covariance_finite()  ? DivergenceReason::estimator_not_finite
                                 : est_.refused_too_long() ? DivergenceReason::estimator_refused
                                                           : DivergenceReason::none;
    if (why == DivergenceReason::none) return true;
    status_ = SimStatus::diverged;
    reason_ = why;
    return false;
  }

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
  // the flight loop (docs/theory.md#flight-loop)
  StackSchedule sch_;
  Vec4<T> U_cmd_ = Vec4<T>::Zero();  // the command the actuators have now
  Pending pending_[kPending];
  int pending_head_ = 0, pending_count_ = 0;
  ReferenceSample<T> ref_position_;  // the reference of the last position update
  Vec12<T> xe_ = Vec12<T>::Zero();
  long long estimate_tick_ = -1, fused_at_ = -1;
  SensorModels<T> sensors_;
  ErrorStateKalmanFilter<T> est_;
  PositionSample<T> in_flight_[kMaxInFlight];
  int in_flight_head_ = 0, in_flight_count_ = 0;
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
