// Vehicle parameters (docs/theory.md#default-vehicle) and their validation.
#pragma once

#include "types.hpp"

namespace quadsmc {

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

  /// Rotor speed at hover, sqrt(m g / 4b) (≈ 225.7 rad/s for the defaults).
  T hover_rotor_speed() const { return std::sqrt(mass * gravity / (T(4) * thrust_coeff)); }

  template <class U> QuadParams<U> cast() const {
    return {U(mass),          U(gravity),      U(arm_length),      U(Ixx),           U(Iyy),
            U(Izz),           U(rotor_inertia), U(thrust_coeff),   U(drag_coeff),    U(air_drag_linear),
            U(air_drag_quadratic)};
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
  T gain_roll, gain_pitch, gain_yaw;              // l/Ixx, l/Iyy, 1/Izz: angular acceleration per N, N, N m
  T inertia_roll, inertia_pitch, inertia_yaw;     // Ixx/l, Iyy/l, Izz: the inverse gains, for the inversion
  T per_thrust, per_lift, per_drag;               // 1/(4b), 1/(2b), 1/(4d): inverse mixing
  T drag_linear, drag_quadratic;                  // c1/m, c2/m: air drag per unit mass (docs/theory.md#air-drag)
  lanes::Mask<T> has_drag;                        // either is non-zero: the plant computes the drag term

  VehicleFactors() : VehicleFactors(QuadParams<T>{}) {}
  explicit VehicleFactors(const QuadParams<T>& p)
      : inv_mass(T(1) / p.mass), gravity(p.gravity), coupling_roll((p.Iyy - p.Izz) / p.Ixx),
        coupling_pitch((p.Izz - p.Ixx) / p.Iyy), coupling_yaw((p.Ixx - p.Iyy) / p.Izz), gyro_roll(p.rotor_inertia / p.Ixx),
        gyro_pitch(p.rotor_inertia / p.Iyy), gain_roll(p.arm_length / p.Ixx), gain_pitch(p.arm_length / p.Iyy),
        gain_yaw(T(1) / p.Izz), inertia_roll(p.Ixx / p.arm_length), inertia_pitch(p.Iyy / p.arm_length), inertia_yaw(p.Izz),
        per_thrust(T(1) / (T(4) * p.thrust_coeff)), per_lift(T(1) / (T(2) * p.thrust_coeff)),
        per_drag(T(1) / (T(4) * p.drag_coeff)), drag_linear(p.air_drag_linear / p.mass),
        drag_quadratic(p.air_drag_quadratic / p.mass), has_drag(p.air_drag_linear > T(0) || p.air_drag_quadratic > T(0)) {}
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
  return c;
}

}  // namespace quadsmc
