// Bindings of the dual-loop controller (docs/theory.md#dual-loop): Controller, default_controller and the
// stepping FlightController.
#include "common.hpp"

namespace quadsmc_py {

inline py::object law_object(const ChannelLaw<T>& law) {
  switch (law.kind) {
    case LawKind::gftsmc: return py::cast(law.gftsmc);
    case LawKind::ntsmc: return py::cast(law.ntsmc);
    case LawKind::smc: return py::cast(law.smc);
    case LawKind::pid: return py::cast(law.pid);
    case LawKind::stsmc: return py::cast(law.stsmc);
    case LawKind::composite: return py::cast(law.composite);
    case LawKind::mellinger: return py::cast(law.mellinger);
    case LawKind::se3: return py::cast(law.se3);
    case LawKind::indi: return py::cast(law.indi);
    case LawKind::l1: return py::cast(law.l1);
  }
  return py::none();
}

inline ChannelLaw<T> law_from(const std::string& name, py::handle h) {
  ChannelLaw<T> law;
  if (py::isinstance<GFTSMC<T>>(h)) { law.kind = LawKind::gftsmc; law.gftsmc = h.cast<GFTSMC<T>>(); }
  else if (py::isinstance<NTSMC<T>>(h)) { law.kind = LawKind::ntsmc; law.ntsmc = h.cast<NTSMC<T>>(); }
  else if (py::isinstance<SMC<T>>(h)) { law.kind = LawKind::smc; law.smc = h.cast<SMC<T>>(); }
  else if (py::isinstance<PID<T>>(h)) { law.kind = LawKind::pid; law.pid = h.cast<PID<T>>(); }
  else if (py::isinstance<STSMC<T>>(h)) { law.kind = LawKind::stsmc; law.stsmc = h.cast<STSMC<T>>(); }
  else if (py::isinstance<Composite<T>>(h)) { law.kind = LawKind::composite; law.composite = h.cast<Composite<T>>(); }
  else if (py::isinstance<Mellinger<T>>(h)) { law.kind = LawKind::mellinger; law.mellinger = h.cast<Mellinger<T>>(); }
  else if (py::isinstance<SE3<T>>(h)) { law.kind = LawKind::se3; law.se3 = h.cast<SE3<T>>(); }
  else if (py::isinstance<INDI<T>>(h)) { law.kind = LawKind::indi; law.indi = h.cast<INDI<T>>(); }
  else if (py::isinstance<L1<T>>(h)) { law.kind = LawKind::l1; law.l1 = h.cast<L1<T>>(); }
  else value_error(name + " must be a law: GFTSMC, NTSMC, SMC, PID, STSMC, Composite, Mellinger, SE3, INDI or L1");
  return law;
}

/// A controller stepped from the caller's own loop (a user's simulator, a ROS node, a hardware
/// loop): the C++ Controller of docs/theory.md#dual-loop with its filter and integrator state kept
/// between calls, and the Ω_r of its previous command (theory.md#actuators, ideal actuators: inverse mixing
/// with the model) unless the caller measures it.
struct PyFlightController {
  Controller<T> ctl;
  QuadParams<T> model;
  T Omega_r_prev = T(0);
  long long updates = 0;
};

inline ReferenceSample<T> reference_from(const char* fn, py::handle h) {
  if (!py::isinstance<py::dict>(h))
    value_error(std::string(fn) + ": reference must be a dict with position, velocity, acceleration, yaw, yaw_rate, "
                "yaw_acceleration (what Reference.evaluate(t) returns)");
  const py::dict d = py::reinterpret_borrow<py::dict>(h);
  ReferenceSample<T> r;
  const auto get = [&](const char* key) -> py::object {
    if (!d.contains(key)) value_error(std::string(fn) + ": reference has no '" + key + "'");
    return d[key];
  };
  r.position = to_vec<3>("reference['position']", get("position"));
  r.velocity = to_vec<3>("reference['velocity']", get("velocity"));
  r.acceleration = to_vec<3>("reference['acceleration']", get("acceleration"));
  const auto finite = [&](const char* key) {
    const T v = to_scalar(std::string("reference['") + key + "']", get(key));
    if (!std::isfinite(v)) value_error(std::string(fn) + ": reference['" + key + "'] must be finite (got " + std::to_string(v) + ")");
    return v;
  };
  r.yaw = finite("yaw");
  r.yaw_rate = finite("yaw_rate");
  r.yaw_acceleration = finite("yaw_acceleration");
  return r;
}

inline py::dict flight_update(PyFlightController& fc, const char* fn, const Vec12<T>& x, py::handle reference, T dt, py::handle omega_r_in) {
  const ReferenceSample<T> r = reference_from(fn, reference);
  if (!(dt > T(0)) || !std::isfinite(dt)) value_error(std::string(fn) + ": dt must be finite and > 0 (got " + std::to_string(dt) + ")");
  if (!detail::all_finite(x)) value_error(std::string(fn) + ": the state must be finite");
  T Wr = fc.Omega_r_prev;
  if (!omega_r_in.is_none()) {
    Wr = to_scalar("omega_r", omega_r_in);
    if (!std::isfinite(Wr)) value_error(std::string(fn) + ": omega_r must be finite");
  }
  ControlOutput<T> out;
  if (fc.ctl.update(x, r, Wr, dt, out) != ControlStatus::ok || !out.U.allFinite())
    value_error(std::string(fn) + ": the controller refused its input at update " + std::to_string(fc.updates));
  const Vec4<T> w = mix(out.U, fc.model);
  fc.Omega_r_prev = omega_r(w, fc.model.layout);
  ++fc.updates;
  py::dict d;
  d["U"] = to_array<4>(out.U);
  d["omega"] = to_array<4>(w);
  d["s_position"] = to_array<3>(out.s_position);
  d["s_attitude"] = to_array<3>(out.s_attitude);
  d["attitude_command"] = to_array<3>(out.attitude_command);
  d["virtual_control"] = to_array<3>(out.virtual_control);
  d["disturbance_position"] = to_array<3>(out.disturbance_position);
  d["disturbance_attitude"] = to_array<3>(out.disturbance_attitude);
  d["tilt_limited"] = static_cast<bool>(out.tilt_limited);
  d["thrust_floored"] = static_cast<bool>(out.thrust_floored);
  return d;
}

void bind_controller(py::module_& m) {
  // --- Controller ---------------------------------------------------------------------------
  auto ct = std::make_shared<Fields<PyController>>("Controller");
  ct->custom("position", "law of the position loop (x, y, z)",
             [](PyController& c, py::handle h) { c.config.position = law_from("Controller.position", h); },
             [](const PyController& c) { return law_object(c.config.position); })
      .custom("attitude", "law of the attitude loop (roll, pitch, yaw)",
              [](PyController& c, py::handle h) { c.config.attitude = law_from("Controller.attitude", h); },
              [](const PyController& c) { return law_object(c.config.attitude); });
  // the scalar options from their one description (ControllerConfig::settings()), command_filter
  // after max_thrust as before (the field order is the repr's, which stored studies hold)
  const auto options = ControllerConfig<T>::settings();
  for (std::size_t k = 0; k < options.size(); ++k) {
    const auto& s = options[k];
    const auto member = s.member;
    const std::string full = std::string("Controller.") + s.name;
    ct->custom(s.name, (std::string(s.doc) + " (" + s.unit + "; " + s.allowed.text + ")").c_str(),
               [member, full](PyController& c, py::handle h) { c.config.*member = to_scalar(full, h); },
               [member](const PyController& c) { return py::object(py::float_(c.config.*member)); });
    if (s.added_later) ct->added_later();
    if (std::string(s.name) == "max_thrust")
      ct->custom("command_filter", "filter the attitude command (docs/theory.md#command-filter)",
                 [](PyController& c, py::handle h) { c.config.command_filter = to_bool("Controller.command_filter", h); },
                 [](const PyController& c) { return py::object(py::bool_(c.config.command_filter)); });
  }
  ct->custom("model", "QuadParams the controller assumes, or None for the scenario's vehicle",
              [](PyController& c, py::handle h) {
                if (h.is_none()) c.model.reset();
                else if (py::isinstance<QuadParams<T>>(h)) c.model = h.cast<QuadParams<T>>();
                else value_error("Controller.model must be a QuadParams or None");
              },
              [](const PyController& c) { return c.model ? py::cast(*c.model) : py::none(); });
  bind_value<PyController>(m, "Controller", "Dual-loop controller (docs/theory.md#dual-loop): position law -> inversion -> command filter -> attitude law.",
                           ct, [](const PyController& c) {
                             Check r = validate(c.config);
                             if (r && c.model) r = validate(*c.model, "Controller.model");
                             return r;
                           },
                           [] {
                             // the laws default to the default GFTSMC's gains; the options to their own
                             // defaults (no observer): a preset's options come with default_controller
                             ControllerConfig<T> c = default_controller_config<T>(LawKind::gftsmc);
                             const ControllerConfig<T> plain;
                             c.position_observer_bandwidth = plain.position_observer_bandwidth;
                             c.attitude_observer_bandwidth = plain.attitude_observer_bandwidth;
                             return PyController{c, std::nullopt};
                           })
      .def_property_readonly("kind", [](const PyController& c) {
        return c.config.position.kind == c.config.attitude.kind ? std::string(to_string(c.config.position.kind))
                                                                : std::string(to_string(c.config.position.kind)) + "/" + to_string(c.config.attitude.kind);
      }, "Law kind of both loops ('gftsmc', ...), or 'position/attitude' when they differ.");

  m.def("default_controller", [](py::handle kind, const std::string& preset) {
    const LawKind k = to_enum<LawKind>("kind", kind, law_names);
    Preset p = default_preset;
    if (!preset_from_name(preset.c_str(), p))
      value_error(std::string("preset must be one of ") + preset_list + " (got '" + preset + "')");
    return PyController{default_controller_config<T>(k, p), std::nullopt};
  }, py::arg("kind") = "gftsmc", py::arg("preset") = preset_names[static_cast<int>(default_preset)],
     "The default controller of a kind: 'gftsmc', 'ntsmc', 'smc', 'pid', 'stsmc', 'mellinger', 'se3', 'indi' or 'l1'.\n\n"
     "preset='paper_flight_robust' (DEFAULT_PRESET, the default everywhere) is tuned for the vehicles, winds, sensors,\n"
     "delays and loop rates of the paper vehicle's flight loop with the controller keeping the nominal model\n"
     "(docs/methods.md#flight-loop-study; Study.builtin('paper_flight')), and carries the position loop's observer where\n"
     "the variant with it was chosen; 'crazyflie_flight_robust' is the same procedure in the Crazyflie's loop\n"
     "(Study.builtin('crazyflie_flight')). preset='robust' is the same procedure in the ideal loop (10 kHz, the true\n"
     "state: methods.md#robust-tuning); preset='nominal' is tuned on the exact paper scenario (methods.md#tuning), the\n"
     "setting of the paper's comparison. 'crazyflie_robust' and 'crazyflie_nominal' are those two procedures on the\n"
     "Crazyflie study (methods.md#crazyflie-study; Study.builtin('crazyflie')). The geometric laws 'mellinger', 'se3',\n"
     "'indi' and 'l1' are tuned by the same procedures (docs/theory.md#geometric); mellinger_firmware gives the\n"
     "firmware's gains.");
  m.attr("DEFAULT_PRESET") = preset_names[static_cast<int>(default_preset)];
  m.attr("PRESETS") = [] {
    py::list names;
    for (int i = 0; i < preset_count; ++i) names.append(preset_names[i]);
    return py::tuple(names);
  }();

  m.def("mellinger_firmware", [](const std::string& variant) {
    const MellingerFirmwareData* d = find_mellinger_firmware(variant.c_str());
    if (!d) value_error("variant must be one of the Crazyflie variants drone-models publishes: " + std::string(crazyflie_variants) +
                        " (got '" + variant + "')");
    PyController c{default_controller_config<T>(LawKind::mellinger), std::nullopt};
    QuadParams<T> model = crazyflie_vehicle<T>(crazyflie_variant(variant));
    model.mass = mellinger_firmware_gains(*d, model, c.config.position.mellinger, c.config.attitude.mellinger);
    c.model = model;
    return c;
  }, py::arg("variant") = "cf2x_L250",
     "The Crazyflie firmware's Mellinger controller for a variant (docs/theory.md#mellinger): its published gains in\n"
     "acceleration units, and as the model the variant with the mass the firmware's thrust conversion implies\n"
     "(mass_thrust * 4 thrust_max / pwm_max times the firmware's mass: 0.0280 kg for the cf2x_L250, whose mass is\n"
     "0.0319 kg; the integral takes up the difference, as on the vehicle).");

  py::class_<PyFlightController>(m, "FlightController",
      "A dual-loop controller stepped from your own loop (docs/theory.md#dual-loop): one update per call, the\n"
      "command filter, the PID integrators and the previous command's net rotor speed kept between calls.\n\n"
      "FlightController(controller, model=None): `controller` a quadsmc.Controller; the model it assumes is\n"
      "controller.model, else `model`, else the default vehicle QuadParams().\n\n"
      "    fc = quadsmc.FlightController(quadsmc.default_controller('gftsmc'))\n"
      "    ref = quadsmc.Scenario.paper().reference.evaluate(0.0)\n"
      "    out = fc.update(x12, ref, dt=1e-4)          # x12: [x y z phi theta psi vx vy vz, Euler rates]\n"
      "    out = fc.update_flight(p, v, q_wxyz, body_rates, ref, dt=1e-4)   # a flight stack's view\n"
      "    out['U'], out['omega']                      # U1..U4 (N, N, N, N m), rotor speeds (rad/s)\n\n"
      "Driven with the same plant, it gives quadsmc.simulate(engine='scalar') bit for bit.")
      .def(py::init([](const PyController& pc, py::object model) {
             PyFlightController fc;
             if (pc.model) fc.model = *pc.model;
             else if (!model.is_none()) fc.model = model.cast<QuadParams<T>>();
             raise_if(validate(fc.model, "model"));
             fc.ctl = Controller<T>(pc.config, fc.model);
             raise_if(fc.ctl.validate());
             fc.ctl.reset();
             return fc;
           }),
           py::arg("controller"), py::arg("model") = py::none())
      .def("update", [](PyFlightController& fc, py::handle x, py::handle reference, T dt, py::handle omega_r) {
             return flight_update(fc, "FlightController.update", to_vec<12>("x", x), reference, dt, omega_r);
           },
           py::arg("x"), py::arg("reference"), py::arg("dt"), py::arg("omega_r") = py::none(),
           "One update from the 12-state x (Euler angles and Euler rates, docs/theory.md#frames) and a reference sample\n"
           "(a dict as Reference.evaluate returns). dt: the control period (s). omega_r: the measured net rotor speed\n"
           "(rad/s); None takes the previous command's (inverse mixing with the model). Returns a dict with U,\n"
           "omega, s_position, s_attitude, attitude_command, virtual_control, tilt_limited. ValueError names\n"
           "what is wrong (non-finite state or reference, dt <= 0).")
      .def("update_flight", [](PyFlightController& fc, py::handle position, py::handle velocity, py::handle quaternion,
                               py::handle body_rates, py::handle reference, T dt, T max_pitch) {
             const char* fn = "FlightController.update_flight";
             return flight_update(fc, fn, state_from_flight(fn, position, velocity, quaternion, body_rates, max_pitch), reference,
                                  dt, py::none());
           },
           py::arg("position"), py::arg("velocity"), py::arg("quaternion"), py::arg("body_rates"), py::arg("reference"),
           py::arg("dt"), py::arg("max_pitch") = 1.5,
           "One update from a flight stack's view: position, velocity (m, m/s, z up), attitude quaternion (w, x, y, z)\n"
           "and body rates (rad/s), converted as in docs/design.md#flight-adapter. ValueError for a non-unit quaternion or a\n"
           "pitch beyond max_pitch.")
      .def("measure_rotor_speeds", [](PyFlightController& fc, py::handle omega) {
             const Vec4<T> w = to_vec<4>("omega", omega);
             for (int i = 0; i < 4; ++i)
               if (!std::isfinite(w[i]) || w[i] < 0)
                 value_error("FlightController.measure_rotor_speeds: omega must be 4 finite speeds >= 0 rad/s (got " +
                             std::to_string(w[i]) + " for rotor " + std::to_string(i + 1) + ")");
             fc.ctl.measure_rotor_speeds(w);
           },
           py::arg("omega"),
           "The rotor speeds the vehicle measures (rad/s, rotors 1..4), for the next update: INDI takes its\n"
           "rotor_feedback share of the applied command from them (motor-speed feedback, docs/theory.md#indi).")
      .def("reset", [](PyFlightController& fc) { fc.ctl.reset(); fc.Omega_r_prev = T(0); fc.updates = 0; },
           "Forgets the command filter, the integrators and the previous command.")
      .def_property_readonly("updates", [](const PyFlightController& fc) { return fc.updates; }, "Updates made since the last reset.")
      .def_property_readonly("model", [](const PyFlightController& fc) { return fc.model; }, "The vehicle model the controller assumes.");
}

}  // namespace quadsmc_py
