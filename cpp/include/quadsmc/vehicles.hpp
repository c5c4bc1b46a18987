// Reference vehicles besides the paper's OS4 (docs/theory.md#crazyflie): the Crazyflie 2.x variants
// whose dynamics the `drone-models` package publishes (github.com/utiasDSL/drone-models, MIT,
// version 0.1.0, drone_models/data/params.toml). The numbers are carried here in that file's own
// units (rpm, N per motor) so that each can be compared with it one to one
// (tests/unit/test_crazyflie.py does); the conversions to the library's units are below.
#pragma once

#include <cstring>

#include "actuators.hpp"
#include "geometric.hpp"

namespace quadsmc {

/// One Crazyflie variant as drone-models publishes it: a body (mass, inertia, arm), the rpm → thrust
/// and rpm → torque curves, the body-frame linear drag, the motors' first-order time constant, and
/// the thrust range of one motor.
struct CrazyflieData {
  const char* name;
  double mass;               // kg
  double L;                  // m, the arm's lever about roll and pitch (the rotor is at L·√2 from the centre)
  double J[3];               // kg m², the inertia's diagonal (the published matrices are diagonal)
  double rpm2thrust[3];      // N: f = a + b·rpm + c·rpm²
  double rpm2torque[3];      // N m: τ = a + b·rpm + c·rpm²
  double drag_matrix[3];     // kg/s, the diagonal of the body-frame drag matrix (negative: it opposes v)
  double rotor_dyn_coef_simple;  // 1/s, first-order rotor speed dynamics ω̇ = k (ω_cmd − ω)
  double thrust_min, thrust_max;  // N per motor
  double prop_inertia;       // kg m², one propeller about its axis
};

inline constexpr CrazyflieData crazyflie_data[] = {
    {"cf2x_L250", 0.0319, 0.03253, {16.8e-6, 16.8e-6, 29.8e-6}, {0.0, -5.382196214637237e-7, 2.4582929831265485e-10},
     {0.0, 1.410454111996297e-9, 1.4592584373980652e-12}, {-0.01471782, -0.01471782, -0.01277641}, 6.886705423469015,
     0.012817578393224994, 0.12, 34.52e-9},
    {"cf2x_P250", 0.0318, 0.03253, {16.8e-6, 16.8e-6, 29.8e-6}, {0.0, -3.6200226530383495e-7, 1.6060924304100328e-10},
     {0.0, -2.2665265829562245e-9, 1.1149485566919186e-12}, {-0.01351483, -0.01351483, -0.01677452}, 7.709730027690284,
     0.012817578393224994, 0.12, 26.97e-9},
    {"cf2x_T350", 0.0379, 0.03253, {16.8e-6, 16.8e-6, 29.8e-6}, {0.0, -7.167227176573658e-7, 2.9401303690194613e-10},
     {0.0, 5.815894847811497e-10, 1.331813874166509e-12}, {-0.01556697, -0.01556697, -0.02191672}, 11.352970450445243,
     0.01922636758983749, 0.18, 38.93e-9},
    {"cf21B_500", 0.04338, 0.035355, {25e-6, 28e-6, 49e-6}, {0.0, -3.133427287299859e-7, 4.407354891648379e-10},
     {0.0, 1.65886356219615e-9, 2.4693477924534137e-12}, {-0.02149163, -0.02149163, -0.02359736}, 15.416891997523813,
     0.02136263065537499, 0.2, 38.93e-9},
};

/// Names of the published variants, comma-separated, for messages.
inline constexpr const char* crazyflie_variants = "cf2x_L250, cf2x_P250, cf2x_T350, cf21B_500";

/// The variant called `name`, or nullptr.
inline const CrazyflieData* find_crazyflie(const char* name) {
  if (!name) return nullptr;
  for (const CrazyflieData& d : crazyflie_data)
    if (std::strcmp(d.name, name) == 0) return &d;
  return nullptr;
}

namespace detail {
constexpr double rad_per_rpm = 3.14159265358979323846 / 30.0;  // 2π/60: ω [rad/s] = rad_per_rpm · rpm
}

/// The vehicle of a variant in the library's units (docs/theory.md#crazyflie): rpm curves become
/// k1 ω + b ω² in rad/s, the drag matrix diag(c_xy, c_xy, c_z) becomes c1 = c_xy and
/// c_axial = c_z − c_xy, the rotors sit in the `x` layout at L·√2 from the centre.
template <class T> QuadParams<T> crazyflie_vehicle(const CrazyflieData& d) {
  const double per_rpm = 1.0 / detail::rad_per_rpm;  // rpm per rad/s
  QuadParams<T> p;
  p.mass = T(d.mass);
  p.gravity = T(9.81);
  p.arm_length = T(d.L * 1.41421356237309504880);
  p.Ixx = T(d.J[0]), p.Iyy = T(d.J[1]), p.Izz = T(d.J[2]);
  p.rotor_inertia = T(d.prop_inertia);
  p.thrust_coeff = T(d.rpm2thrust[2] * per_rpm * per_rpm);
  p.thrust_coeff_linear = T(d.rpm2thrust[1] * per_rpm);
  p.drag_coeff = T(d.rpm2torque[2] * per_rpm * per_rpm);
  p.drag_coeff_linear = T(d.rpm2torque[1] * per_rpm);
  p.air_drag_linear = T(-d.drag_matrix[0]);
  p.air_drag_axial = T(d.drag_matrix[0] - d.drag_matrix[2]);
  p.layout = RotorLayout::x;
  return p;
}

/// The variant's motors (docs/theory.md#crazyflie): rotor speeds between those of the published
/// per-motor thrust range, first-order lag τ_m = 1/k of the identified rotor dynamics.
template <class T> ActuatorParams<T> crazyflie_actuators(const CrazyflieData& d) {
  const QuadParams<T> p = crazyflie_vehicle<T>(d);
  ActuatorParams<T> a;
  a.model = ActuatorModel::rotors;
  a.omega_min = p.rotor_speed(T(d.thrust_min));
  a.omega_max = p.rotor_speed(T(d.thrust_max));
  a.motor_time_constant = T(1.0 / d.rotor_dyn_coef_simple);
  return a;
}

/// The Crazyflie firmware's Mellinger controller for one variant, in the firmware's units, as the
/// `drone-controllers` package (utiasDSL, MIT, version 0.1.0, drone_controllers/mellinger/params.toml)
/// carries it from controller_mellinger.c: position gains on N, attitude gains on PWM counts, the
/// thrust-to-PWM constants and the mass the firmware assumes.
struct MellingerFirmwareData {
  const char* name;
  double mass;             // kg, the controller's (the published files note it is not the vehicle's)
  double mass_thrust;      // PWM per N of collective thrust
  double pwm_max;          // PWM counts at thrust_max
  double thrust_max;       // N per motor
  double L;                // m, the arm's lever about roll and pitch
  double thrust2torque;    // m, yaw torque per N of motor thrust
  double kp[3], kd[3], ki[3], i_range[3];                        // position: N/m, N s/m, N/(m s), m s
  double kR[3], kw[3], ki_m[3], kd_omega[3], i_range_m[3], torque_pwm_max[3];  // attitude: PWM per rad, ...
};

namespace detail {
#define QUADSMC_FIRMWARE_GAINS                                                                                     \
  {0.4, 0.4, 1.25}, {0.2, 0.2, 0.5}, {0.05, 0.05, 0.05}, {2.0, 2.0, 0.4}, {70000.0, 70000.0, 60000.0},           \
      {20000.0, 20000.0, 12000.0}, {0.0, 0.0, 500.0}, {200.0, 200.0, 0.0}, {1.0, 1.0, 1500.0}, {32000.0, 32000.0, 32000.0}
}  // namespace detail

inline constexpr MellingerFirmwareData mellinger_firmware_data[] = {
    {"cf2x_L250", 0.029, 132000, 65535, 0.12, 0.03253, 0.007350862856566459, QUADSMC_FIRMWARE_GAINS},
    {"cf2x_P250", 0.029, 132000, 65535, 0.12, 0.03253, 0.0069928948992470565, QUADSMC_FIRMWARE_GAINS},
    {"cf2x_T350", 0.0325, 132000, 65535, 0.18, 0.03253, 0.005355990836477486, QUADSMC_FIRMWARE_GAINS},
    {"cf21B_500", 0.0393, 132000, 65535.0, 0.2, 0.035355, 0.00593893393599368, QUADSMC_FIRMWARE_GAINS},
};
#undef QUADSMC_FIRMWARE_GAINS

inline const MellingerFirmwareData* find_mellinger_firmware(const char* name) {
  if (!name) return nullptr;
  for (const MellingerFirmwareData& d : mellinger_firmware_data)
    if (std::strcmp(d.name, name) == 0) return &d;
  return nullptr;
}

/// The firmware's Mellinger gains in the library's acceleration units (docs/theory.md#mellinger), for a
/// vehicle of inertia J: position gains over the firmware's mass; attitude gains times
/// G = (2 L c/Ixx, 2 L c/Iyy, 4 κ c/Izz), c = thrust_max/pwm_max the N per PWM count of one motor,
/// and twice that for the rotation error and its integral (the firmware's e_R has no ½). The
/// firmware's thrust, mass_thrust · 4c · F·b3, is the library's F·b3 for the model mass
/// `model_mass` = mass_thrust · 4c · mass, which is returned.
template <class T>
T mellinger_firmware_gains(const MellingerFirmwareData& d, const QuadParams<T>& vehicle, Mellinger<T>& position, Mellinger<T>& attitude) {
  const double c = d.thrust_max / d.pwm_max;
  const double G[3] = {2 * d.L * c / double(vehicle.Ixx), 2 * d.L * c / double(vehicle.Iyy), 4 * d.thrust2torque * c / double(vehicle.Izz)};
  for (int i = 0; i < 3; ++i) {
    position.kp[i] = T(d.kp[i] / d.mass), position.kd[i] = T(d.kd[i] / d.mass), position.ki[i] = T(d.ki[i] / d.mass);
    position.i_max[i] = T(d.i_range[i]), position.kdd[i] = T(0), position.limit[i] = std::numeric_limits<T>::infinity();
    attitude.kp[i] = T(2 * G[i] * d.kR[i]), attitude.kd[i] = T(G[i] * d.kw[i]), attitude.ki[i] = T(2 * G[i] * d.ki_m[i]);
    attitude.i_max[i] = T(d.i_range_m[i] / 2), attitude.kdd[i] = T(G[i] * d.kd_omega[i]), attitude.limit[i] = T(G[i] * d.torque_pwm_max[i]);
  }
  return T(d.mass_thrust * 4 * c * d.mass);
}

}  // namespace quadsmc
