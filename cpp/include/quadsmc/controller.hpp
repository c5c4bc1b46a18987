// The dual-loop controller of docs/theory.md#dual-loop (paper §2.2, Fig. 2): position law → thrust and attitude
// command (eq. 9, thrust floor, tilt limit) → attitude command filter → attitude law → U1..U4.
#pragma once

#include <type_traits>

#include "geometric.hpp"
#include "laws.hpp"
#include "mixing.hpp"
#include "observer.hpp"
#include "params.hpp"
#include "plant.hpp"
#include "reference.hpp"

namespace quadsmc {

/// `Law` is the library's ChannelLaw (any built-in law, chosen at run time) or a user's own law
/// with the same interface: a `Constants` type and `constants()`, `evaluate(e, ė, dt, constants,
/// LawState&, v, s)` and a `validate(law, prefix)` found by argument-dependent lookup
/// (examples/my_law.hpp is one, docs/extending.md walks through it).
template <class T, class Law = ChannelLaw<T>> struct ControllerConfig {
  Law position;                     // acts on (x, y, z)
  Law attitude;                     // acts on (φ, θ, ψ)
  T thrust_floor = T(0.2);          // κ: a_z ≥ κ g, thrust never points down (docs/theory.md#position-loop)
  T max_tilt = T(0.6);              // rad, limit on |φ_d| and |θ_d|
  T max_thrust = std::numeric_limits<T>::infinity();  // N, optional U1_max
  bool command_filter = true;       // docs/theory.md#command-filter
  T filter_natural_freq = T(100);   // rad/s, ω_n
  T filter_damping = T(0.9);        // ζ
  T pid_feedforward = T(0);         // ff: PID uses ff·p̈_d (and ff·η̈_c); sliding-mode laws use 1
  T position_observer_bandwidth = T(0);  // rad/s, ω_o of the position loop's disturbance observer; 0: none (theory.md#observer)
  T attitude_observer_bandwidth = T(0);  // rad/s, the same for the attitude loop

  /// The scalar options, declared once (parameters.hpp): validation, the Python fields and the FMU
  /// variables read this list. ω_o h stays meaningful for any control period, and 1e4 rad/s is far
  /// above any loop's bandwidth.
  static constexpr std::array<Setting<ControllerConfig, T>, 8> settings() {
    constexpr Interval floor{0.0, 1.0, true, false, false, "in (0, 1]"};
    constexpr Interval tilt{0.0, 1.5, true, true, false, "in (0, 1.5) rad"};
    constexpr Interval bandwidth{0.0, 1e4, false, false, false, "in [0, 1e4] rad/s (0: no observer)"};
    return {{{"thrust_floor", &ControllerConfig::thrust_floor, floor, "1", "kappa: a_z >= kappa g (docs/theory.md#position-loop)"},
             {"max_tilt", &ControllerConfig::max_tilt, tilt, "rad", "limit on |phi_d| and |theta_d|"},
             {"max_thrust", &ControllerConfig::max_thrust, intervals::positive_or_inf, "N", "optional limit on U1 (inf: none)"},
             {"filter_natural_freq", &ControllerConfig::filter_natural_freq, intervals::positive, "rad/s",
              "omega_n of the attitude command filter"},
             {"filter_damping", &ControllerConfig::filter_damping, intervals::positive, "1", "zeta of the attitude command filter"},
             {"pid_feedforward", &ControllerConfig::pid_feedforward, intervals::nonnegative, "1",
              "ff: PID's weight on the reference accelerations"},
             {"position_observer_bandwidth", &ControllerConfig::position_observer_bandwidth, bandwidth, "rad/s",
              "omega_o of the position loop's disturbance observer, 0: none (docs/theory.md#observer)", false, true},
             {"attitude_observer_bandwidth", &ControllerConfig::attitude_observer_bandwidth, bandwidth, "rad/s",
              "omega_o of the attitude loop's disturbance observer, 0: none", false, true}}};
  }
};

template <class T, class Law> Check validate(const ControllerConfig<T, Law>& c) {
  Check r = validate(c.position, "position");
  if (!r) return r;
  r = validate(c.attitude, "attitude");
  if (!r) return r;
  check_settings(r, c, "controller");
  if constexpr (std::is_same_v<Law, ChannelLaw<T>>) {
    // a geometric law (docs/theory.md#geometric) passes a desired rotation from one loop to the other
    if (r && (is_geometric(c.position.kind) || is_geometric(c.attitude.kind)) && c.position.kind != c.attitude.kind) {
      char text[200];
      std::snprintf(text, sizeof(text), "a geometric law (mellinger, se3, indi, l1) runs both loops: position and attitude must be the same "
                    "law (got position %s, attitude %s)", to_string(c.position.kind), to_string(c.attitude.kind));
      r.fail_text(text);
    }
    if (r && is_geometric(c.attitude.kind) && !(c.attitude_observer_bandwidth == T(0)))
      r.fail("controller.attitude_observer_bandwidth", "0 with a geometric law (its attitude error is not per Euler channel)",
             static_cast<double>(c.attitude_observer_bandwidth));
    const bool estimates = c.position.kind == LawKind::indi || c.position.kind == LawKind::l1;
    if (r && estimates && !(c.position_observer_bandwidth == T(0)))
      r.fail("controller.position_observer_bandwidth", "0 with indi or l1 (they estimate the disturbance themselves)",
             static_cast<double>(c.position_observer_bandwidth));
  }
  return r;
}

/// Everything one control update computed; the command is `U`.
template <class T> struct ControlOutput {
  Vec4<T> U = Vec4<T>::Zero();             // U1 N, U2 N, U3 N, U4 N m
  Vec3<T> virtual_control = Vec3<T>::Zero(); // u = p̈_d + v_p, m/s²
  Vec3<T> attitude_desired = Vec3<T>::Zero(); // η_d (φ_d, θ_d from eq. 9; ψ_d from the reference)
  Vec3<T> attitude_command = Vec3<T>::Zero(); // η_c after the command filter
  Vec3<T> attitude_command_rate = Vec3<T>::Zero();
  Vec3<T> attitude_command_accel = Vec3<T>::Zero();
  Vec3<T> position_error = Vec3<T>::Zero(), attitude_error = Vec3<T>::Zero();
  Vec3<T> s_position = Vec3<T>::Zero(), s_attitude = Vec3<T>::Zero();
  Vec3<T> disturbance_position = Vec3<T>::Zero(), disturbance_attitude = Vec3<T>::Zero();  // d̂ fed forward (theory.md#observer)
  lanes::Mask<T> tilt_limited = false, thrust_floored = false, thrust_capped = false;
};

enum class ControlStatus { ok, invalid_input };

namespace detail {
/// Whether a loop's law takes the PID feedforward weight instead of the reference's full
/// acceleration (docs/theory.md#position-loop): the built-in PID only.
template <class L> bool takes_pid_feedforward(const L&) { return false; }
template <class T> bool takes_pid_feedforward(const ChannelLaw<T>& law) { return law.kind == LawKind::pid; }

/// Wraps an angle difference to [−π, π).
template <class T> T wrap_angle(T a) {
  const T pi = T(3.14159265358979323846), two_pi = T(2) * pi;
  const auto inside = a >= -pi && a < pi;
  if (lanes::all(inside)) return a;
  return lanes::select<T>(inside, a, a - two_pi * lanes::floor((a + pi) / two_pi));
}

/// Every entry finite, per lane.
template <class T, int n> lanes::Mask<T> all_finite(const Eigen::Matrix<T, n, 1>& v) {
  lanes::Mask<T> ok = lanes::isfinite(v[0]);
  for (int i = 1; i < n; ++i) ok = ok && lanes::isfinite(v[i]);
  return ok;
}
}  // namespace detail

template <class T, class Law = ChannelLaw<T>> class Controller {
 public:
  using Config = ControllerConfig<T, Law>;
  Controller() : Controller(Config{}, QuadParams<T>{}) {}
  /// `model` is the controller's own (nominal) vehicle model; it may differ from the plant's.
  Controller(const Config& config, const QuadParams<T>& model)
      : config_(config), model_(model), model_factors_(model), position_constants_(config.position.constants()),
        attitude_constants_(config.attitude.constants()) {}

  const Config& config() const { return config_; }
  const QuadParams<T>& model() const { return model_; }
  /// The model's quotients: what a mixer that knows only the nominal vehicle uses (docs/theory.md#actuators).
  const VehicleFactors<T>& model_factors() const { return model_factors_; }

  /// Validates the configuration and the model once, at set-up.
  Check validate() const { return validate(config_, model_); }
  /// The same before a controller exists (the C API checks a configuration without building one on its stack).
  static Check validate(const Config& config, const QuadParams<T>& model) {
    Check c = quadsmc::validate(config);
    if (!c) return c;
    return quadsmc::validate(model, "controller.model");
  }

  /// Forgets the laws' states, the observers and the command filter (the next update restarts them).
  void reset() {
    filter_started_ = false;
    eta_c_.setZero();
    eta_c_rate_.setZero();
    law_position_.reset();
    law_attitude_.reset();
    observer_position_.reset();
    observer_attitude_.reset();
    estimate_position_.reset();
    estimate_attitude_.reset();
    rotors_measured_ = false;
  }

  /// The rotor speeds a vehicle with RPM sensing measures (rad/s, the model's rotor order), for the
  /// next update: INDI takes `rotor_feedback` of its applied command from them through the model's
  /// rotor curves (docs/theory.md#indi). The simulations call it before every update with the rotors'
  /// present speeds; a host without RPM sensing never calls it, and INDI keeps its actuator model.
  void measure_rotor_speeds(const Vec4<T>& omega) {
    rotors_ = omega;
    rotors_measured_ = true;
  }

  /// One control update. `x` is the 12-state with Euler rates in entries 9..11 (docs/theory.md#frames),
  /// `Omega_r` the net rotor speed of the previous control step, `dt` the control period.
  /// No allocation, no exceptions.
  ControlStatus update(const Vec12<T>& x, const ReferenceSample<T>& ref, T Omega_r, T dt, ControlOutput<T>& out) {
    if (!lanes::all(accepts(x, Omega_r)) || !lanes::all(dt > T(0))) return ControlStatus::invalid_input;
    compute(x, ref, Omega_r, dt, out);
    return ControlStatus::ok;
  }

  /// The two loops at their own rates (docs/theory.md#loop-rates): update_position() at the position
  /// loop's rate, update_attitude() at the attitude loop's, on what the last position update left
  /// in `out`. Both together, position first, are update().
  ControlStatus update_position(const Vec12<T>& x, const ReferenceSample<T>& ref, T dt, ControlOutput<T>& out) {
    if (!lanes::all(accepts(x, T(0))) || !lanes::all(dt > T(0))) return ControlStatus::invalid_input;
    compute_position(x, ref, dt, out);
    return ControlStatus::ok;
  }
  ControlStatus update_attitude(const Vec12<T>& x, const ReferenceSample<T>& ref, T Omega_r, T dt, ControlOutput<T>& out) {
    if (!lanes::all(accepts(x, Omega_r)) || !lanes::all(dt > T(0))) return ControlStatus::invalid_input;
    compute_attitude(x, ref, Omega_r, dt, out);
    return ControlStatus::ok;
  }

  /// Per lane: whether update() would accept this input (finite state and rotor speed).
  static lanes::Mask<T> accepts(const Vec12<T>& x, T Omega_r) { return detail::all_finite(x) && lanes::isfinite(Omega_r); }

  /// update() without the input check, for the batch engine, which checks each lane with
  /// accepts() and retires the lanes that fail. The formulas are the ones of update().
  void compute(const Vec12<T>& x, const ReferenceSample<T>& ref, T Omega_r, T dt, ControlOutput<T>& out) {
    compute(x, ref, Omega_r, dt, out, [](Vec3<T>&) {});
  }

  /// update() with `safety(u)` applied to the position loop's virtual control u (m/s²) before the
  /// inversion: a safety filter that replaces u by the closest acceleration it allows (a formation's
  /// collision avoidance, docs/methods.md#safety-filter). The observer learns from the filtered u.
  template <class Filter>
  ControlStatus update(const Vec12<T>& x, const ReferenceSample<T>& ref, T Omega_r, T dt, ControlOutput<T>& out, Filter&& safety) {
    if (!lanes::all(accepts(x, Omega_r)) || !lanes::all(dt > T(0))) return ControlStatus::invalid_input;
    compute(x, ref, Omega_r, dt, out, safety);
    return ControlStatus::ok;
  }

  template <class Filter>
  void compute(const Vec12<T>& x, const ReferenceSample<T>& ref, T Omega_r, T dt, ControlOutput<T>& out, Filter&& safety) {
    compute_position(x, ref, dt, out, safety);
    compute_attitude(x, ref, Omega_r, dt, out);
  }

  /// The position loop alone (docs/theory.md#position-loop, theory.md#loop-rates): the thrust U1 and the desired attitude
  /// η_d in `out`, which the attitude loop then holds until the next position update. `dt` is the
  /// position loop's period. Unchecked, like compute().
  void compute_position(const Vec12<T>& x, const ReferenceSample<T>& ref, T dt, ControlOutput<T>& out) {
    compute_position(x, ref, dt, out, [](Vec3<T>&) {});
  }

  template <class Filter>
  void compute_position(const Vec12<T>& x, const ReferenceSample<T>& ref, T dt, ControlOutput<T>& out, Filter&& safety) {
    if constexpr (std::is_same_v<Law, ChannelLaw<T>> && geometric_compiled()) {
      if (is_geometric(config_.position.kind)) return geometric_position(x, ref, dt, out, safety);
    }
    const QuadParams<T>& p = model_;
    const bool pos_pid = detail::takes_pid_feedforward(config_.position);

    // Position loop, docs/theory.md#position-loop.
    out.position_error = x.template segment<3>(0) - ref.position;
    const Vec3<T> de_p = x.template segment<3>(6) - ref.velocity;
    Vec3<T> v_p;
    config_.position.evaluate(out.position_error, de_p, dt, position_constants_, law_position_, v_p, out.s_position);
    const T w_p = config_.position_observer_bandwidth;
    const auto observe_p = w_p > T(0);
    if (lanes::any(observe_p)) {
      observer_position_.update(de_p, dt, w_p);
      for (int i = 0; i < 3; ++i) {
        out.disturbance_position[i] = lanes::select<T>(observe_p, observer_position_.disturbance[i], T(0));
        v_p[i] = lanes::select<T>(observe_p, v_p[i] - observer_position_.disturbance[i], v_p[i]);
      }
    }
    const T ff_p = pos_pid ? config_.pid_feedforward : T(1);
    Vec3<T> u = ff_p * ref.acceleration + v_p;
    safety(u);
    out.virtual_control = u;

    // Inversion, paper eq. (9), with the thrust floor and tilt limit of docs/theory.md#position-loop.
    const T g = p.gravity;
    T a_z = u[2] + g;
    out.thrust_floored = a_z < config_.thrust_floor * g;
    a_z = lanes::select<T>(out.thrust_floored, config_.thrust_floor * g, a_z);
    T U1 = p.mass * lanes::sqrt(u[0] * u[0] + u[1] * u[1] + a_z * a_z);
    const T psi_d = ref.yaw;
    T sps, cps;
    lanes::sincos(psi_d, sps, cps);
    T phi_d = lanes::asin(detail::clamp_unit(p.mass * (u[0] * sps - u[1] * cps) / U1));
    T theta_d = lanes::atan2(u[0] * cps + u[1] * sps, a_z);
    const T tilt = config_.max_tilt;
    out.tilt_limited = lanes::abs(phi_d) > tilt || lanes::abs(theta_d) > tilt;
    if (lanes::any(out.tilt_limited)) {
      const T phi_l = lanes::clamp(phi_d, -tilt, tilt), theta_l = lanes::clamp(theta_d, -tilt, tilt);
      // vertical channel keeps priority
      U1 = lanes::select<T>(out.tilt_limited, p.mass * a_z / (lanes::cos(phi_l) * lanes::cos(theta_l)), U1);
      phi_d = lanes::select<T>(out.tilt_limited, phi_l, phi_d);
      theta_d = lanes::select<T>(out.tilt_limited, theta_l, theta_d);
    }
    out.thrust_capped = U1 > config_.max_thrust;
    U1 = lanes::select<T>(out.thrust_capped, config_.max_thrust, U1);
    out.attitude_desired = Vec3<T>(phi_d, theta_d, psi_d);
    if (lanes::any(observe_p)) {
      // The observer learns from the acceleration the inversion commands, after the tilt limit,
      // the thrust floor and the thrust cap, so that a limited command is not taken for a
      // disturbance (which would wind the estimate up).
      const auto limited = out.tilt_limited || out.thrust_floored || out.thrust_capped;
      Vec3<T> a = u;
      if (lanes::any(limited)) {
        T sph, cph, sth, cth;
        lanes::sincos(phi_d, sph, cph);
        lanes::sincos(theta_d, sth, cth);
        const T f = U1 / p.mass;
        const Vec3<T> delivered(f * (cph * sth * cps + sph * sps), f * (cph * sth * sps - sph * cps), f * cph * cth - g);
        for (int i = 0; i < 3; ++i) a[i] = lanes::select<T>(limited, delivered[i], u[i]);
      }
      observer_position_.acceleration = a - ref.acceleration;
    }
    out.U[0] = U1;
  }

  /// The attitude loop alone (docs/theory.md#command-filter, theory.md#attitude-loop and theory.md#loop-rates) on the η_d and U1 that the last
  /// position update left in `out`; `ref` is the reference of that update (yaw and its rates),
  /// `dt` the attitude loop's period. Unchecked, like compute().
  void compute_attitude(const Vec12<T>& x, const ReferenceSample<T>& ref, T Omega_r, T dt, ControlOutput<T>& out) {
    if constexpr (std::is_same_v<Law, ChannelLaw<T>> && geometric_compiled()) {
      if (is_geometric(config_.attitude.kind)) return geometric_attitude(x, ref, dt, out);
    }
    const bool att_pid = detail::takes_pid_feedforward(config_.attitude);
    const T phi_d = out.attitude_desired[0], theta_d = out.attitude_desired[1], psi_d = ref.yaw;
    const T U1 = out.U[0];

    // Attitude command filter, docs/theory.md#command-filter; yaw and its derivatives come from the reference.
    filter(phi_d, theta_d, dt);
    out.attitude_command = Vec3<T>(eta_c_[0], eta_c_[1], psi_d);
    out.attitude_command_rate = Vec3<T>(eta_c_rate_[0], eta_c_rate_[1], ref.yaw_rate);
    out.attitude_command_accel = Vec3<T>(eta_c_accel_[0], eta_c_accel_[1], ref.yaw_acceleration);

    // Attitude loop, docs/theory.md#attitude-loop.
    const Vec3<T> eta = x.template segment<3>(3), deta = x.template segment<3>(9);
    out.attitude_error = eta - out.attitude_command;
    out.attitude_error[2] = detail::wrap_angle(out.attitude_error[2]);
    const Vec3<T> de_eta = deta - out.attitude_command_rate;
    Vec3<T> v_eta;
    config_.attitude.evaluate(out.attitude_error, de_eta, dt, attitude_constants_, law_attitude_, v_eta, out.s_attitude);
    const T ff_a = att_pid ? config_.pid_feedforward : T(1);
    const T w_a = config_.attitude_observer_bandwidth;
    const auto observe_a = w_a > T(0);
    if (lanes::any(observe_a)) {
      observer_attitude_.update(de_eta, dt, w_a);
      for (int i = 0; i < 3; ++i) {
        out.disturbance_attitude[i] = lanes::select<T>(observe_a, observer_attitude_.disturbance[i], T(0));
        v_eta[i] = lanes::select<T>(observe_a, v_eta[i] - observer_attitude_.disturbance[i], v_eta[i]);
      }
      // the commanded error acceleration: η̈ = ff η̈_c + v, less the reference's η̈_c
      for (int i = 0; i < 3; ++i) observer_attitude_.acceleration[i] = ff_a * out.attitude_command_accel[i] + v_eta[i] - out.attitude_command_accel[i];
    }
    // Inversion of the rotational dynamics, paper eq. (6) with the model's constants (docs/theory.md#attitude-loop).
    const VehicleFactors<T>& f = model_factors_;
    const T f_phi = f.coupling_roll * deta[1] * deta[2] - f.gyro_roll * deta[1] * Omega_r;
    const T f_theta = f.coupling_pitch * deta[0] * deta[2] + f.gyro_pitch * deta[0] * Omega_r;
    const T f_psi = f.coupling_yaw * deta[0] * deta[1];
    const Vec3<T>& acc_c = out.attitude_command_accel;
    out.U[0] = U1;
    out.U[1] = f.inertia_roll * (ff_a * acc_c[0] + v_eta[0] - f_phi);
    out.U[2] = f.inertia_pitch * (ff_a * acc_c[1] + v_eta[1] - f_theta);
    out.U[3] = f.inertia_yaw * (ff_a * acc_c[2] + v_eta[2] - f_psi);
  }

 private:
  /// Mellinger's correction of one loop (docs/theory.md#mellinger): the integral and the measured
  /// rate's difference advance, then a = clamp(−kp e − kd ė − ki z − kdd ṙ, ±limit).
  static Vec3<T> mellinger_correction(const Mellinger<T>& g, const Vec3<T>& e, const Vec3<T>& de, const Vec3<T>& rate, T dt,
                                      LawState<T>& st) {
    Vec3<T> a;
    for (int i = 0; i < 3; ++i) {
      st.integral[i] = lanes::clamp<T>(st.integral[i] + e[i] * dt, -g.i_max[i], g.i_max[i]);
      const T change = st.started ? (rate[i] - st.rate[i]) / dt : T(0);
      st.rate[i] = rate[i];
      const T raw = -g.kp[i] * e[i] - g.kd[i] * de[i] - g.ki[i] * st.integral[i] - g.kdd[i] * change;
      a[i] = lanes::clamp<T>(raw, -g.limit[i], g.limit[i]);
    }
    st.started = true;
    return a;
  }

  /// The share of the gap to the command the first-order actuator model closes in dt (docs/theory.md#indi):
  /// 1 − e^(−dt/τ), and 1 (the command applies at once) for τ = 0.
  static T actuator_share(T lag, T dt) {
    const auto instant = !(lag > T(0));
    return lanes::select<T>(instant, T(1), geometric::one_minus_exp_neg(dt / lanes::select<T>(instant, T(1), lag)));
  }

  /// The L1 state predictor and piecewise-constant adaptation of one loop (docs/theory.md#l1), on the
  /// measured rate r (v or ω): the prediction advances over dt on the model's acceleration under the
  /// last command, σ̂ = −a e^(−a dt) / (1 − e^(−a dt)) (r̂ − r) per axis, and its first-order low-pass.
  /// Returns the low-passed σ̂, the compensation; σ̂ itself stays in st.estimate. `hover` starts the
  /// actuator model (position: m g in entry 0; attitude: 0).
  static Vec3<T> l1_estimate(const L1<T>& k, const Vec3<T>& r, T dt, const Vec3<T>& hover, GeometricState<T>& st) {
    if (!st.started) {
      st.measured = r;
      st.actuated = hover;
      st.started = true;
      return st.filtered;
    }
    for (int i = 0; i < 3; ++i) {
      st.measured[i] += dt * (st.command[i] + st.estimate[i] - k.predictor[i] * st.measured_rate[i]);
      st.measured_rate[i] = st.measured[i] - r[i];
      const T q = geometric::one_minus_exp_neg(k.predictor[i] * dt);
      st.estimate[i] = -k.predictor[i] * (T(1) - q) / q * st.measured_rate[i];
      st.filtered[i] += geometric::one_minus_exp_neg(k.cutoff[i] * dt) * (st.estimate[i] - st.filtered[i]);
    }
    return st.filtered;
  }

  /// The position loop of a geometric law (docs/theory.md#geometric): the desired force
  /// F = m (p̈_d + a + g e3) within the thrust floor and the tilt limit, the thrust F · b3 along the
  /// current body axis (at least 0, capped at max_thrust) and the desired rotation, passed to the
  /// attitude loop as its ZYX Euler angles.
  template <class Filter>
  void geometric_position(const Vec12<T>& x, const ReferenceSample<T>& ref, T dt, ControlOutput<T>& out, Filter&& safety) {
    const QuadParams<T>& p = model_;
    out.position_error = x.template segment<3>(0) - ref.position;
    const Vec3<T> v = x.template segment<3>(6);
    const Vec3<T> de_p = v - ref.velocity;
    const T g = p.gravity;
    const geometric::Columns<T> R = geometric::rotation(x[idx::phi], x[idx::theta], x[idx::psi]);
    Vec3<T> a = Vec3<T>::Zero();
    GeometricState<T>& st = estimate_position_;
    switch (config_.position.kind) {
      case LawKind::mellinger:
        if constexpr (compiled(LawKind::mellinger)) {
          a = mellinger_correction(config_.position.mellinger, out.position_error, de_p, v, dt, law_position_);
          out.s_position = law_position_.integral;
        }
        break;
      case LawKind::indi: if constexpr (compiled(LawKind::indi)) {
        // a = a_ref + (the filtered thrust acceleration − g e3 − the filtered measured acceleration),
        // docs/theory.md#indi; the thrust is U1 through the actuator model (the lag's z entry), along b3
        const INDI<T>& k = config_.position.indi;
        if (!st.started) {
          st.actuated[0] = st.command[0] = p.mass * g;  // starts from hover
          st.measured = v;
          st.filtered = Vec3<T>(R[2][0] * g, R[2][1] * g, R[2][2] * g);
          st.started = true;
        } else {
          st.actuated[0] += actuator_share(k.lag[2], dt) * (st.command[0] - st.actuated[0]);
          if (rotors_measured_ && lanes::any(k.rotor_feedback[2] != T(0)))
            st.actuated[0] += k.rotor_feedback[2] * (unmix(Vec4<T>(rotors_), p)[0] - st.actuated[0]);
          const T f = st.actuated[0] / p.mass;
          geometric::low_pass2(v, k.cutoff, dt, st.measured, st.measured_rate);
          geometric::low_pass2(Vec3<T>(R[2][0] * f, R[2][1] * f, R[2][2] * f), k.cutoff, dt, st.filtered, st.filtered_rate);
        }
        for (int i = 0; i < 3; ++i) {
          const T unexplained = st.measured_rate[i] - st.filtered[i] + (i == 2 ? g : T(0));
          a[i] = -k.kp[i] * out.position_error[i] - k.kd[i] * de_p[i] - unexplained;
          out.disturbance_position[i] = unexplained;
        }
        out.s_position = st.measured_rate;
      } break;
      case LawKind::l1: if constexpr (compiled(LawKind::l1)) {
        const L1<T>& k = config_.position.l1;
        out.disturbance_position = l1_estimate(k, v, dt, Vec3<T>(p.mass * g, T(0), T(0)), st);
        for (int i = 0; i < 3; ++i) a[i] = -k.kp[i] * out.position_error[i] - k.kd[i] * de_p[i] - st.filtered[i];
        out.s_position = st.estimate;
      } break;
      default: if constexpr (compiled(LawKind::se3)) {
        const SE3<T>& k = config_.position.se3;
        for (int i = 0; i < 3; ++i) a[i] = -k.kp[i] * out.position_error[i] - k.kd[i] * de_p[i];
        out.s_position.setZero();
      }
    }
    const T w_p = config_.position_observer_bandwidth;
    const auto observe_p = w_p > T(0);
    if (lanes::any(observe_p)) {  // as for the channel laws (docs/theory.md#observer)
      observer_position_.update(de_p, dt, w_p);
      for (int i = 0; i < 3; ++i) {
        out.disturbance_position[i] = lanes::select<T>(observe_p, observer_position_.disturbance[i], T(0));
        a[i] = lanes::select<T>(observe_p, a[i] - observer_position_.disturbance[i], a[i]);
      }
    }
    Vec3<T> u = ref.acceleration + a;
    safety(u);
    out.virtual_control = u;
    // the limits every law has (docs/theory.md#geometric): the thrust floor a_z >= κ g, and the
    // tilt limit as a cone, |a_h| <= a_z tan(max_tilt), the vertical channel keeping priority
    const T a_floor = config_.thrust_floor * g;
    T a_z = u[2] + g;
    out.thrust_floored = a_z < a_floor;
    a_z = lanes::select<T>(out.thrust_floored, a_floor, a_z);
    T s_tilt, c_tilt;
    lanes::sincos(config_.max_tilt, s_tilt, c_tilt);
    const T a_h = lanes::sqrt(u[0] * u[0] + u[1] * u[1]), a_h_max = a_z * s_tilt / c_tilt;
    out.tilt_limited = a_h > a_h_max;
    const T scale = lanes::select<T>(out.tilt_limited, a_h_max / a_h, T(1));
    const Vec3<T> F(p.mass * u[0] * scale, p.mass * u[1] * scale, p.mass * a_z);
    T U1 = geometric::dot(F, R[2]);
    const auto negative = U1 < T(0);  // tilted more than 90° from F: no thrust
    U1 = lanes::select<T>(negative, T(0), U1);
    out.thrust_capped = U1 > config_.max_thrust;
    U1 = lanes::select<T>(out.thrust_capped, config_.max_thrust, U1);
    out.attitude_desired = geometric::euler(geometric::desired_rotation(F, ref.yaw));
    if (lanes::any(observe_p))  // it learns from the acceleration the limits let through, as for the channel laws
      observer_position_.acceleration = Vec3<T>(u[0] * scale, u[1] * scale, a_z - g) - ref.acceleration;
    if (compiled(LawKind::indi) && config_.position.kind == LawKind::indi) st.command[0] = U1;
    if (compiled(LawKind::l1) && config_.position.kind == LawKind::l1) {  // the model's acceleration under the actuated command, for the predictor
      st.actuated[0] += actuator_share(config_.position.l1.lag[2], dt) * (U1 - st.actuated[0]);
      const T f = st.actuated[0] / p.mass;
      st.command = Vec3<T>(R[2][0] * f, R[2][1] * f, R[2][2] * f - g);
    }
    out.U[0] = U1;
  }

  /// The attitude loop of a geometric law (docs/theory.md#geometric): the rotation error e_R between the
  /// desired rotation the position loop left and the current one, the body rates ω = W(η)⁻¹ η̇,
  /// and the moments M = J α (+ ω × J ω for SE(3)) as U2 = M_x/a, U3 = M_y/a, U4 = M_z.
  void geometric_attitude(const Vec12<T>& x, const ReferenceSample<T>& ref, T dt, ControlOutput<T>& out) {
    const Vec3<T>& eta_d = out.attitude_desired;
    out.attitude_command = eta_d;
    out.attitude_command_rate = Vec3<T>(T(0), T(0), ref.yaw_rate);
    out.attitude_command_accel.setZero();
    const geometric::Columns<T> R = geometric::rotation(x[idx::phi], x[idx::theta], x[idx::psi]);
    const geometric::Columns<T> Rd = geometric::rotation(eta_d[0], eta_d[1], eta_d[2]);
    out.attitude_error = geometric::rotation_error(Rd, R);
    const Vec3<T> w = body_rates(x[idx::phi], x[idx::theta], Vec3<T>(x.template segment<3>(9)));
    const VehicleFactors<T>& f = model_factors_;
    // U = J α + gyro over the moment arm: gyro is ω × J ω for SE(3) and L1, INDI's filtered moments less
    // J α_f, and nothing for Mellinger
    Vec3<T> alpha = Vec3<T>::Zero(), gyro = Vec3<T>::Zero();
    // ω × J ω over the moment arm (J diagonal: (Izz − Iyy) q r, (Ixx − Izz) p r, (Iyy − Ixx) p q)
    const Vec3<T> omega_J_omega(-f.inertia_roll * f.coupling_roll * w[1] * w[2], -f.inertia_pitch * f.coupling_pitch * w[0] * w[2],
                                -f.inertia_yaw * f.coupling_yaw * w[0] * w[1]);
    const Vec3<T> w_err(w[0], w[1], w[2] - ref.yaw_rate);
    GeometricState<T>& st = estimate_attitude_;
    switch (config_.attitude.kind) {
      case LawKind::mellinger: if constexpr (compiled(LawKind::mellinger)) {
        // the firmware's desired rate is zero, and it commands no moment without thrust
        alpha = mellinger_correction(config_.attitude.mellinger, out.attitude_error, w, w, dt, law_attitude_);
        const auto thrust = out.U[0] > T(0);
        for (int i = 0; i < 3; ++i) alpha[i] = lanes::select<T>(thrust, alpha[i], T(0));
        out.s_attitude = law_attitude_.integral;
      } break;
      case LawKind::indi: if constexpr (compiled(LawKind::indi)) {
        // U = u_f + J (α_ref − α_f) over the moment arm (docs/theory.md#indi): the increment on the filtered
        // applied moments and the filtered measured angular acceleration; no model of ω × J ω is needed
        const INDI<T>& k = config_.attitude.indi;
        if (!st.started) {
          st.measured = w;
          st.started = true;
        } else {
          for (int i = 0; i < 3; ++i) st.actuated[i] += actuator_share(k.lag[i], dt) * (st.command[i] - st.actuated[i]);
          if (rotors_measured_ && lanes::any(k.rotor_feedback[0] != T(0) || k.rotor_feedback[1] != T(0) || k.rotor_feedback[2] != T(0))) {
            // U2, U3, U4 of the measured speeds: the moments over the arm, in the command's units
            const Vec4<T> applied = unmix(Vec4<T>(rotors_), model_);
            for (int i = 0; i < 3; ++i) st.actuated[i] += k.rotor_feedback[i] * (applied[i + 1] - st.actuated[i]);
          }
          geometric::low_pass2(w, k.cutoff, dt, st.measured, st.measured_rate);
          geometric::low_pass2(st.actuated, k.cutoff, dt, st.filtered, st.filtered_rate);
        }
        const Vec3<T> inertia(f.inertia_roll, f.inertia_pitch, f.inertia_yaw);
        for (int i = 0; i < 3; ++i) {
          alpha[i] = -k.kp[i] * out.attitude_error[i] - k.kd[i] * w_err[i];
          gyro[i] = st.filtered[i] - inertia[i] * st.measured_rate[i];
          out.disturbance_attitude[i] = st.measured_rate[i] - st.filtered[i] / inertia[i];
          st.command[i] = inertia[i] * alpha[i] + gyro[i];
        }
        out.s_attitude = st.measured_rate;
      } break;
      case LawKind::l1: if constexpr (compiled(LawKind::l1)) {
        const L1<T>& k = config_.attitude.l1;
        out.disturbance_attitude = l1_estimate(k, w, dt, Vec3<T>::Zero(), st);
        for (int i = 0; i < 3; ++i) {
          alpha[i] = -k.kp[i] * out.attitude_error[i] - k.kd[i] * w_err[i] - st.filtered[i];
          // the model's angular acceleration under the actuated command: M − ω × J ω = J α, through the lag
          st.actuated[i] += actuator_share(k.lag[i], dt) * (alpha[i] - st.actuated[i]);
        }
        st.command = st.actuated;
        gyro = omega_J_omega;
        out.s_attitude = st.estimate;
      } break;
      default: if constexpr (compiled(LawKind::se3)) {
        const SE3<T>& k = config_.attitude.se3;
        for (int i = 0; i < 3; ++i) alpha[i] = -k.kp[i] * out.attitude_error[i] - k.kd[i] * w_err[i];
        gyro = omega_J_omega;
        out.s_attitude.setZero();
      }
    }
    out.U[1] = f.inertia_roll * alpha[0] + gyro[0];
    out.U[2] = f.inertia_pitch * alpha[1] + gyro[1];
    out.U[3] = f.inertia_yaw * alpha[2] + gyro[2];
  }

  /// Second-order filter η̈_c = ω_n² (η_d − η_c) − 2ζω_n η̇_c, discretised with the trapezoidal
  /// rule (A-stable, second order) for φ and θ. Starts at the first command with zero rates.
  void filter(T phi_d, T theta_d, T dt) {
    const T cmd[2] = {phi_d, theta_d};
    if (!config_.command_filter) {
      for (int i = 0; i < 2; ++i) { eta_c_[i] = cmd[i]; eta_c_rate_[i] = T(0); eta_c_accel_[i] = T(0); }
      return;
    }
    const T wn = config_.filter_natural_freq, z = config_.filter_damping;
    if (!filter_started_) {
      filter_started_ = true;
      for (int i = 0; i < 2; ++i) { eta_c_[i] = cmd[i]; eta_c_rate_[i] = T(0); eta_c_accel_[i] = T(0); }
      return;
    }
    const T h = dt / T(2);
    for (int i = 0; i < 2; ++i) {
      const T x = eta_c_[i], v = eta_c_rate_[i];
      const T a = wn * wn * (cmd[i] - x) - T(2) * z * wn * v;
      const T v_next = (v + h * a + h * wn * wn * (cmd[i] - x - h * v)) / (T(1) + h * h * wn * wn + T(2) * z * wn * h);
      const T x_next = x + h * (v + v_next);
      eta_c_[i] = x_next;
      eta_c_rate_[i] = v_next;
      eta_c_accel_[i] = wn * wn * (cmd[i] - x_next) - T(2) * z * wn * v_next;
    }
  }

  Config config_;  // fixed after construction, so the constants below stay true
  QuadParams<T> model_;
  VehicleFactors<T> model_factors_;
  typename Law::Constants position_constants_, attitude_constants_;  // of the laws in config_
  bool filter_started_ = false;
  Vec3<T> eta_c_ = Vec3<T>::Zero(), eta_c_rate_ = Vec3<T>::Zero(), eta_c_accel_ = Vec3<T>::Zero();
  LawState<T> law_position_, law_attitude_;
  DisturbanceObserver<T> observer_position_, observer_attitude_;
  GeometricState<T> estimate_position_, estimate_attitude_;  // INDI's filters, L1's predictor (geometric.hpp)
  // the last measured rotor speeds (measure_rotor_speeds); unaligned, so the controller keeps the
  // alignment of double that the C API's storage gives it
  Eigen::Matrix<T, 4, 1, Eigen::DontAlign> rotors_ = Eigen::Matrix<T, 4, 1, Eigen::DontAlign>::Zero();
  bool rotors_measured_ = false;
};

}  // namespace quadsmc
