// quadsmc_controller: the dual-loop controller alone (docs/theory.md §6). Inputs are the measured state and
// the reference; outputs U1..U4 and rotor speeds depend on them directly (evaluated when read),
// and each doStep commits that update, so the PID integrators and the command filter keep their
// state across steps exactly as inside the closed loop.
#pragma once

#include "common.hpp"

namespace quadsmc::fmu {

struct ControllerModel {
  static constexpr const char* identifier = "quadsmc_controller";
  static constexpr const char* description =
      "Dual-loop quadrotor trajectory-tracking controller (GFTSMC, NTSMC, SMC or PID); one update per communication step";
  static constexpr bool needs_zero_start = false;

  struct Data {
    int controller = 0;
    int gftsmc_reaching = 0;  // Reaching::paper
    double dt = 1e-3;  // the control period: every doStep must be one period
    QuadParams<double> model;
    ControllerConfig<double> cfg = default_controller_config<double>(LawKind::gftsmc);
    double state[12] = {0};
    ReferenceInputs ref;
    double U[4] = {0}, omega[4] = {0}, s_position[3] = {0}, s_attitude[3] = {0}, attitude_command[3] = {0};
    // runtime: the committed controller, the update evaluated from the current inputs, Ω_r of
    // the last committed command (docs/theory.md §3.4)
    Controller<double> committed, evaluated;
    double Omega_r_prev = 0;
    bool fresh = false;
  };

  static const std::vector<Variable>& variables() {
    static const std::vector<Variable> table = [] {
      static const Data d;
      TableBuilder<Data> b(d);
      const Causality P = Causality::parameter, I = Causality::input, O = Causality::output;
      b.enumeration("controller", d.controller, law_enum(), "controller kind of both loops");
      b.enumeration("gftsmc.reaching", d.gftsmc_reaching, reaching_enum(),
                    "GFTSMC reaching law: paper (only eta sat(s/Phi) smoothed) or saturated (every term)");
      b.real("dt", d.dt, P, "s", "control period; every communication step must equal it").positive = true;
      add_vehicle(b, "model.", d.model);
      add_controller(b, d.cfg);
      for (int i = 0; i < 12; ++i)
        b.real(std::string("state.") + state_names[i], d.state[i], I, state_units[i],
               std::string("measured ") + state_descriptions[i] + (i >= 9 ? " - Euler rate here" : ""));
      add_reference_inputs(b, d.ref, "reference");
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
    choose_law(cfg, d.controller, d.gftsmc_reaching);
    d.committed = Controller<double>(cfg, d.model);
    Check c = d.committed.validate();
    if (!c) return c;
    d.committed.reset();
    d.Omega_r_prev = 0;
    d.fresh = false;
    refresh_outputs(d);
    return c;
  }

  static double internal_step(const Data& d) { return d.dt; }

  /// The outputs for the current inputs: one update of a copy of the committed controller.
  static void refresh_outputs(Data& d) {
    if (d.fresh) return;
    Vec12<double> x;
    for (int i = 0; i < 12; ++i) x[i] = d.state[i];
    const ReferenceSample<double> r = d.ref.sample();
    d.evaluated = d.committed;
    ControlOutput<double> out;
    if (d.evaluated.update(x, r, d.Omega_r_prev, d.dt, out) != ControlStatus::ok) {
      out = ControlOutput<double>{};  // the layer refuses non-finite inputs before this point
    }
    const Vec4<double> w = mix(out.U, d.model);
    copy(d.U, out.U.data(), 4);
    copy(d.omega, w.data(), 4);
    copy(d.s_position, out.s_position.data(), 3);
    copy(d.s_attitude, out.s_attitude.data(), 3);
    copy(d.attitude_command, out.attitude_command.data(), 3);
    d.fresh = true;
  }

  static void inputs_changed(Data& d) { d.fresh = false; }

  static bool step(Data& d, long long n, const char*& why) {
    if (n != 1) {
      why = "the controller FMU makes one update per communication step: the step must equal dt";
      return false;
    }
    refresh_outputs(d);
    d.committed = d.evaluated;
    d.Omega_r_prev = omega_r(Vec4<double>(d.omega[0], d.omega[1], d.omega[2], d.omega[3]));
    d.fresh = false;
    refresh_outputs(d);  // outputs for the held inputs at the new time
    return true;
  }
};

}  // namespace quadsmc::fmu
