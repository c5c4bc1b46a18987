// The batch engine of docs/design.md#batch-engine: a pack of vehicles (one per SIMD lane) runs the closed loop
// of design.md#simulation in lock-step. Each lane has its own vehicle, gains, initial state, reference, disturbance
// seed, metric settings and duration; the lanes of one pack share what batch_key() lists (plant,
// actuator model, law kinds, time step), which decides the program every lane follows.
//
// Nothing here is a second copy of a formula: the controller, the laws, the plant, the mixing, the
// actuators, the metrics and the steps of a sample are the templates the scalar engine uses,
// instantiated on a pack (simd_pack.hpp). What this file adds is the packing, the per-lane
// bookkeeping (which lanes still run, why a lane stopped) and the noise and reference samples that
// are per-lane scalar work.
#pragma once

#include <algorithm>
#include <cstddef>
#include <tuple>

#include "simd_pack.hpp"
#include "simulation.hpp"

namespace quadsmc {

/// What lanes of one pack must share. Runs with equal keys can be packed together.
struct BatchKey {
  PlantModel plant;
  ActuatorModel actuators;
  RotorMixer mixer;
  bool lagged;
  int control_every;
  double dt;
  LawKind position, attitude;
  Reaching position_reaching, attitude_reaching;
  bool command_filter;
  int position_pieces, attitude_pieces;  // a composite law's surface and reaching law (pieces_key)
  // the flight loop's schedule and what it senses (docs/theory.md#flight-loop): lanes update together
  long long position_every = 1, attitude_every = 1, delay_steps = 0, imu_every = 0, source_every_ticks = 0;
  int latency_ticks = 0;
  int sensing = 0;  // 0: the true state; else 1 + 2·position source + measures attitude
  int layouts = 0;  // the plant's and the controller model's rotor layouts (the mixing formulas)

  auto tie() const {
    return std::make_tuple(int(plant), int(actuators), int(mixer), lagged, control_every, dt, int(position), int(attitude), int(position_reaching),
                           int(attitude_reaching), command_filter, position_pieces, attitude_pieces, position_every, attitude_every,
                           delay_steps, imu_every, source_every_ticks, latency_ticks, sensing, layouts);
  }
  bool operator==(const BatchKey& o) const { return tie() == o.tie(); }
  bool operator<(const BatchKey& o) const { return tie() < o.tie(); }
};

/// What of a law decides the program beyond its kind: a composite law's pieces (and power form).
inline int pieces_key(const ChannelLaw<double>& law) {
  if (law.kind != LawKind::composite) return 0;
  const Composite<double>& c = law.composite;
  return 1 + int(c.surface) * 16 + int(c.reaching) * 4 + int(c.power.form);
}

inline BatchKey batch_key(const Scenario<double>& sc, const Controller<double>& ctl) {
  const ControllerConfig<double>& c = ctl.config();
  StackSchedule sch;
  validate(sc.stack, sc.dt, sc.duration, sc.control_every, &sch);
  const PositionSensorParams<double>& ps = sc.stack.position_sensor;
  const int sensing = sc.stack.estimated() ? 1 + 2 * int(ps.kind) + int(ps.attitude) : 0;
  return {sc.plant,
          sc.actuators.model,
          sc.actuators.mixer,
          sc.actuators.model == ActuatorModel::rotors && sc.actuators.motor_time_constant > 0.0,
          sc.control_every,
          sc.dt,
          c.position.kind,
          c.attitude.kind,
          c.position.gftsmc.form,
          c.attitude.gftsmc.form,
          c.command_filter,
          pieces_key(c.position),
          pieces_key(c.attitude),
          sch.position_every,
          sch.attitude_every,
          sch.delay_steps,
          sensing ? sch.imu_every : 0,
          sensing ? sch.source_every_ticks : 0,
          sensing ? sch.latency_ticks : 0,
          sensing,
          int(sc.vehicle.layout) + 2 * int(ctl.model().layout)};
}

/// Sizes of the structures a batch kernel built in another translation unit (another ISA) reads
/// and writes: the caller refuses a kernel whose signature differs from its own.
inline std::size_t batch_layout_signature() {
  return sizeof(Scenario<double>) * 1000003u + sizeof(Controller<double>) * 1009u + sizeof(SimOutcome<double>) * 31u +
         sizeof(ControlOutput<double>) * 7919u + sizeof(ReferenceSample<double>) * 104729u + sizeof(LogSample<double>) * 13u +
         alignof(Scenario<double>) + alignof(SimOutcome<double>);
}

namespace batch_detail {

template <class P> void put(P& dst, int j, double v) { lanes::set_lane(dst, j, v); }
template <class P, int n> void put(Eigen::Matrix<P, n, 1>& dst, int j, const Eigen::Matrix<double, n, 1>& v) {
  for (int i = 0; i < n; ++i) lanes::set_lane(dst[i], j, v[i]);
}
template <class P, int n> Eigen::Matrix<double, n, 1> take(const Eigen::Matrix<P, n, 1>& v, int j) {
  Eigen::Matrix<double, n, 1> r;
  for (int i = 0; i < n; ++i) r[i] = lanes::lane(v[i], j);
  return r;
}

// One field list per structure: lane j of the pack structure from a scalar one.
template <class P> void put(QuadParams<P>& d, int j, const QuadParams<double>& s) {
  put(d.mass, j, s.mass), put(d.gravity, j, s.gravity), put(d.arm_length, j, s.arm_length);
  put(d.Ixx, j, s.Ixx), put(d.Iyy, j, s.Iyy), put(d.Izz, j, s.Izz), put(d.rotor_inertia, j, s.rotor_inertia);
  put(d.thrust_coeff, j, s.thrust_coeff), put(d.drag_coeff, j, s.drag_coeff);
  put(d.air_drag_linear, j, s.air_drag_linear), put(d.air_drag_quadratic, j, s.air_drag_quadratic);
  put(d.thrust_coeff_linear, j, s.thrust_coeff_linear), put(d.drag_coeff_linear, j, s.drag_coeff_linear);
  put(d.air_drag_axial, j, s.air_drag_axial);
  for (int i = 0; i < 4; ++i) put(d.rotor_efficiency[i], j, s.rotor_efficiency[i]);
  d.layout = s.layout;  // one per pack (batch_key)
}
template <class P> void put(ActuatorParams<P>& d, int j, const ActuatorParams<double>& s) {
  d.model = s.model, d.mixer = s.mixer;
  put(d.omega_min, j, s.omega_min), put(d.omega_max, j, s.omega_max), put(d.motor_time_constant, j, s.motor_time_constant);
}
template <class P> void put(GFTSMC<P>& d, int j, const GFTSMC<double>& s) {
  for_each_gain(d, s, [j](auto& a, const auto& b) { put(a, j, b); });
}
template <class P> void put(NTSMC<P>& d, int j, const NTSMC<double>& s) {
  for_each_gain(d, s, [j](auto& a, const auto& b) { put(a, j, b); });
}
template <class P> void put(SMC<P>& d, int j, const SMC<double>& s) {
  for_each_gain(d, s, [j](auto& a, const auto& b) { put(a, j, b); });
}
template <class P> void put(PID<P>& d, int j, const PID<double>& s) {
  for_each_gain(d, s, [j](auto& a, const auto& b) { put(a, j, b); });
}
template <class P> void put(STSMC<P>& d, int j, const STSMC<double>& s) {
  for_each_gain(d, s, [j](auto& a, const auto& b) { put(a, j, b); });
}
template <class P> void put(Composite<P>& d, int j, const Composite<double>& s) {
  for_each_gain(d, s, [j](auto& a, const auto& b) { put(a, j, b); });
}
template <class P> void put(Mellinger<P>& d, int j, const Mellinger<double>& s) {
  for_each_gain(d, s, [j](auto& a, const auto& b) { put(a, j, b); });
}
template <class P> void put(SE3<P>& d, int j, const SE3<double>& s) {
  for_each_gain(d, s, [j](auto& a, const auto& b) { put(a, j, b); });
}
template <class P> void put(INDI<P>& d, int j, const INDI<double>& s) {
  for_each_gain(d, s, [j](auto& a, const auto& b) { put(a, j, b); });
}
template <class P> void put(L1<P>& d, int j, const L1<double>& s) {
  for_each_gain(d, s, [j](auto& a, const auto& b) { put(a, j, b); });
}
template <class P> void put(ChannelLaw<P>& d, int j, const ChannelLaw<double>& s) {
  d.kind = s.kind;
  put(d.gftsmc, j, s.gftsmc), put(d.ntsmc, j, s.ntsmc), put(d.smc, j, s.smc), put(d.pid, j, s.pid);
  put(d.stsmc, j, s.stsmc), put(d.composite, j, s.composite), put(d.mellinger, j, s.mellinger), put(d.se3, j, s.se3);
  put(d.indi, j, s.indi), put(d.l1, j, s.l1);
}
/// A loop's law: the library's ChannelLaw, or a user's law whose for_each_gain lists its fields.
template <class P> void put_law(ChannelLaw<P>& d, int j, const ChannelLaw<double>& s) { put(d, j, s); }
template <template <class> class L, class P> void put_law(L<P>& d, int j, const L<double>& s) {
  for_each_gain(d, s, [j](auto& a, const auto& b) { put(a, j, b); });
}
template <class P, template <class> class L> void put(ControllerConfig<P, L<P>>& d, int j, const ControllerConfig<double, L<double>>& s) {
  put_law(d.position, j, s.position), put_law(d.attitude, j, s.attitude);
  put(d.thrust_floor, j, s.thrust_floor), put(d.max_tilt, j, s.max_tilt), put(d.max_thrust, j, s.max_thrust);
  d.command_filter = s.command_filter;
  put(d.filter_natural_freq, j, s.filter_natural_freq), put(d.filter_damping, j, s.filter_damping);
  put(d.pid_feedforward, j, s.pid_feedforward);
  put(d.position_observer_bandwidth, j, s.position_observer_bandwidth);
  put(d.attitude_observer_bandwidth, j, s.attitude_observer_bandwidth);
}
template <class P> void put(MetricSettings<P>& d, int j, const MetricSettings<double>& s) {
  put(d.tol_position, j, s.tol_position), put(d.tol_yaw, j, s.tol_yaw);
  put(d.error_window_start, j, s.error_window_start), put(d.error_window_end, j, s.error_window_end);
  put(d.variation_window_start, j, s.variation_window_start), put(d.variation_window_end, j, s.variation_window_end);
  put(d.chatter_frequency, j, s.chatter_frequency);
}
template <class P> void put(ImuParams<P>& d, int j, const ImuParams<double>& s) {
  put(d.rate, j, s.rate), put(d.gyro_noise_density, j, s.gyro_noise_density), put(d.gyro_bias_random_walk, j, s.gyro_bias_random_walk);
  put(d.gyro_turn_on_bias, j, s.gyro_turn_on_bias), put(d.gyro_range, j, s.gyro_range);
  put(d.accel_noise_density, j, s.accel_noise_density), put(d.accel_bias_random_walk, j, s.accel_bias_random_walk);
  put(d.accel_turn_on_bias, j, s.accel_turn_on_bias), put(d.accel_range, j, s.accel_range);
}
template <class P> void put(PositionSensorParams<P>& d, int j, const PositionSensorParams<double>& s) {
  d.kind = s.kind, d.attitude = s.attitude;
  put(d.rate, j, s.rate), put(d.latency, j, s.latency), put(d.position_noise, j, s.position_noise);
  put(d.velocity_noise, j, s.velocity_noise), put(d.attitude_noise, j, s.attitude_noise);
}
template <class P> void put(EstimatorParams<P>& d, int j, const EstimatorParams<double>& s) {
  d.kind = s.kind;
  put(d.initial_position_sigma, j, s.initial_position_sigma), put(d.initial_velocity_sigma, j, s.initial_velocity_sigma);
  put(d.initial_attitude_sigma, j, s.initial_attitude_sigma), put(d.gate, j, s.gate), put(d.max_refused_time, j, s.max_refused_time);
}
template <class P> void put(DivergenceBounds<P>& d, int j, const DivergenceBounds<double>& s) {
  put(d.max_position, j, s.max_position), put(d.max_speed, j, s.max_speed), put(d.max_tilt, j, s.max_tilt),
      put(d.max_rate, j, s.max_rate);
}
template <class P> void put(ReferenceSample<P>& d, int j, const ReferenceSample<double>& s) {
  put(d.position, j, s.position), put(d.velocity, j, s.velocity), put(d.acceleration, j, s.acceleration);
  put(d.yaw, j, s.yaw), put(d.yaw_rate, j, s.yaw_rate), put(d.yaw_acceleration, j, s.yaw_acceleration);
}

inline bool same_reference(const Reference<double>& a, const Reference<double>& b) {
  return a.kind == b.kind && a.amplitude == b.amplitude && a.angular_rate == b.angular_rate && a.climb_rate == b.climb_rate &&
         a.center == b.center && a.yaw == b.yaw && a.samples == b.samples;
}

template <class P, int n> void keep_where(lanes::Mask<P> m, Eigen::Matrix<P, n, 1>& dst, const Eigen::Matrix<P, n, 1>& src) {
  for (int i = 0; i < n; ++i) dst[i] = lanes::select<P>(m, src[i], dst[i]);
}

}  // namespace batch_detail

/// Runs up to width(P) runs in one pack. All runs must share batch_key() and have passed
/// validate(scenario) and controller.validate(). A lane whose run stops (diverged or finished)
/// keeps its last state and is left out of every later metric; the other lanes are unaffected.
/// Each lane's outcome depends only on its own run: packing order and pack mates do not matter.
/// `L` is the law's template: the library's ChannelLaw, or a user's law written on scalars or packs
/// (with its for_each_gain; examples/my_law.hpp).
template <class P, template <class> class L = ChannelLaw> class BatchLoop {
 public:
  static constexpr int N = lanes::width<P>;
  using M = lanes::Mask<P>;
  using ScalarController = Controller<double, L<double>>;

  BatchLoop(const Scenario<double>* const* scenarios, const ScalarController* const* controllers, int count)
      : count_(count < 1 ? 1 : (count > N ? N : count)) {
    ControllerConfig<P, L<P>> config;
    QuadParams<P> model;
    for (int j = 0; j < N; ++j) {
      const int r = j < count_ ? j : count_ - 1;  // spare lanes repeat the last run; their results are dropped
      sc_[j] = scenarios[r];
      batch_detail::put(config, j, controllers[r]->config());
      batch_detail::put(model, j, controllers[r]->model());
      batch_detail::put(vehicle_, j, sc_[j]->vehicle);
      batch_detail::put(actuators_, j, sc_[j]->actuators);
      batch_detail::put(settings_, j, sc_[j]->metrics);
      batch_detail::put(bounds_, j, sc_[j]->bounds);
    }
    controller_ = Controller<P, L<P>>(config, model);
    factors_ = VehicleFactors<P>(vehicle_);
  }

  /// Runs every lane to its end and writes the first `count` outcomes.
  void run(SimOutcome<double>* out) {
    const Scenario<double>& s0 = *sc_[0];
    const double dt = s0.dt;
    StackSchedule sch;  // shared by every lane (batch_key)
    validate(s0.stack, dt, s0.duration, s0.control_every, &sch);
    const bool estimated = s0.stack.estimated();
    const bool rotors = s0.actuators.model == ActuatorModel::rotors;
    const bool lagged = rotors && s0.actuators.motor_time_constant > 0.0;
    bool shared_reference = true;
    long long n_steps[N];
    P t_on, hover;
    Vec12<P> x;
    for (int j = 0; j < N; ++j) {
      shared_reference = shared_reference && batch_detail::same_reference(sc_[j]->reference, s0.reference);
      n_steps[j] = sc_[j]->steps();
      lanes::set_lane(t_on, j, sc_[j]->disturbance.enabled ? sc_[j]->disturbance.t_on : std::numeric_limits<double>::infinity());
      lanes::set_lane(hover, j, rotors ? sc_[j]->vehicle.hover_rotor_speed() : 0.0);
      batch_detail::put(x, j, sc_[j]->initial_state);
      running_[j] = true;
      outcome_[j] = SimOutcome<double>{};
    }
    MetricsAccumulator<P> acc(settings_, t_on, P(dt));
    Vec4<P> omega = Vec4<P>::Constant(hover), omega_target = omega, U_plant = Vec4<P>::Zero();
    P Omega_r_prev = omega_r(omega, vehicle_.layout);
    M saturated = false;
    ControlOutput<P> ctl;
    ReferenceSample<P> ref;
    DisturbanceCache<double> noise[N];
    WindState wind[N];
    bool any_wind = false;
    for (int j = 0; j < N; ++j) {
      wind[j] = WindState(sc_[j]->wind);
      any_wind = any_wind || wind[j].active();
    }
    long long recheck[N];  // the step at which each lane's disturbance may change next
    Vec6<P> d = Vec6<P>::Zero();
    for (int j = 0; j < N; ++j) recheck[j] = 0;
    alive_ = M(true);
    // the flight loop (docs/theory.md#flight-loop), as ClosedLoop runs it
    Vec4<P> U_cmd = Vec4<P>::Zero();
    P gravity;
    for (int j = 0; j < N; ++j) {
      lanes::set_lane(U_cmd[0], j, sc_[j]->vehicle.mass * sc_[j]->vehicle.gravity);  // hovering before t = 0
      lanes::set_lane(gravity, j, sc_[j]->vehicle.gravity);
    }
    constexpr int kPending = 66;
    long long pending_due[kPending];
    Vec4<P> pending_U[kPending];
    int pending_head = 0, pending_count = 0;
    ReferenceSample<P> ref_position;
    SensorModels<double> sensors[N];
    ErrorStateKalmanFilter<P> est;
    PositionSample<P> in_flight[kMaxInFlight];
    int in_flight_head = 0, in_flight_count = 0;
    long long estimate_tick = -1;
    Vec12<P> xe_estimate = Vec12<P>::Zero();
    if (estimated) {
      ImuParams<P> imu;
      PositionSensorParams<P> ps;
      EstimatorParams<P> ep;
      P refused;
      Vec3<P> p0, v0;
      Vec4<P> q0;
      for (int j = 0; j < N; ++j) {
        const FlightStack<double>& st = sc_[j]->stack;
        sensors[j] = SensorModels<double>(st, sch, dt);
        batch_detail::put(imu, j, st.imu), batch_detail::put(ps, j, st.position_sensor), batch_detail::put(ep, j, st.estimator);
        lanes::set_lane(refused, j, st.estimator.max_refused_time * st.position_sensor.rate);
        Vec3<double> pj, vj;
        Vec4<double> qj;
        sensors[j].initial_estimate(sc_[j]->initial_state, pj, vj, qj);
        batch_detail::put(p0, j, pj), batch_detail::put(v0, j, vj), batch_detail::put(q0, j, qj);
      }
      est.reset(ep, imu, ps, P(double(sch.imu_every) * dt), sch.latency_ticks, p0, v0, q0, gravity, refused);
    }

    for (long long k = 0;; ++k) {
      const double t = double(k) * dt;  // k·dt as the scalar engine computes it
      if (shared_reference) {
        const ReferenceSample<double> r = s0.reference.evaluate(t);
        ref.position = r.position.template cast<P>(), ref.velocity = r.velocity.template cast<P>();
        ref.acceleration = r.acceleration.template cast<P>();
        ref.yaw = r.yaw, ref.yaw_rate = r.yaw_rate, ref.yaw_acceleration = r.yaw_acceleration;
      } else {
        for (int j = 0; j < N; ++j) batch_detail::put(ref, j, sc_[j]->reference.evaluate(t));
      }
      if (estimated && k % sch.imu_every == 0) {  // an IMU tick: ClosedLoop::sense, lane by lane for the sensors
        const long long tick = k / sch.imu_every;
        if (tick == 0) {
          for (int j = 0; j < N; ++j) sensors[j].start(batch_detail::take(x, j), s0.plant);
        } else {
          ImuSample<P> sample;
          for (int j = 0; j < N; ++j) {
            const ImuSample<double> sj = running_[j] ? sensors[j].imu(tick, batch_detail::take(x, j), s0.plant, sc_[j]->vehicle.gravity)
                                                     : ImuSample<double>{};
            batch_detail::put(sample.gyro, j, sj.gyro), batch_detail::put(sample.accel, j, sj.accel);
          }
          est.push(tick, sample);
        }
        if (tick % sch.source_every_ticks == 0) {
          PositionSample<P>& m = in_flight[(in_flight_head + in_flight_count) % kMaxInFlight];
          ++in_flight_count;
          m.tick = tick;
          for (int j = 0; j < N; ++j) {
            const PositionSample<double> mj = sensors[j].position(tick, batch_detail::take(x, j));
            batch_detail::put(m.position, j, mj.position), batch_detail::put(m.velocity, j, mj.velocity);
            batch_detail::put(m.attitude, j, mj.attitude);
          }
        }
        while (in_flight_count > 0 && in_flight[in_flight_head].tick + sch.latency_ticks == tick) {
          est.fuse(in_flight[in_flight_head], alive_);
          in_flight_head = (in_flight_head + 1) % kMaxInFlight, --in_flight_count;
        }
        const M not_finite = alive_ && !est.covariance_finite();
        retire(not_finite, k, DivergenceReason::estimator_not_finite, dt);
        retire(alive_ && est.refused_too_long(), k, DivergenceReason::estimator_refused, dt);
      }
      const bool position_due = k % sch.position_every == 0, attitude_due = k % sch.attitude_every == 0;
      if (position_due || attitude_due) {
        Vec12<P> xe = x;
        if (!estimated) {
          xe.template segment<3>(9) = euler_rates_of(x, s0.plant);
        } else if (est.newest() == estimate_tick) {
          xe = xe_estimate;
        } else {  // ClosedLoop::controller_input: a new estimate once per IMU tick
          estimate_tick = est.newest();
          Vec3<P> p, v, w;
          Vec4<P> q;
          est.present(p, v, q, w);
          const Vec3<P> eta = rot::euler(q);
          xe.template head<3>() = p, xe.template segment<3>(3) = eta, xe.template segment<3>(6) = v;
          xe.template segment<3>(9) = euler_rates(eta[0], eta[1], w);
          const Vec4<P> q_true = rot::from_euler<P>(x[idx::phi], x[idx::theta], x[idx::psi]);
          acc.add_estimate(p - x.template head<3>(), v - x.template segment<3>(6), rot::log(rot::multiply(rot::conjugate(q_true), q)), alive_);
          xe_estimate = xe;
        }
        M accepted = Controller<P, L<P>>::accepts(xe, Omega_r_prev);
        controller_.measure_rotor_speeds(omega);  // the rotors' present speeds (INDI's motor-speed feedback)
        if (sch.position_every == sch.attitude_every) {
          controller_.compute(xe, ref, Omega_r_prev, P(dt * double(sch.attitude_every)), ctl);
        } else {
          if (position_due) {
            controller_.compute_position(xe, ref, P(dt * double(sch.position_every)), ctl);
            ref_position = ref;
          }
          controller_.compute_attitude(xe, ref_position, Omega_r_prev, P(dt * double(sch.attitude_every)), ctl);
        }
        accepted = accepted && detail::all_finite(ctl.U);
        // Nothing non-finite is ever applied: a refused lane stops before this sample.
        retire(alive_ && !accepted, k, DivergenceReason::controller, dt);
        if (sch.delay_steps == 0) {
          U_cmd = ctl.U;
          command_rotors(ctl.U, factors_, controller_.model_factors(), actuators_, lagged, omega, omega_target, saturated);
          Omega_r_prev = omega_r(omega, vehicle_.layout);
        } else {
          const int slot = (pending_head + pending_count) % kPending;
          pending_due[slot] = k + sch.delay_steps, pending_U[slot] = ctl.U, ++pending_count;
        }
      }
      while (pending_count > 0 && pending_due[pending_head] == k) {  // a delayed command reaches the motors
        U_cmd = pending_U[pending_head];
        command_rotors(U_cmd, factors_, controller_.model_factors(), actuators_, lagged, omega, omega_target, saturated);
        Omega_r_prev = omega_r(omega, vehicle_.layout);
        pending_head = (pending_head + 1) % kPending, --pending_count;
      }
      U_plant = plant_input(U_cmd, omega, vehicle_, s0.actuators.model);
      retire(alive_ && !(detail::all_finite(omega) && detail::all_finite(U_plant)), k, DivergenceReason::controller, dt);
      acc.add(P(t), tracking_error(x, ref), U_plant, omega, saturated, ctl.tilt_limited, alive_);
      acc.add_command(P(t), U_cmd, omega_target, alive_);
      for (int j = 0; j < N; ++j)
        if (running_[j] && k == n_steps[j]) finish(j, k, dt, SimStatus::ok, DivergenceReason::none);
      if (!lanes::any(alive_)) break;

      for (int j = 0; j < N; ++j) {  // the wind of docs/theory.md#disturbances is held: refresh a lane only when it can change
        if (!running_[j] || k < recheck[j]) continue;
        const DisturbanceParams<double>& w = sc_[j]->disturbance;
        batch_detail::put(d, j, noise[j].get(w, t));
        const double ahead = (w.holds_until(t) - t) / dt;
        recheck[j] = ahead > 1e15 ? std::numeric_limits<long long>::max() : k + std::max(1LL, static_cast<long long>(ahead) - 1);
      }
      Vec3<P> air = Vec3<P>::Zero();  // each lane's air velocity: per-lane scalar work, like the noise
      if (any_wind)
        for (int j = 0; j < N; ++j) batch_detail::put(air, j, wind[j].velocity(t));
      Vec4<P> omega_next = omega;
      const Vec12<P> x_next = step_plant(x, U_plant, omega_next, omega_target, d, vehicle_, factors_, s0.plant, lagged,
                                         actuators_.motor_time_constant, P(dt), air);
      const M bad = alive_ && leaves_bounds(x_next, bounds_);
      if (lanes::any(bad)) {
        for (int j = 0; j < N; ++j) {
          if (!lanes::lane(bad, j)) continue;
          const DivergenceReason why = detail::check_state(batch_detail::take(x_next, j), sc_[j]->bounds);
          finish(j, k, dt, SimStatus::diverged, why == DivergenceReason::none ? DivergenceReason::non_finite : why);
        }
      }
      batch_detail::keep_where(alive_, x, x_next);  // stopped lanes keep their last valid state
      batch_detail::keep_where(alive_, omega, omega_next);
      if (any_wind)
        for (int l = 0; l < N; ++l)
          if (running_[l]) wind[l].advance(dt, batch_detail::take(Vec3<P>(x.template segment<3>(6)), l), double(k + 1) * dt);
      if (!lanes::any(alive_)) break;
    }
    for (int j = 0; j < count_; ++j) {
      outcome_[j].metrics = acc.lane(j).result();
      out[j] = outcome_[j];
    }
  }

 private:
  /// Lane j stops after sample k was recorded (finished, or its next step left the bounds).
  void finish(int j, long long k, double dt, SimStatus status, DivergenceReason reason) {
    running_[j] = false;
    lanes::set_lane(alive_, j, false);
    outcome_[j].status = status;
    outcome_[j].reason = reason;
    outcome_[j].stop_time = double(k) * dt;
    outcome_[j].samples = k + 1;
  }
  /// The lanes in `m` stop before sample k (the controller refused it): the last valid sample is k − 1.
  void retire(M m, long long k, DivergenceReason reason, double dt) {
    if (!lanes::any(m)) return;
    for (int j = 0; j < N; ++j) {
      if (!lanes::lane(m, j)) continue;
      running_[j] = false;
      lanes::set_lane(alive_, j, false);
      outcome_[j].status = SimStatus::diverged;
      outcome_[j].reason = reason;
      outcome_[j].stop_time = k > 0 ? double(k - 1) * dt : 0.0;
      outcome_[j].samples = k;
    }
  }

  int count_;
  const Scenario<double>* sc_[N];
  Controller<P, L<P>> controller_;
  QuadParams<P> vehicle_;
  VehicleFactors<P> factors_;
  ActuatorParams<P> actuators_;
  MetricSettings<P> settings_;
  DivergenceBounds<P> bounds_;
  bool running_[N];
  M alive_ = M(true);
  SimOutcome<double> outcome_[N];
};

/// Runs `n` runs in packs of width(P), in the order given (run i is lane i % width of pack
/// i / width). Every run must share batch_key() with the others and be valid.
template <class P, template <class> class L = ChannelLaw>
void run_packed(const Scenario<double>* const* scenarios, const Controller<double, L<double>>* const* controllers, std::size_t n,
                SimOutcome<double>* out) {
  constexpr int N = lanes::width<P>;
  for (std::size_t first = 0; first < n; first += N) {
    const int count = static_cast<int>(n - first < std::size_t(N) ? n - first : std::size_t(N));
    BatchLoop<P, L> loop(scenarios + first, controllers + first, count);
    loop.run(out + first);
  }
}

}  // namespace quadsmc
