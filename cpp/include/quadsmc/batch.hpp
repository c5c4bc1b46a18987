// The batch engine of docs/theory.md §12: a pack of vehicles (one per SIMD lane) runs the closed loop
// of §8 in lock-step. Each lane has its own vehicle, gains, initial state, reference, disturbance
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
  bool lagged;
  int control_every;
  double dt;
  LawKind position, attitude;
  Reaching position_reaching, attitude_reaching;
  bool command_filter;
  int position_pieces, attitude_pieces;  // a composite law's surface and reaching law (pieces_key)

  bool operator==(const BatchKey& o) const {
    return plant == o.plant && actuators == o.actuators && lagged == o.lagged && control_every == o.control_every && dt == o.dt &&
           position == o.position && attitude == o.attitude && position_reaching == o.position_reaching &&
           attitude_reaching == o.attitude_reaching && command_filter == o.command_filter &&
           position_pieces == o.position_pieces && attitude_pieces == o.attitude_pieces;
  }
  bool operator<(const BatchKey& o) const {
    const auto tie = [](const BatchKey& k) {
      return std::make_tuple(int(k.plant), int(k.actuators), k.lagged, k.control_every, k.dt, int(k.position), int(k.attitude),
                             int(k.position_reaching), int(k.attitude_reaching), k.command_filter, k.position_pieces,
                             k.attitude_pieces);
    };
    return tie(*this) < tie(o);
  }
};

/// What of a law decides the program beyond its kind: a composite law's pieces (and power form).
inline int pieces_key(const ChannelLaw<double>& law) {
  if (law.kind != LawKind::composite) return 0;
  const Composite<double>& c = law.composite;
  return 1 + int(c.surface) * 16 + int(c.reaching) * 4 + int(c.power.form);
}

inline BatchKey batch_key(const Scenario<double>& sc, const Controller<double>& ctl) {
  const ControllerConfig<double>& c = ctl.config();
  return {sc.plant,
          sc.actuators.model,
          sc.actuators.model == ActuatorModel::rotors && sc.actuators.motor_time_constant > 0.0,
          sc.control_every,
          sc.dt,
          c.position.kind,
          c.attitude.kind,
          c.position.gftsmc.reaching,
          c.attitude.gftsmc.reaching,
          c.command_filter,
          pieces_key(c.position),
          pieces_key(c.attitude)};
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
}
template <class P> void put(ActuatorParams<P>& d, int j, const ActuatorParams<double>& s) {
  d.model = s.model;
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
template <class P> void put(ChannelLaw<P>& d, int j, const ChannelLaw<double>& s) {
  d.kind = s.kind;
  put(d.gftsmc, j, s.gftsmc), put(d.ntsmc, j, s.ntsmc), put(d.smc, j, s.smc), put(d.pid, j, s.pid);
  put(d.stsmc, j, s.stsmc), put(d.composite, j, s.composite);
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
    const int every = s0.control_every;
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
    P Omega_r_prev = omega_r(omega);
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
      if (k % every == 0) {
        Vec12<P> xe = x;
        xe.template segment<3>(9) = euler_rates_of(x, s0.plant);
        M accepted = Controller<P, L<P>>::accepts(xe, Omega_r_prev);
        controller_.compute(xe, ref, Omega_r_prev, P(dt * double(every)), ctl);
        accepted = accepted && detail::all_finite(ctl.U);
        // Nothing non-finite is ever applied: a refused lane stops before this sample.
        retire(alive_ && !accepted, k, DivergenceReason::controller, dt);
        command_rotors(ctl.U, factors_, controller_.model_factors(), actuators_, lagged, omega, omega_target, saturated);
        Omega_r_prev = omega_r(omega);
      }
      U_plant = plant_input(ctl.U, omega, vehicle_, s0.actuators.model);
      retire(alive_ && !(detail::all_finite(omega) && detail::all_finite(U_plant)), k, DivergenceReason::controller, dt);
      acc.add(P(t), tracking_error(x, ref), U_plant, omega, saturated, ctl.tilt_limited, alive_);
      for (int j = 0; j < N; ++j)
        if (running_[j] && k == n_steps[j]) finish(j, k, dt, SimStatus::ok, DivergenceReason::none);
      if (!lanes::any(alive_)) break;

      for (int j = 0; j < N; ++j) {  // the wind of docs/theory.md §4 is held: refresh a lane only when it can change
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
