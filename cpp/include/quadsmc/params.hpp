// Vehicle parameters (docs/theory.md#default-vehicle) and their validation.
#pragma once

#include "types.hpp"

namespace quadsmc {

/// Where the rotors sit (docs/theory.md#mixing): `plus`, rotor 1 on +x_B, 2 on +y_B, 3 on −x_B,
/// 4 on −y_B (the paper's OS4); `x`, the Crazyflie's numbering, rotor 1 front right, 2 back
/// right, 3 back left, 4 front left, each at 45° to the body axes.
enum class RotorLayout : int { plus, x };

inline const char* to_string(RotorLayout l) { return l == RotorLayout::plus ? "plus" : "x"; }

/// Physical parameters of the quadrotor. Defaults: the OS4 vehicle of docs/theory.md#default-vehicle.
template <class T> struct QuadParams {
  T mass = T(0.65);             // kg
  T gravity = T(9.81);          // m/s²
  T arm_length = T(0.23);       // m, rotor to centre of mass
  T Ixx = T(7.5e-3);            // kg m²
  T Iyy = T(7.5e-3);            // kg m²
  T Izz = T(1.3e-2);            // kg m²
  T rotor_inertia = T(6e-5);    // kg m², Jr
  T thrust_coeff = T(3.13e-5);  // N s², b
  T drag_coeff = T(7.5e-7);     // N m s², d
  // Translational air drag on the air-relative velocity v − w (docs/theory.md#air-drag): a linear term
  // (rotor-induced and body) and a quadratic one (½ ρ C_d A). Zero by default: the paper's plant.
  T air_drag_linear = T(0);     // kg/s
  T air_drag_quadratic = T(0);  // kg/m
  // Identified rotor curves (docs/theory.md#rotor-curves): thrust f = k1 ω + b ω² and torque
  // τ = m1 ω + d ω² per rotor. Zero linear terms: the paper's b ω² and d ω².
  T thrust_coeff_linear = T(0);  // N s, k1
  T drag_coeff_linear = T(0);    // N m s, m1
  // Extra linear drag along the body z axis (docs/theory.md#air-drag): the drag matrix is
  // R diag(c1, c1, c1 + c_axial) Rᵀ. Negative when the body drags less along z than across.
  T air_drag_axial = T(0);       // kg/s
  RotorLayout layout = RotorLayout::plus;
  // Each rotor's efficiency (docs/theory.md#rotor-efficiency): the share of its curves' thrust and
  // torque it gives, a worn or chipped propeller or a weak motor. All 1: every rotor as identified.
  // A plain array, not an Eigen vector: the parameters stay aligned as doubles (the C API's storage).
  std::array<T, 4> rotor_efficiency = {T(1), T(1), T(1), T(1)};

  /// Lever arm of a rotor's thrust about the roll and pitch axes: l for `plus`, l/√2 for `x`.
  T moment_arm() const { return layout == RotorLayout::plus ? arm_length : arm_length * T(0.70710678118654752440); }

  /// Rotor speed (rad/s) at which one rotor gives thrust f: the rising root of k1 ω + b ω² = f
  /// (docs/theory.md#rotor-curves).
  T rotor_speed(T f) const {
    const T k1 = thrust_coeff_linear;
    return (std::sqrt(k1 * k1 + T(4) * thrust_coeff * f) - k1) / (T(2) * thrust_coeff);
  }
  /// Rotor speed at hover, rotor_speed(m g / 4) (sqrt(m g / 4b) ≈ 225.7 rad/s for the defaults, in
  /// the paper's arithmetic).
  T hover_rotor_speed() const {
    if (thrust_coeff_linear == T(0)) return std::sqrt(mass * gravity / (T(4) * thrust_coeff));
    return rotor_speed(mass * gravity / T(4));
  }

  template <class U> QuadParams<U> cast() const {
    QuadParams<U> r;
    r.mass = U(mass), r.gravity = U(gravity), r.arm_length = U(arm_length), r.Ixx = U(Ixx), r.Iyy = U(Iyy), r.Izz = U(Izz);
    r.rotor_inertia = U(rotor_inertia), r.thrust_coeff = U(thrust_coeff), r.drag_coeff = U(drag_coeff);
    r.air_drag_linear = U(air_drag_linear), r.air_drag_quadratic = U(air_drag_quadratic);
    r.thrust_coeff_linear = U(thrust_coeff_linear), r.drag_coeff_linear = U(drag_coeff_linear);
    r.air_drag_axial = U(air_drag_axial), r.layout = layout;
    for (int i = 0; i < 4; ++i) r.rotor_efficiency[i] = U(rotor_efficiency[i]);
    return r;
  }
};

/// The quotients of a vehicle's parameters that the plant, the mixing and the controller's
/// inversion multiply by. The parameters are fixed during a run, so each division is made once
/// here instead of at every RK4 stage and control update: divisions are the slowest arithmetic,
/// above all on SIMD packs (docs/design.md#step-cost).
template <class T> struct VehicleFactors {
  T inv_mass, gravity;
  T coupling_roll, coupling_pitch, coupling_yaw;  // (Iyy−Izz)/Ixx, (Izz−Ixx)/Iyy, (Ixx−Iyy)/Izz
  T gyro_roll, gyro_pitch;                        // Jr/Ixx, Jr/Iyy
  T gain_roll, gain_pitch, gain_yaw;              // a/Ixx, a/Iyy, 1/Izz with a the moment arm: angular acceleration per N, N, N m
  T inertia_roll, inertia_pitch, inertia_yaw;     // Ixx/a, Iyy/a, Izz: the inverse gains, for the inversion
  T per_thrust, per_lift, per_drag;               // 1/(4b), 1/(2b), 1/(4d): inverse mixing
  T drag_linear, drag_quadratic, drag_axial;      // c1/m, c2/m, c_axial/m: air drag per unit mass (docs/theory.md#air-drag)
  lanes::Mask<T> has_drag;                        // any is non-zero: the plant computes the drag term
  T thrust_linear, thrust_quadratic;              // k1, b: the thrust curve, for the inverse (docs/theory.md#rotor-curves)
  lanes::Mask<T> has_linear_thrust;               // k1 ≠ 0: the rotor speeds solve the thrust curve's quadratic
  std::array<T, 4> per_efficiency;                // 1/η_i: the curve's thrust a rotor must be asked for (theory.md#rotor-efficiency)
  lanes::Mask<T> uneven;                          // any η_i ≠ 1
  RotorLayout layout;

  VehicleFactors() : VehicleFactors(QuadParams<T>{}) {}
  explicit VehicleFactors(const QuadParams<T>& p)
      : inv_mass(T(1) / p.mass), gravity(p.gravity), coupling_roll((p.Iyy - p.Izz) / p.Ixx),
        coupling_pitch((p.Izz - p.Ixx) / p.Iyy), coupling_yaw((p.Ixx - p.Iyy) / p.Izz), gyro_roll(p.rotor_inertia / p.Ixx),
        gyro_pitch(p.rotor_inertia / p.Iyy), gain_roll(p.moment_arm() / p.Ixx), gain_pitch(p.moment_arm() / p.Iyy),
        gain_yaw(T(1) / p.Izz), inertia_roll(p.Ixx / p.moment_arm()), inertia_pitch(p.Iyy / p.moment_arm()), inertia_yaw(p.Izz),
        per_thrust(T(1) / (T(4) * p.thrust_coeff)), per_lift(T(1) / (T(2) * p.thrust_coeff)),
        per_drag(T(1) / (T(4) * p.drag_coeff)), drag_linear(p.air_drag_linear / p.mass),
        drag_quadratic(p.air_drag_quadratic / p.mass), drag_axial(p.air_drag_axial / p.mass),
        has_drag(p.air_drag_linear > T(0) || p.air_drag_quadratic > T(0) || p.air_drag_axial != T(0)),
        thrust_linear(p.thrust_coeff_linear), thrust_quadratic(p.thrust_coeff), has_linear_thrust(p.thrust_coeff_linear != T(0)),
        per_efficiency{T(1) / p.rotor_efficiency[0], T(1) / p.rotor_efficiency[1], T(1) / p.rotor_efficiency[2],
                       T(1) / p.rotor_efficiency[3]},
        uneven(p.rotor_efficiency[0] != T(1) || p.rotor_efficiency[1] != T(1) || p.rotor_efficiency[2] != T(1) ||
               p.rotor_efficiency[3] != T(1)),
        layout(p.layout) {}
};

template <class T> Check validate(const QuadParams<T>& p, const char* prefix = "vehicle") {
  using detail::Name;
  Check c;
  detail::require_positive(c, Name(prefix, "mass"), p.mass);
  detail::require_positive(c, Name(prefix, "gravity"), p.gravity);
  detail::require_positive(c, Name(prefix, "arm_length"), p.arm_length);
  detail::require_positive(c, Name(prefix, "Ixx"), p.Ixx);
  detail::require_positive(c, Name(prefix, "Iyy"), p.Iyy);
  detail::require_positive(c, Name(prefix, "Izz"), p.Izz);
  detail::require_nonnegative(c, Name(prefix, "rotor_inertia"), p.rotor_inertia);
  detail::require_positive(c, Name(prefix, "thrust_coeff"), p.thrust_coeff);
  detail::require_positive(c, Name(prefix, "drag_coeff"), p.drag_coeff);
  const auto drag = [&c](const char* name, T v) {
    if (!detail::finite(v) || !(v >= T(0) && v <= T(100))) c.fail(name, "in [0, 100] (0: no air drag)", static_cast<double>(v));
  };
  drag(Name(prefix, "air_drag_linear"), p.air_drag_linear);
  drag(Name(prefix, "air_drag_quadratic"), p.air_drag_quadratic);
  // the body-z coefficient c1 + c_axial is a drag too: never negative
  if (!detail::finite(p.air_drag_axial) || !(p.air_drag_axial >= -p.air_drag_linear && p.air_drag_axial <= T(100)))
    c.fail(Name(prefix, "air_drag_axial"), "in [-air_drag_linear, 100] (c1 + c_axial is the body-z drag)",
           static_cast<double>(p.air_drag_axial));
  // with b > 0 the hover root of k1 ω + b ω² = m g/4 lies on the rising branch whatever k1's sign
  const auto curve = [&c](const char* name, T v) {
    if (!detail::finite(v) || !(std::abs(v) <= T(1))) c.fail(name, "finite, in [-1, 1] (0: the paper's quadratic curve)", static_cast<double>(v));
  };
  curve(Name(prefix, "thrust_coeff_linear"), p.thrust_coeff_linear);
  curve(Name(prefix, "drag_coeff_linear"), p.drag_coeff_linear);
  for (int i = 0; i < 4; ++i) {
    const T e = p.rotor_efficiency[i];
    if (!detail::finite(e) || !(e > T(0) && e <= T(2)))
      c.fail(Name(prefix, i == 0 ? "rotor_efficiency[0]" : i == 1 ? "rotor_efficiency[1]" : i == 2 ? "rotor_efficiency[2]" : "rotor_efficiency[3]"),
             "in (0, 2] (1: the rotor as identified)", static_cast<double>(e));
  }
  if (p.layout != RotorLayout::plus && p.layout != RotorLayout::x)
    c.fail(Name(prefix, "layout"), "plus or x", static_cast<double>(static_cast<int>(p.layout)));
  return c;
}

}  // namespace quadsmc
