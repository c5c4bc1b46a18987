// quadsmc_controller: the dual-loop controller alone (docs/theory.md#dual-loop), as a sampled controller.
// Its outputs change only in doStep, never when an input is set, so every call order of a master
// sees the same values (docs/design.md#fmu-semantics): doStep over [t, t + h) runs one update at each
// sample instant j·dt in it, from the inputs held over the step, and publishes the last command.
// Before the first doStep the outputs are the update the initial inputs give. The PID
// integrators and the command filter keep their state across steps as inside the closed loop.
#pragma once

#include "common.hpp"

namespace quadsmc::fmu {

struct ControllerModel {
  static constexpr const char* identifier = "quadsmc_controller";
  static constexpr const char* description =
      "Dual-loop quadrotor trajectory-tracking controller (GFTSMC, NTSMC, SMC, PID or STSMC), sampled every dt: outputs change "
      "only in doStep (one update per sample instant in the step, from the inputs held), never when an input is set";
  static constexpr bool model_exchange = false;  // co-simulation only
  static constexpr std::size_t continuous_states = 0;
  static constexpr bool needs_zero_start = false;

  struct Data {
    int aliases[5] = {-1, -1, -1, -1, -1};  // Integer aliases of the enumerations (-1: unset)
    int controller = 0;
    int gftsmc_reaching = 0;  // Reaching::paper
    int composite_surface = 0, composite_reaching = 0;  // SurfaceKind::linear, ReachingKind::exponential
    double dt = 1e-3;  // the control period: sample instants j·dt from the start time
    QuadParams<double> model;
    ControllerConfig<double> cfg = default_controller_config<double>(LawKind::gftsmc);
    double state[12] = {0};
    ReferenceInputs ref;
    bool rotors_measured = false;  // the vehicle measures its rotor speeds (INDI's motor-speed feedback)
    double measured_omega[4] = {0};
    double U[4] = {0}, omega[4] = {0}, s_position[3] = {0}, s_attitude[3] = {0}, attitude_command[3] = {0};
    // runtime: the controller after its last update, Ω_r of its last command
    // (docs/theory.md#actuators) and the number of updates made (the next sample instant is updates·dt)
    Controller<double> committed;
    double Omega_r_prev = 0;
    long long updates = 0;
  };

  static const std::vector<Variable>& variables() {
    static const std::vector<Variable> table = [] {
      static const Data d;
      TableBuilder<Data> b(d);
      const Causality P = Causality::parameter, I = Causality::input, O = Causality::output;
      const int* const law_aliases[4] = {&d.aliases[0], &d.aliases[1], &d.aliases[2], &d.aliases[3]};
      add_law_choice(b, d.controller, d.gftsmc_reaching, d.composite_surface, d.composite_reaching, law_aliases);
      b.real("dt", d.dt, P, "s", "control period: one update at each instant j*dt (from the start time) inside a doStep")
          .positive = true;
      add_vehicle(b, "model.", d.model, d.aliases[4]);
      add_controller(b, d.cfg);
      for (int i = 0; i < 12; ++i)
        b.real(std::string("state.") + state_names[i], d.state[i], I, state_units[i],
               std::string("measured ") + state_descriptions[i] + (i >= 9 ? " - Euler rate here" : ""));
      add_reference_inputs(b, d.ref, "reference");
      b.boolean("rotors_measured", d.rotors_measured, P,
                "the vehicle measures its rotor speeds: measured_omega1..4 feed INDI's rotor_feedback (docs/theory.md#indi)");
      for (int i = 0; i < 4; ++i)
        b.real("measured_omega" + std::to_string(i + 1), d.measured_omega[i], I, "rad/s",
               "measured speed of rotor " + std::to_string(i + 1) + " (used when rotors_measured)")
            .min = 0;  // a speed, as the C API and Python refuse a negative one
      add_outputs_U(b, d.U, d.omega);
      b.real3("s_position", d.s_position, O, "", "sliding variables of the position loop (PID: integrators)");
      b.real3("s_attitude", d.s_attitude, O, "", "sliding variables of the attitude loop (PID: integrators)");
      b.real3("attitude_command", d.attitude_command, O, "rad", "filtered attitude command (phi_c, theta_c, psi_c)");
      return b.take();
    }();
    return table;
  }

  static Check initialize(Data& d, double) {
    ControllerConfig<double> cfg = d.cfg;
    choose_law(cfg, d.controller, d.gftsmc_reaching, d.composite_surface, d.composite_reaching);
    d.committed = Controller<double>(cfg, d.model);
    Check c = d.committed.validate();
    if (!c) return c;
    d.committed.reset();
    d.Omega_r_prev = 0;
    d.updates = 0;
    Controller<double> preview = d.committed;  // the initial outputs; the first doStep makes the first update
    update(d, preview);
    return c;
  }

  static double internal_step(const Data& d) { return d.dt; }

  /// One update of `ctl` from the inputs as they are; publishes its outputs.
  static void update(Data& d, Controller<double>& ctl) {
    Vec12<double> x;
    for (int i = 0; i < 12; ++i) x[i] = d.state[i];
    const ReferenceSample<double> r = d.ref.sample();
    if (d.rotors_measured)
      ctl.measure_rotor_speeds(Vec4<double>(d.measured_omega[0], d.measured_omega[1], d.measured_omega[2], d.measured_omega[3]));
    ControlOutput<double> out;
    if (ctl.update(x, r, d.Omega_r_prev, d.dt, out) != ControlStatus::ok) {
      out = ControlOutput<double>{};  // the layer refuses non-finite inputs before this point
    }
    const Vec4<double> w = mix(out.U, d.model);
    copy(d.U, out.U.data(), 4);
    copy(d.omega, w.data(), 4);
    copy(d.s_position, out.s_position.data(), 3);
    copy(d.s_attitude, out.s_attitude.data(), 3);
    copy(d.attitude_command, out.attitude_command.data(), 3);
  }

  // Sampled: setting an input or reading an output changes nothing.
  static void refresh_outputs(Data&) {}
  static void inputs_changed(Data&) {}

  /// The updates due in [t, t + h) (t from the start time): one at each instant j·dt.
  static bool step(Data& d, double t, double h, const char*&) {
    const long long due = samples_before(t + h, d.dt);  // the instants j·dt in [0, t + h)
    while (d.updates < due) {
      update(d, d.committed);
      d.Omega_r_prev = omega_r(Vec4<double>(d.omega[0], d.omega[1], d.omega[2], d.omega[3]), d.model.layout);
      ++d.updates;
    }
    return true;
  }

  /// Outputs depend on inputs only through doStep (no direct feedthrough).
  static bool feeds_through(const Variable&, const Variable&) { return false; }
  /// The first outputs are an update from the parameters and the initial inputs.
  static bool initial_dependency(const Variable&, const Variable& v) { return v.causality != Causality::output; }
};

}  // namespace quadsmc::fmu
