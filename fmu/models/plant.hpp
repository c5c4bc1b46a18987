// quadsmc_plant: the quadrotor alone (docs/theory.md#plant): inputs U1..U4 and disturbance accelerations,
// outputs the state. Co-simulation: RK4 with its internal step and the inputs held over each
// communication step. Model exchange: the 12 states and their derivatives from the same
// plant_derivative, for an importer's own integrator (docs/design.md#fmu-semantics).
#pragma once

#include <string>
#include <vector>

#include "common.hpp"

namespace quadsmc::fmu {

struct PlantModelFmu {
  static constexpr const char* identifier = "quadsmc_plant";
  static constexpr const char* description = "Quadrotor 6-DoF plant (paper eq. 6 or rigid-body Newton-Euler), RK4 inside";
  static constexpr bool needs_zero_start = false;
  static constexpr bool model_exchange = true;
  static constexpr std::size_t continuous_states = 12;

  struct Data {
    int aliases[2] = {-1, -1};  // Integer aliases of the enumerations (-1: unset)
    int plant = 0;
    double dt = 1e-4;
    QuadParams<double> vehicle;
    double initial_state[12] = {0};
    double U[4] = {0, 0, 0, 0};
    double disturbance[6] = {0, 0, 0, 0, 0, 0};
    double air[3] = {0, 0, 0};  // the air's velocity w (m/s), acting through the air drag
    double state[12] = {0}, euler_rate[3] = {0}, omega[4] = {0}, derivative[12] = {0};
    int status = 0;
    Vec12<double> x = Vec12<double>::Zero();
  };

  static const std::vector<Variable>& variables() {
    static const std::vector<Variable> table = [] {
      static const Data d;
      TableBuilder<Data> b(d);
      const Causality P = Causality::parameter, I = Causality::input, O = Causality::output;
      b.enumeration("plant", d.plant, plant_enum(), "plant model: paper (eq. 6) or rigid_body (Newton-Euler)", d.aliases[0]);
      b.real("dt", d.dt, P, "s", "internal RK4 step; a communication step that is not a multiple of it ends with one shorter step").positive = true;
      add_vehicle(b, "vehicle.", d.vehicle, d.aliases[1]);
      add_air_drag(b, "vehicle.", d.vehicle);
      for (int i = 0; i < 12; ++i)
        b.real(std::string("initial_state.") + state_names[i], d.initial_state[i], P, state_units[i],
               std::string("initial ") + state_descriptions[i]);
      b.real("U1", d.U[0], I, "N", "total thrust");
      b.real("U2", d.U[1], I, "N", "roll lift difference");
      b.real("U3", d.U[2], I, "N", "pitch lift difference");
      b.real("U4", d.U[3], I, "N.m", "yaw torque");
      const char* dn[6] = {"d_x", "d_y", "d_z", "d_phi", "d_theta", "d_psi"};
      const char* du[6] = {"m/s2", "m/s2", "m/s2", "rad/s2", "rad/s2", "rad/s2"};
      for (int i = 0; i < 6; ++i) b.real(std::string("disturbance.") + dn[i], d.disturbance[i], I, du[i], "disturbance acceleration");
      const char* an[3] = {"x", "y", "z"};
      for (int i = 0; i < 3; ++i)
        b.real(std::string("air_velocity.") + an[i], d.air[i], I, "m/s",
               "the air's (wind's) velocity, world frame; acts through vehicle.air_drag_* (theory.md#air-drag)");
      for (int i = 0; i < 12; ++i) b.real(state_names[i], d.state[i], O, state_units[i], state_descriptions[i]);
      b.real3("euler_rate", d.euler_rate, O, "rad/s", "Euler rates (phi_dot, theta_dot, psi_dot), what a controller takes");
      for (int i = 0; i < 4; ++i)
        b.real("omega" + std::to_string(i + 1), d.omega[i], O, "rad/s", "rotor speed " + std::to_string(i + 1) + " from inverse mixing");
      b.add("status", &d.status, Type::integer, O, "", "0 running, 1 diverged (the run stopped)");
      for (int i = 0; i < 12; ++i) {  // model exchange: the state outputs x..r3 are the continuous states
        Variable& v = b.real(std::string("der(") + state_names[i] + ")", d.derivative[i], Causality::local, "",
                             std::string("time derivative of ") + state_descriptions[i]);
        v.derivative_of = static_cast<int>(state_vr(b, i));
      }
      return b.take();
    }();
    return table;
  }

  static Vec3<double> air_velocity(const Data& d) { return Vec3<double>(d.air[0], d.air[1], d.air[2]); }
  static PlantModel model(const Data& d) { return d.plant == 0 ? PlantModel::paper : PlantModel::rigid_body; }

  /// Value reference of state output i (x, y, ..., r3), looked up by name in the table so far.
  template <class B> static std::uint32_t state_vr(const B& b, int i) { return b.find(state_names[i]); }

  /// ẋ = f(x, U, Ω_r, d) of docs/theory.md#plant with the current inputs: what an importer integrates.
  static Vec12<double> derivative_now(const Data& d) {
    const Vec4<double> U(d.U[0], d.U[1], d.U[2], d.U[3]);
    Vec6<double> dist;
    for (int i = 0; i < 6; ++i) dist[i] = d.disturbance[i];
    return plant_derivative(d.x, U, omega_r(mix(U, d.vehicle), d.vehicle.layout), dist, d.vehicle, model(d), air_velocity(d));
  }
  static void get_states(const Data& d, double* x) { copy(x, d.x.data(), 12); }
  static void set_states(Data& d, const double* x) {
    for (int i = 0; i < 12; ++i) d.x[i] = x[i];
    publish(d);
  }
  static void derivatives(const Data& d, double* dx) {
    const Vec12<double> f = derivative_now(d);
    copy(dx, f.data(), 12);
  }

  static void publish(Data& d) {
    copy(d.state, d.x.data(), 12);
    const Vec3<double> er = euler_rates_of(d.x, model(d));
    copy(d.euler_rate, er.data(), 3);
    const Vec4<double> w = mix(Vec4<double>(d.U[0], d.U[1], d.U[2], d.U[3]), d.vehicle);
    copy(d.omega, w.data(), 4);
    const Vec12<double> f = derivative_now(d);
    copy(d.derivative, f.data(), 12);
  }

  static Check initialize(Data& d, double) {
    Check c = validate(d.vehicle);
    if (!c) return c;
    for (int i = 0; i < 12; ++i) d.x[i] = d.initial_state[i];
    d.status = 0;
    publish(d);
    return c;
  }

  static double internal_step(const Data& d) { return d.dt; }

  /// The rotor speeds come from inverse mixing of the inputs U1..U4 (direct feedthrough); the
  /// state outputs change only in doStep.
  static bool feeds_through(const Variable& output, const Variable& input) {
    return output.name.rfind("omega", 0) == 0 && input.name.size() == 2 && input.name[0] == 'U';
  }
  /// The initial state comes from the parameters; the rotor speeds also from U1..U4.
  static bool initial_dependency(const Variable& out, const Variable& v) {
    return v.causality == Causality::parameter || (v.causality == Causality::input && feeds_through(out, v));
  }

  /// What each time derivative reads (docs/theory.md#plant, the union of both plant models, since
  /// the model is a parameter, and with the air drag of theory.md#air-drag, whose coefficients are parameters
  /// too: the accelerations then read the velocities and the air's velocity, all three of each
  /// through |v − w|): state indices into x..r3 and input names. The model description
  /// lists these as the derivatives' dependencies; a test checks them against finite
  /// differences of the FMU, both ways (nothing missing, nothing listed that has no effect).
  struct Reads {
    std::vector<int> states;
    std::vector<std::string> inputs;
  };
  static Reads derivative_reads(int i) {
    const std::vector<std::string> all_U = {"U1", "U2", "U3", "U4"};  // Ω_r comes from every U by inverse mixing
    switch (i) {
      case 0: case 1: case 2: return {{6 + i}, {}};  // ṗ = v
      case 3: return {{3, 4, 9, 10, 11}, {}};          // φ̇: rigid body W(η) ω, row 1
      case 4: return {{3, 10, 11}, {}};                // θ̇ = cφ q − sφ r
      case 5: return {{3, 4, 10, 11}, {}};             // ψ̇ = (sφ q + cφ r)/cθ
      case 6: return {{3, 4, 5, 6, 7, 8}, {"U1", "disturbance.d_x", "air_velocity.x", "air_velocity.y", "air_velocity.z"}};
      case 7: return {{3, 4, 5, 6, 7, 8}, {"U1", "disturbance.d_y", "air_velocity.x", "air_velocity.y", "air_velocity.z"}};
      case 8: return {{3, 4, 6, 7, 8}, {"U1", "disturbance.d_z", "air_velocity.x", "air_velocity.y", "air_velocity.z"}};
      case 9: {
        Reads r{{10, 11}, all_U};
        r.inputs.push_back("disturbance.d_phi");
        return r;
      }
      case 10: {
        Reads r{{9, 11}, all_U};
        r.inputs.push_back("disturbance.d_theta");
        return r;
      }
      default: return {{9, 10}, {"U4", "disturbance.d_psi"}};  // no gyroscopic term about z_B
    }
  }
  /// The continuous states an output reads in model exchange: each state output its own state,
  /// the Euler rates what the attitude derivatives read; the rotor speeds read only U1..U4.
  static std::vector<int> output_state_reads(const Variable& out) {
    for (int i = 0; i < 12; ++i)
      if (out.name == state_names[i]) return {i};
    if (out.name.rfind("euler_rate[", 0) == 0) return derivative_reads(3 + (out.name[11] - '0')).states;
    return {};
  }

  static void refresh_outputs(Data& d) { publish(d); }
  static void inputs_changed(Data&) {}

  /// Integrates [t, t + h] with the inputs held: whole RK4 steps of dt, then one shorter step for
  /// the rest, so any communication step is exact to RK4 accuracy (docs/design.md#simulation).
  static bool step(Data& d, double, double h, const char*& why) {
    const Vec4<double> U(d.U[0], d.U[1], d.U[2], d.U[3]);
    Vec6<double> dist;
    for (int i = 0; i < 6; ++i) dist[i] = d.disturbance[i];
    const double Wr = omega_r(mix(U, d.vehicle), d.vehicle.layout);  // ideal actuators: Ω_r from inverse mixing
    const Vec3<double> air = air_velocity(d);
    const DivergenceBounds<double> bounds;
    const long long whole = whole_steps(h, d.dt);
    const double rest = h - static_cast<double>(whole) * d.dt;
    const long long n = whole + (rest > grid_snap * d.dt ? 1 : 0);
    for (long long i = 0; i < n; ++i) {
      const Vec12<double> next = rk4_step(d.x, U, Wr, dist, d.vehicle, model(d), i < whole ? d.dt : rest, air);
      const DivergenceReason r = detail::check_state(next, bounds);
      if (r != DivergenceReason::none) {
        d.status = 1;
        why = to_string(r);
        publish(d);
        return false;
      }
      d.x = next;
    }
    publish(d);
    return true;
  }
};

}  // namespace quadsmc::fmu
