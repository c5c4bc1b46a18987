// quadsmc_closed_loop: the vehicle with its dual-loop controller (docs/theory.md#dual-loop, theory.md#laws and design.md#simulation) as one FMU.
#pragma once

#include "common.hpp"

namespace quadsmc::fmu {

inline const EnumType& stack_preset_enum() {
  static const EnumType e{"quadsmc.StackPreset", {"custom", "crazyflie", "px4", "px4_rtk"}};
  return e;
}
inline const EnumType& estimator_enum() {
  static const EnumType e{"quadsmc.EstimatorKind", {"truth", "eskf"}};
  return e;
}
inline const EnumType& source_enum() {
  static const EnumType e{"quadsmc.PositionSource", {"none", "motion_capture", "gnss"}};
  return e;
}

/// The flight stack's parameters (docs/theory.md#flight-loop); starts: the ideal loop.
template <class Data> void add_stack(TableBuilder<Data>& b, const Data& d) {
  const Causality P = Causality::parameter;
  const FlightStack<double>& st = d.sc.stack;
  b.enumeration("stack.preset", d.stack_preset, stack_preset_enum(),
                "the flight loop (theory.md#stacks): custom takes the stack.* parameters below; a named preset takes its own values "
                "and only stack.seed of them",
                d.aliases[7]);
  b.real("stack.position_rate", st.position_rate, P, "Hz", "position loop rate (0: every control_every-th step)").min = 0;
  b.real("stack.attitude_rate", st.attitude_rate, P, "Hz", "attitude loop rate (0: every control_every-th step)").min = 0;
  b.real("stack.computation_delay", st.computation_delay, P, "s", "from a control sample to its command at the motors").min = 0;
  b.integer("stack.seed", d.stack_seed, P, "sensor noise seed").min = 0;
  b.enumeration("stack.estimator.kind", d.stack_estimator, estimator_enum(),
                "what the controller is fed: the true state or the error-state Kalman filter's estimate", d.aliases[8]);
  add_settings(b, "stack.imu", st.imu);  // the sensors' and the estimator's settings from their one description
  b.enumeration("stack.position_sensor.kind", d.stack_source, source_enum(), "the estimator's position source", d.aliases[9]);
  add_settings(b, "stack.position_sensor", st.position_sensor);
  b.boolean("stack.position_sensor.attitude", d.stack_attitude, P, "the motion capture also reports the attitude");
  add_settings(b, "stack.estimator", st.estimator);
}

struct ClosedLoopModel {
  static constexpr const char* identifier = "quadsmc_closed_loop";
  static constexpr const char* description =
      "Quadrotor with a dual-loop sliding-mode (GFTSMC/NTSMC/SMC) or PID trajectory-tracking controller, RK4 inside";
  static constexpr bool model_exchange = false;  // co-simulation only
  static constexpr std::size_t continuous_states = 0;
  static constexpr bool needs_zero_start = true;  // the reference trajectory is a function of t from 0

  struct Data {
    int aliases[12] = {-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1};  // Integer aliases of the enumerations (-1: unset)
    // parameters
    int controller = 0;
    int gftsmc_reaching = 0;  // Reaching::paper
    int composite_surface = 0, composite_reaching = 0;  // SurfaceKind::linear, ReachingKind::exponential
    int plant = 0;
    int actuator_model = 0;
    int rotor_mixer = 0;  // RotorMixer::clip
    int reference_kind = 0;
    int control_every = 1;
    int seed = 0;
    int turbulence_seed = 0;
    // the flight loop (docs/theory.md#flight-loop): a preset, or the stack.* parameters ("custom")
    int stack_preset = 0, stack_estimator = 0, stack_source = 0, stack_seed = 0;
    bool stack_attitude = false;
    Scenario<double> sc;
    ControllerConfig<double> cfg = default_controller_config<double>(LawKind::gftsmc);
    // inputs
    double wind[3] = {0, 0, 0};
    ReferenceInputs ref;
    // outputs
    double state[12] = {0};
    double U[4] = {0}, omega[4] = {0}, error[4] = {0}, s_position[3] = {0}, s_attitude[3] = {0};
    double estimate[6] = {0};  // the position and attitude the controller was last fed
    int status = 0;
    // runtime
    ClosedLoop<double> loop;
  };

  static const std::vector<Variable>& variables() {
    static const std::vector<Variable> table = [] {
      static const Data d;  // prototype: offsets and start values
      TableBuilder<Data> b(d);
      const Causality P = Causality::parameter, I = Causality::input, O = Causality::output;
      const int* const law_aliases[4] = {&d.aliases[0], &d.aliases[1], &d.aliases[5], &d.aliases[6]};
      add_law_choice(b, d.controller, d.gftsmc_reaching, d.composite_surface, d.composite_reaching, law_aliases);
      b.enumeration("plant", d.plant, plant_enum(), "plant model: paper (eq. 6) or rigid_body (Newton-Euler)", d.aliases[2]);
      add_vehicle(b, "vehicle.", d.sc.vehicle, d.aliases[10]);
      add_air_drag(b, "vehicle.", d.sc.vehicle);
      add_rotor_efficiency(b, "vehicle.", d.sc.vehicle);
      b.enumeration("actuators.model", d.actuator_model, actuator_enum(), "ideal (U exact) or rotors (clipped, lagged)", d.aliases[3]);
      b.real("actuators.omega_min", d.sc.actuators.omega_min, P, "rad/s", "minimum rotor speed").min = 0;
      b.real("actuators.omega_max", d.sc.actuators.omega_max, P, "rad/s", "maximum rotor speed").positive = true;
      b.real("actuators.motor_time_constant", d.sc.actuators.motor_time_constant, P, "s", "first-order motor lag (0: none)").min = 0;
      b.enumeration("actuators.mixer", d.rotor_mixer, mixer_enum(),
                    "rotors: clip each speed, or prioritized (thrust kept, moments reduced to fit)", d.aliases[11]);
      b.real("dt", d.sc.dt, P, "s", "internal RK4 step and sample grid; any communication step is taken (docs/design.md#fmu-semantics)").positive = true;
      b.integer("control_every", d.control_every, P, "the controller runs every n-th internal step").min = 1;
      for (int i = 0; i < 12; ++i)
        b.real(std::string("initial_state.") + state_names[i], d.sc.initial_state[i], P, state_units[i],
               std::string("initial ") + state_descriptions[i]);
      b.boolean("disturbance.enabled", d.sc.disturbance.enabled, P, "switch the built-in wind on");
      b.real("disturbance.t_on", d.sc.disturbance.t_on, P, "s", "wind onset").min = 0;
      {
        Variable& v = b.real("disturbance.t_off", d.sc.disturbance.t_off, P, "s", "wind end (infinite or the largest double: never)");
        v.min = 0;
        v.allow_inf = true;
      }
      b.real3("disturbance.steady_position", d.sc.disturbance.steady_position.data(), P, "m/s2", "steady wind acceleration (x, y, z)");
      b.real("disturbance.sigma_position", d.sc.disturbance.sigma_position, P, "m/s2", "wind noise standard deviation").min = 0;
      b.real3("disturbance.steady_attitude", d.sc.disturbance.steady_attitude.data(), P, "rad/s2", "steady angular disturbance");
      b.real("disturbance.sigma_attitude", d.sc.disturbance.sigma_attitude, P, "rad/s2", "angular noise standard deviation").min = 0;
      b.real("disturbance.sample_time", d.sc.disturbance.sample_time, P, "s", "noise hold time").positive = true;
      b.integer("disturbance.seed", d.seed, P, "noise seed").min = 0;
      // the air's velocity (docs/theory.md#wind), acting through vehicle.air_drag_* (theory.md#air-drag)
      const WindField& w = d.sc.wind;
      b.real3("wind.steady", w.steady.data(), P, "m/s", "steady air velocity (x, y, z), through the air drag", false, -100, 100);
      b.boolean("wind.turbulence.enabled", w.turbulence.enabled, P, "Dryden turbulence (MIL-HDBK-1797, low altitude) on");
      b.real("wind.turbulence.altitude", w.turbulence.altitude, P, "m", "altitude for the length scales, (0, 304.8]").positive = true;
      b.real("wind.turbulence.wind_speed_6m", w.turbulence.wind_speed_6m, P, "m/s",
             "wind speed at 6 m: light 7.72, moderate 15.4, severe 23.2").min = 0;
      b.real("wind.turbulence.airspeed_floor", w.turbulence.airspeed_floor, P, "m/s", "least airspeed in the filters (hover)").min = 0.1;
      b.real("wind.turbulence.sample_time", w.turbulence.sample_time, P, "s", "the turbulence is advanced and held at this period").positive = true;
      b.integer("wind.turbulence.seed", d.turbulence_seed, P, "turbulence seed").min = 0;
      b.boolean("wind.gust.enabled", w.gust.enabled, P, "a discrete 1 - cos gust on");
      b.real3("wind.gust.amplitude", w.gust.amplitude.data(), P, "m/s", "gust amplitude (x, y, z)", false, -100, 100);
      b.real("wind.gust.length", w.gust.length, P, "m", "gust length d_m").positive = true;
      b.real("wind.gust.start", w.gust.start, P, "s", "gust start").min = 0;
      b.real("wind.gust.speed", w.gust.speed, P, "m/s", "speed at which the vehicle meets the gust").positive = true;
      b.enumeration("reference.kind", d.reference_kind, reference_enum(), "reference trajectory; external: from the ref.* inputs", d.aliases[4]);
      b.real("reference.amplitude", d.sc.reference.amplitude, P, "m", "A");
      b.real("reference.angular_rate", d.sc.reference.angular_rate, P, "rad/s", "omega");
      b.real("reference.climb_rate", d.sc.reference.climb_rate, P, "m/s", "v_z of the spiral");
      b.real3("reference.center", d.sc.reference.center.data(), P, "m", "offset / hover point");
      b.real("reference.yaw", d.sc.reference.yaw, P, "rad", "psi_0");
      add_stack(b, d);
      add_controller(b, d.cfg);
      b.real3("wind", d.wind, I, "m/s2", "external disturbance acceleration added to the built-in one (wind.* is the air velocity)");
      add_reference_inputs(b, d.ref, "external reference (reference.kind = external):");
      for (int i = 0; i < 12; ++i) b.real(state_names[i], d.state[i], O, state_units[i], state_descriptions[i]);
      add_outputs_U(b, d.U, d.omega);
      const char* en[4] = {"ex", "ey", "ez", "epsi"};
      const char* eu[4] = {"m", "m", "m", "rad"};
      for (int i = 0; i < 4; ++i) b.real(en[i], d.error[i], O, eu[i], std::string("tracking error ") + en[i] + " = actual - reference");
      b.real3("s_position", d.s_position, O, "", "sliding variables of the position loop (PID: integrators)");
      b.real3("s_attitude", d.s_attitude, O, "", "sliding variables of the attitude loop (PID: integrators)");
      for (int i = 0; i < 6; ++i)
        b.real(std::string("estimate.") + state_names[i], d.estimate[i], O, state_units[i],
               std::string("what the controller was last fed of ") + state_descriptions[i] + " (the estimator's, on a sensed stack)");
      b.add("status", &d.status, Type::integer, O, "", "0 running, 1 diverged (the run stopped)");
      return b.take();
    }();
    return table;
  }

  static ReferenceSample<double> external_reference(const Data& d) { return d.ref.sample(); }

  static void publish(Data& d) {
    const ClosedLoop<double>& l = d.loop;
    copy(d.state, l.state().data(), 12);
    copy(d.U, l.applied_input().data(), 4);
    copy(d.omega, l.rotor_speeds().data(), 4);
    copy(d.error, l.error().data(), 4);
    copy(d.s_position, l.control().s_position.data(), 3);
    copy(d.s_attitude, l.control().s_attitude.data(), 3);
    copy(d.estimate, l.controller_state().data(), 6);
    d.status = l.status() == SimStatus::ok ? 0 : 1;
  }

  /// Builds the run from the parameters (exit of initialization mode).
  static Check initialize(Data& d, double /*start_time*/) {
    Scenario<double> sc = d.sc;
    sc.plant = d.plant == 0 ? PlantModel::paper : PlantModel::rigid_body;
    sc.actuators.model = d.actuator_model == 0 ? ActuatorModel::ideal : ActuatorModel::rotors;
    sc.actuators.mixer = d.rotor_mixer == 0 ? RotorMixer::clip : RotorMixer::prioritized;
    sc.reference.kind = reference_kind(d.reference_kind);
    sc.reference.samples = nullptr;
    sc.control_every = d.control_every;
    sc.disturbance.seed = static_cast<std::uint64_t>(d.seed);
    sc.wind.turbulence.seed = static_cast<std::uint64_t>(d.turbulence_seed);
    // the FMU runs as long as the master steps it; the stack's latencies are checked against a
    // horizon of 1e4 s (or 1e9 steps)
    sc.duration = std::min(1e4, 1e9 * sc.dt);
    if (d.stack_preset > 0) {
      static const FlightStack<double> presets[] = {Stacks<double>::crazyflie(), Stacks<double>::px4(), Stacks<double>::px4_rtk()};
      sc.stack = presets[d.stack_preset - 1];
    } else {
      sc.stack.estimator.kind = static_cast<EstimatorKind>(d.stack_estimator);
      sc.stack.position_sensor.kind = static_cast<PositionSource>(d.stack_source);
      sc.stack.position_sensor.attitude = d.stack_attitude;
    }
    sc.stack.seed = static_cast<std::uint64_t>(d.stack_seed);
    ControllerConfig<double> cfg = d.cfg;
    choose_law(cfg, d.controller, d.gftsmc_reaching, d.composite_surface, d.composite_reaching);
    Check c = validate(sc);
    if (!c) return c;
    // the rotors' efficiencies are the plant's (docs/theory.md#rotor-efficiency), like its air drag: the
    // controller's mixer assumes rotors as identified
    QuadParams<double> model = sc.vehicle;
    model.rotor_efficiency = {1.0, 1.0, 1.0, 1.0};
    Controller<double> ctl(cfg, model);
    c = ctl.validate();
    if (!c) return c;
    d.loop = ClosedLoop<double>(sc, ctl);
    const ReferenceSample<double> ext = external_reference(d);
    d.loop.sample(sc.reference.kind == ReferenceKind::external ? &ext : nullptr);
    publish(d);
    return c;
  }

  static double internal_step(const Data& d) { return d.loop.scenario().dt; }

  /// Advances to t + h (t from the start): every internal sample of the grid k·dt up to t + h,
  /// so the controller's sampling stays as specified whatever the communication step. When
  /// t + h falls between two samples the outputs are the state a shorter RK4 step reaches
  /// there (with the held command), and the loop itself stays on its grid; inputs set at such a
  /// point act from the sample before it. Returns false (with `why`) when the run diverged.
  static bool step(Data& d, double t, double h, const char*& why) {
    const bool external = d.loop.scenario().reference.kind == ReferenceKind::external;
    const ReferenceSample<double> ext = external_reference(d);
    const Vec3<double> wind(d.wind[0], d.wind[1], d.wind[2]);
    const double dt = d.loop.scenario().dt, end = t + h;
    const long long last = samples_through(end, dt) - 1;  // the last sample at or before t + h
    while (d.loop.step_index() < last) {
      if (!d.loop.advance(wind) || !d.loop.sample(external ? &ext : nullptr)) {
        publish(d);
        why = to_string(d.loop.reason());
        return false;
      }
    }
    publish(d);
    const double rest = end - d.loop.time();
    if (rest > grid_snap * dt) {
      const Vec12<double> x = d.loop.state_after(rest, wind);
      copy(d.state, x.data(), 12);
      const ReferenceSample<double> r = external ? ext : d.loop.scenario().reference.evaluate(end);
      const Vec4<double> e = tracking_error(x, r);
      copy(d.error, e.data(), 4);
    }
    return true;
  }

  static void refresh_outputs(Data&) {}
  static void inputs_changed(Data&) {}
  /// Outputs change only in doStep: the wind and external reference inputs act through it.
  static bool feeds_through(const Variable&, const Variable&) { return false; }
  /// The first outputs come from the parameters and the inputs at the start.
  static bool initial_dependency(const Variable&, const Variable& v) { return v.causality != Causality::output; }
};

}  // namespace quadsmc::fmu
