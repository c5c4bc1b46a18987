// Bindings of the vehicle and its plant: QuadParams, mixing, the plant derivative and step, the
// flight-stack adapter's conversions.
#include "common.hpp"

namespace quadsmc_py {

void bind_vehicle(py::module_& m) {
  // --- Vehicle ------------------------------------------------------------------------------
  auto qp = std::make_shared<Fields<QuadParams<T>>>("QuadParams");
  qp->scalar("mass", &QuadParams<T>::mass, "kg")
      .scalar("gravity", &QuadParams<T>::gravity, "m/s^2")
      .scalar("arm_length", &QuadParams<T>::arm_length, "m, rotor to centre of mass")
      .scalar("Ixx", &QuadParams<T>::Ixx, "kg m^2")
      .scalar("Iyy", &QuadParams<T>::Iyy, "kg m^2")
      .scalar("Izz", &QuadParams<T>::Izz, "kg m^2")
      .scalar("rotor_inertia", &QuadParams<T>::rotor_inertia, "kg m^2, Jr")
      .scalar("thrust_coeff", &QuadParams<T>::thrust_coeff, "N s^2, b")
      .scalar("drag_coeff", &QuadParams<T>::drag_coeff, "N m s^2, d")
      .scalar("air_drag_linear", &QuadParams<T>::air_drag_linear, "kg/s in [0, 100], linear air drag on v - w (docs/theory.md#air-drag)")
      .added_later()
      .scalar("air_drag_quadratic", &QuadParams<T>::air_drag_quadratic, "kg/m in [0, 100], quadratic air drag, 1/2 rho Cd A")
      .added_later()
      .scalar("thrust_coeff_linear", &QuadParams<T>::thrust_coeff_linear,
              "N s in [-1, 1], k1 of the thrust curve k1 w + b w^2 (docs/theory.md#rotor-curves; 0: the paper's b w^2)")
      .added_later()
      .scalar("drag_coeff_linear", &QuadParams<T>::drag_coeff_linear, "N m s in [-1, 1], m1 of the torque curve m1 w + d w^2")
      .added_later()
      .scalar("air_drag_axial", &QuadParams<T>::air_drag_axial,
              "kg/s in [-air_drag_linear, 100], extra linear drag along the body z axis (theory.md#air-drag)")
      .added_later()
      .custom("layout", "'plus' (rotors on the body axes, the paper's) or 'x' (at 45 degrees, the Crazyflie's; docs/theory.md#mixing)",
              [](QuadParams<T>& p, py::handle h) { p.layout = to_enum("QuadParams.layout", h, layout_names); },
              [](const QuadParams<T>& p) { return py::object(py::str(enum_name(p.layout, layout_names))); })
      .added_later()
      .custom("rotor_efficiency", "(4,) each in (0, 2]: the share of its curves' thrust and torque each rotor gives "
              "(docs/theory.md#rotor-efficiency; all 1: as identified)",
              [](QuadParams<T>& p, py::handle h) {
                const Vec4<T> v = to_vec<4>("QuadParams.rotor_efficiency", h);
                for (int i = 0; i < 4; ++i) p.rotor_efficiency[i] = v[i];
              },
              [](const QuadParams<T>& p) {
                return py::object(to_array<4>(Vec4<T>(p.rotor_efficiency[0], p.rotor_efficiency[1], p.rotor_efficiency[2],
                                                      p.rotor_efficiency[3])));
              })
      .added_later();
  bind_value<QuadParams<T>>(m, "QuadParams", "Quadrotor parameters (docs/theory.md#default-vehicle, OS4 defaults).", qp,
                            [](const QuadParams<T>& p) { return validate(p, "QuadParams"); })
      .def_property_readonly("hover_rotor_speed", &QuadParams<T>::hover_rotor_speed,
                             "rad/s, the root of k1 w + b w^2 = m g / 4 (sqrt(m g / 4 b) for the paper's curve)")
      .def_property_readonly("moment_arm", &QuadParams<T>::moment_arm, "m, lever of a rotor's thrust about roll and pitch: "
                             "arm_length ('plus') or arm_length / sqrt(2) ('x')")
      .def_static("crazyflie", [](const std::string& variant) { return crazyflie_vehicle<T>(crazyflie_variant(variant)); },
                  py::arg("variant") = "cf2x_L250",
                  "The Crazyflie 2.x variant's identified body, rotor curves and drag (docs/theory.md#crazyflie), from the\n"
                  "drone-models package's published data; ValueError for a variant it does not publish.");
  m.attr("CRAZYFLIE_VARIANTS") = [] {
    py::list names;
    for (const CrazyflieData& d : crazyflie_data) names.append(d.name);
    return py::tuple(names);
  }();

  // --- Free functions -----------------------------------------------------------------------
  m.def("mix", [](py::handle U, const QuadParams<T>& p) { return to_array<4>(mix(to_vec<4>("U", U), p)); }, py::arg("U"), py::arg("params"),
        "Inverse mixing (docs/theory.md#mixing): U (4,) -> rotor speeds (4,), negative squares clipped to 0.");
  m.def("rotor_speeds", [](py::handle U, const QuadParams<T>& p, const ActuatorParams<T>& a) {
    raise_if(validate(a, "actuators"));
    lanes::Mask<T> saturated = false;
    const Vec4<T> omega = rotor_targets(to_vec<4>("U", U), VehicleFactors<T>(p), a, saturated);
    return py::make_tuple(to_array<4>(omega), saturated);
  }, py::arg("U"), py::arg("params"), py::arg("actuators"),
        "The rotor speeds the rotors model aims for (docs/theory.md#mixer-priorities): U (4,) mixed with params' "
        "coefficients by the actuators' mixer and limited to [omega_min, omega_max]; returns (omega (4,), saturated).");
  m.def("unmix", [](py::handle w, const QuadParams<T>& p) {
    const Vec4<T> omega = to_vec<4>("omega", w);
    if ((omega.array() < 0).any()) value_error("omega must be >= 0 (rotor speeds, rad/s)");
    return to_array<4>(unmix(omega, p));
  }, py::arg("omega"), py::arg("params"), "Mixing (docs/theory.md#mixing): rotor speeds (4,) -> U (4,).");
  m.def("omega_r", [](py::handle w, py::handle layout) {
    return omega_r(to_vec<4>("omega", w), to_enum("layout", layout, layout_names));
  }, py::arg("omega"), py::arg("layout") = "plus",
        "Net rotor speed about +z_B (docs/theory.md#mixing): w2 + w4 - w1 - w3 ('plus'), w1 + w3 - w2 - w4 ('x').");
  m.def("quaternion_from_euler", [](T phi, T theta, T psi) { return to_array<4>(quaternion_from_euler(phi, theta, psi)); },
        py::arg("phi"), py::arg("theta"), py::arg("psi"),
        "Unit quaternion (w, x, y, z) of ZYX Euler angles, R = Rz(psi) Ry(theta) Rx(phi) (docs/design.md#flight-adapter).");
  m.def("controller_state", [](py::handle position, py::handle velocity, py::handle quaternion, py::handle body_rates,
                               T max_pitch) {
        return to_array<12>(state_from_flight("controller_state", position, velocity, quaternion, body_rates, max_pitch));
      }, py::arg("position"), py::arg("velocity"), py::arg("quaternion"), py::arg("body_rates"), py::arg("max_pitch") = 1.5,
      "The controller's 12-state (Euler angles and Euler rates) from a flight stack's position, velocity,\n"
      "attitude quaternion (w, x, y, z) and body rates (docs/design.md#flight-adapter). ValueError for a non-unit\n"
      "quaternion or a pitch beyond max_pitch (the Euler-rate singularity).");
  m.def("plant_derivative", [](py::handle x, py::handle U, T Wr, py::handle d, const QuadParams<T>& p, py::handle model, py::handle air) {
    if (!std::isfinite(Wr)) value_error("omega_r must be finite");
    const Vec3<T> w = air.is_none() ? Vec3<T>::Zero() : to_vec<3>("air", air);
    return to_array<12>(plant_derivative(to_vec<12>("state", x), to_vec<4>("U", U), Wr, to_vec<6>("disturbance", d), p,
                                         to_enum("model", model, plant_names), w));
  }, py::arg("state"), py::arg("U"), py::arg("omega_r"), py::arg("disturbance"), py::arg("params"), py::arg("model") = "paper",
        py::arg("air") = py::none(),
        "State derivative (12,) of the 'paper' or 'rigid_body' model (docs/theory.md#plant); `air` the air's velocity (m/s),\n"
        "which acts through the vehicle's air drag (theory.md#air-drag; None: still air).");
  m.def("plant_step", [](py::handle x, py::handle U, T Wr, py::handle d, const QuadParams<T>& p, py::handle model, T dt, py::handle air) {
    if (!std::isfinite(Wr)) value_error("omega_r must be finite");
    if (!(dt > T(0)) || !std::isfinite(dt)) value_error("dt must be finite and > 0 (got " + std::to_string(dt) + ")");
    raise_if(validate(p, "params"));
    const Vec3<T> w = air.is_none() ? Vec3<T>::Zero() : to_vec<3>("air", air);
    return to_array<12>(rk4_step(to_vec<12>("state", x), to_vec<4>("U", U), Wr, to_vec<6>("disturbance", d), p,
                                 to_enum("model", model, plant_names), dt, w));
  }, py::arg("state"), py::arg("U"), py::arg("omega_r"), py::arg("disturbance"), py::arg("params"), py::arg("model") = "paper",
        py::arg("dt") = 1e-4, py::arg("air") = py::none(),
        "One RK4 step (docs/design.md#simulation) of the plant with U, the net rotor speed omega_r and the disturbance\n"
        "(d_x, d_y, d_z, d_phi, d_theta, d_psi) held over dt: the step quadsmc.simulate takes, for a loop of your own\n"
        "(with quadsmc.FlightController it reproduces simulate(engine='scalar') bit for bit).");
  m.def("euler_rates", [](py::handle eta, py::handle w) {
    const Vec3<T> e = to_vec<3>("eta", eta);
    return to_array<3>(euler_rates(e[0], e[1], to_vec<3>("body_rate", w)));
  }, py::arg("eta"), py::arg("body_rate"), "Euler rates W(eta) omega (docs/theory.md#rigid-body).");

}

}  // namespace quadsmc_py
