// Variable groups shared by the FMU models: vehicle parameters, controller options and the
// gains of every law for both loops. Start values are the library's defaults.
#pragma once

#include <quadsmc/quadsmc.hpp>

#include "../variables.hpp"

namespace quadsmc::fmu {

inline const EnumType& law_enum() {
  static const EnumType e{"quadsmc.ControllerKind", {"gftsmc", "ntsmc", "smc", "pid", "stsmc", "composite", "mellinger", "se3", "indi", "l1"}};
  return e;
}
/// A composite law's pieces (docs/theory.md#composable-laws), in the order of SurfaceKind and ReachingKind.
inline const EnumType& surface_enum() {
  static const EnumType e{"quadsmc.CompositeSurface", {"linear", "integral", "nonsingular_terminal", "fast_terminal"}};
  return e;
}
inline const EnumType& reaching_kind_enum() {
  static const EnumType e{"quadsmc.CompositeReaching", {"exponential", "double_power", "super_twisting"}};
  return e;
}
inline const EnumType& reaching_enum() {
  static const EnumType e{"quadsmc.GftsmcReaching", {"paper", "saturated"}};
  return e;
}
/// The run-time choices the enumerations make: the law of both loops, GFTSMC's reaching form (which
/// the composite's double-power law follows too) and the composite's surface and reaching law.
/// An option the default preset carries per kind (the observer's bandwidth: docs/methods.md#observer-in-the-defaults)
/// is one variable shared by every kind, starting at the default GFTSMC's value; left at that value it
/// follows the chosen kind's default (none for PID, INDI, ...), so `controller` alone gives that kind's
/// default controller, as default_controller(kind) does in Python.
inline void choose_law(ControllerConfig<double>& cfg, int controller, int reaching, int surface = 0, int reaching_kind = 0) {
  const LawKind kind = static_cast<LawKind>(controller);
  const ControllerConfig<double> start = default_controller_config<double>(LawKind::gftsmc), chosen = default_controller_config<double>(kind);
  if (cfg.position_observer_bandwidth == start.position_observer_bandwidth)
    cfg.position_observer_bandwidth = chosen.position_observer_bandwidth;
  if (cfg.attitude_observer_bandwidth == start.attitude_observer_bandwidth)
    cfg.attitude_observer_bandwidth = chosen.attitude_observer_bandwidth;
  cfg.position.kind = cfg.attitude.kind = kind;
  cfg.position.gftsmc.form = cfg.attitude.gftsmc.form = static_cast<Reaching>(reaching);
  for (ChannelLaw<double>* law : {&cfg.position, &cfg.attitude}) {
    law->composite.power.form = static_cast<Reaching>(reaching);
    law->composite.surface = static_cast<SurfaceKind>(surface);
    law->composite.reaching = static_cast<ReachingKind>(reaching_kind);
  }
}
inline const EnumType& plant_enum() {
  static const EnumType e{"quadsmc.PlantModel", {"paper", "rigid_body"}};
  return e;
}
inline const EnumType& layout_enum() {
  static const EnumType e{"quadsmc.RotorLayout", {"plus", "x"}};
  return e;
}
inline const EnumType& actuator_enum() {
  static const EnumType e{"quadsmc.ActuatorModel", {"ideal", "rotors"}};
  return e;
}
inline const EnumType& mixer_enum() {
  static const EnumType e{"quadsmc.RotorMixer", {"clip", "prioritized"}};
  return e;
}
inline const EnumType& reference_enum() {
  static const EnumType e{"quadsmc.ReferenceKind", {"spiral", "hover", "circle", "lemniscate", "external"}};
  return e;
}
inline ReferenceKind reference_kind(int i) {
  static const ReferenceKind kinds[] = {ReferenceKind::spiral, ReferenceKind::hover, ReferenceKind::circle,
                                        ReferenceKind::lemniscate, ReferenceKind::external};
  return kinds[i];
}

/// The vehicle's parameters; `layout_alias` is the Integer alias of its rotor layout enumeration.
template <class Data>
void add_vehicle(TableBuilder<Data>& b, const std::string& prefix, const QuadParams<double>& p, const int& layout_alias) {
  const Causality P = Causality::parameter;
  b.real(prefix + "mass", p.mass, P, "kg", "vehicle mass").positive = true;
  b.real(prefix + "gravity", p.gravity, P, "m/s2", "gravitational acceleration").positive = true;
  b.real(prefix + "arm_length", p.arm_length, P, "m", "rotor to centre of mass").positive = true;
  b.real(prefix + "Ixx", p.Ixx, P, "kg.m2", "roll inertia").positive = true;
  b.real(prefix + "Iyy", p.Iyy, P, "kg.m2", "pitch inertia").positive = true;
  b.real(prefix + "Izz", p.Izz, P, "kg.m2", "yaw inertia").positive = true;
  b.real(prefix + "rotor_inertia", p.rotor_inertia, P, "kg.m2", "rotor inertia Jr").min = 0;
  b.real(prefix + "thrust_coeff", p.thrust_coeff, P, "N.s2", "thrust coefficient b").positive = true;
  b.real(prefix + "drag_coeff", p.drag_coeff, P, "N.m.s2", "drag coefficient d").positive = true;
  // the identified rotor curves k1 w + b w^2, m1 w + d w^2 and the rotor layout (theory.md#rotor-curves, theory.md#mixing)
  Variable& k1 = b.real(prefix + "thrust_coeff_linear", p.thrust_coeff_linear, P, "N.s", "linear term k1 of the thrust curve (0: b w^2)");
  k1.min = -1, k1.max = 1;
  Variable& m1 = b.real(prefix + "drag_coeff_linear", p.drag_coeff_linear, P, "N.m.s", "linear term m1 of the torque curve (0: d w^2)");
  m1.min = -1, m1.max = 1;
  static_assert(sizeof(RotorLayout) == sizeof(int), "the layout enumeration is read as an int");
  b.enumeration(prefix + "layout", reinterpret_cast<const int&>(p.layout), layout_enum(),
                "rotor layout: plus (on the body axes, the paper's) or x (at 45 degrees, the Crazyflie's)", layout_alias);
}

/// The plant's air drag (docs/theory.md#air-drag): only the plants have it; a controller's model has none.
template <class Data> void add_air_drag(TableBuilder<Data>& b, const std::string& prefix, const QuadParams<double>& p) {
  const Causality P = Causality::parameter;
  b.real(prefix + "air_drag_linear", p.air_drag_linear, P, "kg/s", "linear air drag c1 on v - w (theory.md#air-drag; 0: none)").min = 0;
  b.real(prefix + "air_drag_quadratic", p.air_drag_quadratic, P, "kg/m", "quadratic air drag c2 on norm(v - w) (v - w) (0: none)").min = 0;
  b.real(prefix + "air_drag_axial", p.air_drag_axial, P, "kg/s", "extra linear drag along the body z axis, >= -air_drag_linear (0: none)");
}

/// Each rotor's efficiency (docs/theory.md#rotor-efficiency): a plant's, acting through the rotor model; the
/// controller's mixer does not know it.
template <class Data> void add_rotor_efficiency(TableBuilder<Data>& b, const std::string& prefix, const QuadParams<double>& p) {
  for (int i = 0; i < 4; ++i) {
    Variable& v = b.real(prefix + "rotor_efficiency" + std::to_string(i + 1), p.rotor_efficiency[i], Causality::parameter, "",
                         "share of its curves' thrust and torque rotor " + std::to_string(i + 1) + " gives, in (0, 2] (1: as identified)");
    v.positive = true, v.max = 2;
  }
}

/// The enumerations that choose both loops' law (theory.md#composable-laws), with their Integer aliases: the
/// same four in every FMU that holds a controller.
template <class Data> void add_law_choice(TableBuilder<Data>& b, const int& controller, const int& reaching, const int& surface,
                                          const int& composite_reaching, const int* const aliases[4]) {
  b.enumeration("controller", controller, law_enum(), "controller kind of both loops", *aliases[0]);
  b.enumeration("gftsmc.reaching", reaching, reaching_enum(),
                "GFTSMC reaching law: paper (only eta sat(s/Phi) smoothed) or saturated (every term)", *aliases[1]);
  b.enumeration("composite.surface", surface, surface_enum(), "the composite law's sliding surface (theory.md#composable-laws)", *aliases[2]);
  b.enumeration("composite.reaching", composite_reaching, reaching_kind_enum(), "the composite law's reaching law (theory.md#composable-laws)",
                *aliases[3]);
}

/// A parameter per setting of a struct's one description (parameters.hpp), named "<prefix>.<name>",
/// with its unit, doc and interval (settings [first, last) of the list).
template <class Data, class S>
void add_settings(TableBuilder<Data>& b, const std::string& prefix, const S& part, std::size_t first = 0,
                  std::size_t last = S::settings().size()) {
  const auto all = S::settings();
  for (std::size_t k = first; k < last; ++k) {
    const auto& s = all[k];
    Variable& v = b.real(prefix + "." + s.name, part.*(s.member), Causality::parameter, s.unit, s.doc);
    const Interval& in = s.allowed;
    if (in.lo == 0.0 && in.lo_open) v.positive = true;
    else v.min = in.lo;
    if (std::isfinite(in.hi)) v.max = in.hi, v.max_open = in.hi_open;
    v.allow_inf = in.infinite_ok;
    v.allowed = in.text;
  }
}

template <class Data> void add_controller(TableBuilder<Data>& b, const ControllerConfig<double>& c) {
  const Causality P = Causality::parameter;
  add_settings(b, "controller", c, 0, 3);  // thrust_floor, max_tilt, max_thrust
  b.boolean("controller.command_filter", c.command_filter, P, "filter the attitude command (theory.md#command-filter)");
  add_settings(b, "controller", c, 3);
  const ChannelLaw<double>* loops[2] = {&c.position, &c.attitude};
  const char* loop_names[2] = {"position", "attitude"};
  for (int l = 0; l < 2; ++l) {
    const ChannelLaw<double>& law = *loops[l];
    const std::string n = std::string(loop_names[l]) + ".";
    const char* axes = l == 0 ? " (x, y, z)" : " (roll, pitch, yaw)";
    // every per-axis parameter of every law and piece from its one description (parameters.hpp)
    const auto vars = [&](const std::string& name, const char* label, const auto& piece) {
      for (const auto& p : std::decay_t<decltype(piece)>::params())
        b.real3(n + name + "." + p.name, (piece.*(p.member)).data(), P, unit_text(p.unit, l),
                std::string(label) + " " + p.doc + axes);
    };
    vars("gftsmc", "GFTSMC", law.gftsmc);
    vars("ntsmc", "NTSMC", law.ntsmc);
    vars("smc", "SMC", law.smc);
    vars("pid", "PID", law.pid);
    vars("stsmc", "super-twisting SMC", law.stsmc);
    vars("mellinger", "Mellinger (theory.md#mellinger)", law.mellinger);
    vars("se3", "geometric SE(3) (theory.md#se3)", law.se3);
    vars("indi", "INDI (theory.md#indi)", law.indi);
    vars("l1", "L1-adaptive SE(3) (theory.md#l1)", law.l1);
    const Composite<double>& c = law.composite;  // the pieces (composite.surface / composite.reaching choose)
    vars("composite.linear", "composite: linear surface", c.linear);
    vars("composite.integral", "composite: integral surface", c.integral);
    vars("composite.terminal", "composite: nonsingular terminal surface", c.terminal);
    vars("composite.fast_terminal", "composite: fast terminal surface", c.fast_terminal);
    vars("composite.exponential", "composite: exponential reaching", c.exponential);
    vars("composite.power", "composite: double-power reaching", c.power);
    vars("composite.twisting", "composite: super-twisting reaching", c.twisting);
  }
}

template <class Data> void add_outputs_U(TableBuilder<Data>& b, const double* U, const double* omega) {
  const Causality O = Causality::output;
  b.real("U1", U[0], O, "N", "total thrust");
  b.real("U2", U[1], O, "N", "roll lift difference (torque l U2)");
  b.real("U3", U[2], O, "N", "pitch lift difference (torque l U3)");
  b.real("U4", U[3], O, "N.m", "yaw torque");
  for (int i = 0; i < 4; ++i)
    b.real("omega" + std::to_string(i + 1), omega[i], O, "rad/s", "rotor speed " + std::to_string(i + 1));
}

inline const char* state_names[12] = {"x", "y", "z", "phi", "theta", "psi", "vx", "vy", "vz", "r1", "r2", "r3"};
inline const char* state_units[12] = {"m", "m", "m", "rad", "rad", "rad", "m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s"};
inline const char* state_descriptions[12] = {
    "position x", "position y", "position z (up)", "roll", "pitch", "yaw", "velocity x", "velocity y", "velocity z",
    "roll rate (Euler rate for paper, body rate p for rigid_body)", "pitch rate (Euler, or body q)",
    "yaw rate (Euler, or body r)"};

/// The reference inputs of a model (external reference of the closed loop, the controller's
/// reference): position, velocity, acceleration and yaw with its rates.
struct ReferenceInputs {
  double position[3] = {0, 0, 0}, velocity[3] = {0, 0, 0}, acceleration[3] = {0, 0, 0};
  double yaw = 0, yaw_rate = 0, yaw_acceleration = 0;

  ReferenceSample<double> sample() const {
    ReferenceSample<double> r;
    r.position = Vec3<double>(position[0], position[1], position[2]);
    r.velocity = Vec3<double>(velocity[0], velocity[1], velocity[2]);
    r.acceleration = Vec3<double>(acceleration[0], acceleration[1], acceleration[2]);
    r.yaw = yaw;
    r.yaw_rate = yaw_rate;
    r.yaw_acceleration = yaw_acceleration;
    return r;
  }
};

template <class Data> void add_reference_inputs(TableBuilder<Data>& b, const ReferenceInputs& r, const char* what) {
  const Causality I = Causality::input;
  b.real3("ref.position", r.position, I, "m", std::string(what) + " position");
  b.real3("ref.velocity", r.velocity, I, "m/s", std::string(what) + " velocity");
  b.real3("ref.acceleration", r.acceleration, I, "m/s2", std::string(what) + " acceleration");
  b.real("ref.yaw", r.yaw, I, "rad", std::string(what) + " yaw");
  b.real("ref.yaw_rate", r.yaw_rate, I, "rad/s", std::string(what) + " yaw rate");
  b.real("ref.yaw_acceleration", r.yaw_acceleration, I, "rad/s2", std::string(what) + " yaw acceleration");
}

/// Output buffers copied from a ClosedLoop sample.
/// Whole internal steps of `dt` in a communication step `h` (a step that is a multiple to
/// rounding counts as one).
/// A time within grid_snap·dt of a multiple of the internal step dt is that multiple: masters
/// that accumulate t += h (the FMU Compliance Checker, ecospy) drift off the grid by rounding,
/// about 1e-12 s after 1e4 steps, far less than this; a point deliberately set between two
/// samples is farther from them than this (docs/design.md#fmu-semantics).
constexpr double grid_snap = 1e-6;

/// Whole internal steps in a communication step of h (a step within grid_snap·dt of whole counts as whole).
inline long long whole_steps(double h, double dt) { return static_cast<long long>(std::floor(h / dt + grid_snap)); }

/// The sample instants k·dt (k = 0, 1, ...) at or before `t`, with t snapped to the grid.
inline long long samples_through(double t, double dt) { return static_cast<long long>(std::floor(t / dt + grid_snap)) + 1; }

/// The sample instants k·dt strictly before `t`, with t snapped to the grid.
inline long long samples_before(double t, double dt) { return static_cast<long long>(std::ceil(t / dt - grid_snap)); }

inline void copy(double* dst, const double* src, int n) {
  for (int i = 0; i < n; ++i) dst[i] = src[i];
}

}  // namespace quadsmc::fmu
