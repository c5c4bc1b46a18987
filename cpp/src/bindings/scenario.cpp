// Bindings of the scenario (docs/theory.md#plant, theory.md#disturbances, design.md#simulation and methods.md#metrics), its parts, and the runs: one simulation with a
// built-in or a Python controller, many on the engines.
#include "common.hpp"

namespace quadsmc_py {

inline Check validate_reference(PyReference& r) {
  if (r.ref.kind == ReferenceKind::sampled && r.times.empty()) {
    Check c;
    c.fail_text("reference.kind 'sampled' needs times and positions");
    return c;
  }
  r.samples.reset();
  r.ref.samples = nullptr;
  if (r.ref.kind == ReferenceKind::sampled || !r.times.empty()) {
    auto traj = std::make_shared<SampledTrajectory<T>>();
    Check c = traj->build(r.times, r.xs, r.ys, r.zs, r.yaws);
    if (!c) return c;
    r.samples = traj;
    r.ref.samples = traj.get();
  }
  return validate(r.ref);
}

/// Output buffers of one run; the sink writes row `row` of each.

struct LogBuffers {
  static constexpr const char* names[] = {"t", "state", "reference", "error", "U", "omega", "s_position", "s_attitude",
                                          "attitude_command", "virtual_control", "controller_state", "nees", "nis"};
  static constexpr int widths[] = {1, 12, 4, 4, 4, 4, 3, 3, 3, 3, 12, 1, 1};
  static constexpr int count = 13;
  T* data[count];
  long long row = 0;
};

struct RunLog {
  std::vector<py::array_t<T>> arrays;
  LogBuffers buf;
  long long rows = 0;

  RunLog(const Scenario<T>& sc, long long log_every) {
    const long long steps = sc.steps();
    rows = steps / log_every + 1;
    long long row_width = 0;
    for (int w : LogBuffers::widths) row_width += w;
    const double bytes = double(rows) * double(row_width) * sizeof(T);
    if (bytes > 4.0 * 1024 * 1024 * 1024)
      value_error("log_every is too small for this run: the result would take " + std::to_string(bytes / 1e9) +
                  " GB (at most 4 GiB); raise log_every");
    for (int i = 0; i < LogBuffers::count; ++i) {
      const int w = LogBuffers::widths[i];
      arrays.push_back(w == 1 ? py::array_t<T>(rows) : py::array_t<T>({rows, static_cast<long long>(w)}));
      buf.data[i] = arrays.back().mutable_data();
    }
  }

  void operator()(const LogSample<T>& s) {
    const long long r = buf.row++;
    T* const* d = buf.data;
    d[0][r] = s.t;
    for (int i = 0; i < 12; ++i) d[1][r * 12 + i] = (*s.state)[i];
    for (int i = 0; i < 3; ++i) d[2][r * 4 + i] = s.reference->position[i];
    d[2][r * 4 + 3] = s.reference->yaw;
    for (int i = 0; i < 4; ++i) {
      d[3][r * 4 + i] = s.error[i];
      d[4][r * 4 + i] = (*s.U)[i];
      d[5][r * 4 + i] = (*s.omega)[i];
    }
    for (int i = 0; i < 3; ++i) {
      d[6][r * 3 + i] = s.control->s_position[i];
      d[7][r * 3 + i] = s.control->s_attitude[i];
      d[8][r * 3 + i] = s.control->attitude_command[i];
      d[9][r * 3 + i] = s.control->virtual_control[i];
    }
    for (int i = 0; i < 12; ++i) d[10][r * 12 + i] = (*s.controller_state)[i];
    d[11][r] = s.nees;
    d[12][r] = s.nis;
  }

  py::dict result(const SimOutcome<T>& out, const std::string& ran_on) {
    py::dict result;
    for (int i = 0; i < LogBuffers::count; ++i) {
      py::array_t<T> a = arrays[i];
      if (buf.row < rows) {  // stopped early: keep the rows written
        py::slice sl(0, buf.row, 1);
        a = py::array_t<T>(a[sl]).attr("copy")();
      }
      result[LogBuffers::names[i]] = a;
    }
    result["status"] = out.status == SimStatus::ok ? "ok" : "diverged";
    result["status_detail"] = to_string(out.reason);
    result["stop_time"] = out.stop_time;
    result["metrics"] = metrics_dict(out.metrics);
    result["engine"] = ran_on;
    return result;
  }
};

py::dict run_simulation(const PyScenario& ps, const PyController& pc, long long log_every, const std::string& engine) {
  if (log_every < 1) value_error("log_every must be an integer >= 1 (got " + std::to_string(log_every) + ")");
  // one vehicle: an AVX2 or AVX-512 kernel runs it with its channels as packs
  // (docs/design.md#channel-packs); otherwise, or with engine="scalar", the scalar engine of this module
  const quadsmc_batch_kernel_simulate_fn kernel = single_run_kernel(engine);
  const std::string ran_on = engine_name(engine, true);  // the same choice, by name
  Scenario<T> sc = ps.sc;
  sc.reference = ps.reference.ref;
  raise_if(validate(sc));
  Controller<T> controller(pc.config, pc.model ? *pc.model : sc.vehicle);
  raise_if(controller.validate());
  RunLog log(sc, log_every);
  SimOutcome<T> out;
  {
    py::gil_scoped_release release;  // the whole time loop runs in C++ without the GIL
    if (kernel) {
      const quadsmc_batch_kernel_sink_fn trampoline = [](void* ctx, const void* sample) {
        (*static_cast<RunLog*>(ctx))(*static_cast<const LogSample<T>*>(sample));
      };
      kernel(&sc, &controller, log_every, trampoline, &log, &out);
    } else {
      out = simulate(sc, controller, log, log_every);
    }
  }
  return log.result(out, ran_on);
}

/// A controller of the user's, in Python, in the closed loop of docs/design.md#simulation: an object whose
/// update(t, state, reference) returns U1..U4 (N, N, N, N m). The loop is the C++ one; each
/// control update calls back into Python (the GIL is held for the whole run). A Python exception,
/// a result of the wrong shape or a non-finite command stops the run with a message naming the
/// call and its time, which the caller raises.
struct PythonController {
  py::object obj;
  QuadParams<T> model;  // what the rotor mixer assumes (docs/theory.md#actuators)
  VehicleFactors<T> factors;
  long long updates = 0;
  std::shared_ptr<std::string> error = std::make_shared<std::string>();  // shared by the loop's copy

  PythonController(py::object o, const QuadParams<T>& m) : obj(std::move(o)), model(m), factors(m) {}

  const VehicleFactors<T>& model_factors() const { return factors; }
  void reset() {
    updates = 0;
    if (py::hasattr(obj, "reset")) obj.attr("reset")();
  }
  ControlStatus update(const Vec12<T>& x, const ReferenceSample<T>& ref, T, T dt, ControlOutput<T>& out) {
    const double t = double(updates) * dt;
    ++updates;
    char when[64];
    std::snprintf(when, sizeof(when), "controller.update(t=%.6g s)", t);
    try {
      py::dict r;
      r["position"] = to_array<3>(ref.position);
      r["velocity"] = to_array<3>(ref.velocity);
      r["acceleration"] = to_array<3>(ref.acceleration);
      r["yaw"] = ref.yaw;
      r["yaw_rate"] = ref.yaw_rate;
      r["yaw_acceleration"] = ref.yaw_acceleration;
      py::object u = obj.attr("update")(t, to_array<12>(x), r);
      py::array_t<T> a;
      try {
        a = py::array_t<T, py::array::forcecast>::ensure(u);
      } catch (const py::error_already_set&) {
      }
      if (!a || a.ndim() != 1 || a.shape(0) != 4) {
        std::string shape = "not an array";
        if (a) {
          shape = "(";
          for (py::ssize_t i = 0; i < a.ndim(); ++i) shape += (i ? ", " : "") + std::to_string(a.shape(i));
          shape += a.ndim() == 1 ? ",)" : ")";
        }
        *error = std::string(when) + " returned shape " + shape + "; it must return U1..U4, shape (4,)";
        return ControlStatus::invalid_input;
      }
      for (int i = 0; i < 4; ++i) out.U[i] = a.at(i);
      if (!out.U.allFinite()) {
        *error = std::string(when) + " returned a non-finite command [" + std::to_string(out.U[0]) + ", " + std::to_string(out.U[1]) +
                 ", " + std::to_string(out.U[2]) + ", " + std::to_string(out.U[3]) + "]";
        return ControlStatus::invalid_input;
      }
    } catch (py::error_already_set& e) {
      // the exception's type and message, without pybind11's traceback lines
      *error = std::string(when) + " raised " + py::str(e.type().attr("__name__")).cast<std::string>() + ": " +
               py::str(e.value()).cast<std::string>();
      return ControlStatus::invalid_input;
    }
    out.position_error = x.template segment<3>(0) - ref.position;
    return ControlStatus::ok;
  }
};

py::dict run_python_controller(const PyScenario& ps, py::object obj, const QuadParams<T>& model, long long log_every) {
  if (log_every < 1) value_error("log_every must be an integer >= 1 (got " + std::to_string(log_every) + ")");
  if (!py::hasattr(obj, "update") || !PyCallable_Check(obj.attr("update").ptr()))
    value_error("controller must be a quadsmc.Controller or an object with a method update(t, state, reference) -> U");
  Scenario<T> sc = ps.sc;
  sc.reference = ps.reference.ref;
  raise_if(validate(sc));
  raise_if(validate(model, "model"));
  StackSchedule sch;
  validate(sc.stack, sc.dt, sc.duration, sc.control_every, &sch);
  if (sch.position_every != sch.attitude_every)
    value_error("a Python controller runs both loops in one update(): Scenario.stack.position_rate must equal attitude_rate "
                "(both 0 for control_every)");
  PythonController ctl(obj, model);
  RunLog log(sc, log_every);
  const SimOutcome<T> out = simulate(sc, ctl, log, log_every);  // with the GIL: every update calls Python
  if (!ctl.error->empty()) value_error(*ctl.error);
  return log.result(out, "scalar (Python controller)");
}

/// Runs many (scenario, controller) pairs over worker threads with the GIL released. Each run
/// is independent (its own copies, its own seeded noise), so the results do not depend on the
/// number of workers. Returns one dict per run: status, reason, stop time and the metrics.
void bind_scenario(py::module_& m) {
  // --- Scenario parts -----------------------------------------------------------------------
  auto ac = std::make_shared<Fields<ActuatorParams<T>>>("Actuators");
  ac->custom("model", "'ideal' (U exact, the paper) or 'rotors' (clipped rotor speeds, optional lag)",
             [](ActuatorParams<T>& a, py::handle h) { a.model = to_enum("Actuators.model", h, actuator_names); },
             [](const ActuatorParams<T>& a) { return py::object(py::str(enum_name(a.model, actuator_names))); })
      .scalar("omega_min", &ActuatorParams<T>::omega_min, "rad/s")
      .scalar("omega_max", &ActuatorParams<T>::omega_max, "rad/s")
      .scalar("motor_time_constant", &ActuatorParams<T>::motor_time_constant, "s, first-order motor lag (0: none)")
      .custom("mixer", "'clip' (each rotor's speed clipped to its limits) or 'prioritized' (thrust kept, then roll and pitch, "
              "then yaw reduced to fit; docs/theory.md#mixer-priorities)",
              [](ActuatorParams<T>& a, py::handle h) { a.mixer = to_enum("Actuators.mixer", h, mixer_names); },
              [](const ActuatorParams<T>& a) { return py::object(py::str(enum_name(a.mixer, mixer_names))); });
  bind_value<ActuatorParams<T>>(m, "Actuators", "Actuator model (docs/theory.md#actuators).", ac, [](const ActuatorParams<T>& a) { return validate(a, "Actuators"); })
      .def_static("crazyflie", [](const std::string& variant) { return crazyflie_actuators<T>(crazyflie_variant(variant)); },
                  py::arg("variant") = "cf2x_L250",
                  "The Crazyflie 2.x variant's motors (docs/theory.md#crazyflie): 'rotors' between the speeds of its\n"
                  "published per-motor thrust range, lagged by the identified rotor time constant.");

  auto di = std::make_shared<Fields<DisturbanceParams<T>>>("Disturbance");
  di->custom("enabled", "switch the disturbance on", [](DisturbanceParams<T>& d, py::handle h) { d.enabled = to_bool("Disturbance.enabled", h); },
             [](const DisturbanceParams<T>& d) { return py::object(py::bool_(d.enabled)); })
      .scalar("t_on", &DisturbanceParams<T>::t_on, "s, onset")
      .scalar("t_off", &DisturbanceParams<T>::t_off, "s, end (inf: never)")
      .vec3("steady_position", &DisturbanceParams<T>::steady_position, "m/s^2, steady part c of (d_x, d_y, d_z)")
      .scalar("sigma_position", &DisturbanceParams<T>::sigma_position, "m/s^2, noise standard deviation")
      .vec3("steady_attitude", &DisturbanceParams<T>::steady_attitude, "rad/s^2, steady part of (d_phi, d_theta, d_psi)")
      .scalar("sigma_attitude", &DisturbanceParams<T>::sigma_attitude, "rad/s^2")
      .scalar("sample_time", &DisturbanceParams<T>::sample_time, "s, noise hold time T_s")
      .custom("seed", "noise seed (integer >= 0)",
              [](DisturbanceParams<T>& d, py::handle h) {
                if (!py::isinstance<py::int_>(h) || py::isinstance<py::bool_>(h) || h.cast<py::int_>() < py::int_(0))
                  value_error("Disturbance.seed must be an integer in [0, 2**64)");
                try { d.seed = h.cast<std::uint64_t>(); } catch (const py::cast_error&) { value_error("Disturbance.seed must be an integer in [0, 2**64)"); }
              },
              [](const DisturbanceParams<T>& d) { return py::object(py::int_(d.seed)); });
  bind_value<DisturbanceParams<T>>(m, "Disturbance", "Wind disturbance (docs/theory.md#disturbances): steady part plus held Gaussian noise over [t_on, t_off).",
                                   di, [](const DisturbanceParams<T>& d) { return validate(d, "Disturbance"); })
      .def("evaluate", [](const DisturbanceParams<T>& d, T t) { return to_array<6>(d.evaluate(t)); }, py::arg("t"),
           "(d_x, d_y, d_z, d_phi, d_theta, d_psi) at time t.");

  auto wi = std::make_shared<Fields<WindField>>("Wind");
  wi->vec3("steady", &WindField::steady, "m/s, steady air velocity (x, y, z) in [-100, 100]")
      .custom("turbulence", "Dryden turbulence: 'none', 'light', 'moderate', 'severe' or W20 in m/s (wind speed at 6 m)",
              [](WindField& w, py::handle h) {
                if (py::isinstance<py::str>(h)) {
                  const std::string s = h.cast<std::string>();
                  w.turbulence.enabled = s != "none";
                  if (s == "light") w.turbulence.wind_speed_6m = dryden::light;
                  else if (s == "moderate") w.turbulence.wind_speed_6m = dryden::moderate;
                  else if (s == "severe") w.turbulence.wind_speed_6m = dryden::severe;
                  else if (s != "none") value_error("Wind.turbulence must be 'none', 'light', 'moderate', 'severe' or a number (m/s) (got '" + s + "')");
                } else {
                  w.turbulence.enabled = true;
                  w.turbulence.wind_speed_6m = to_scalar("Wind.turbulence", h);
                }
              },
              [](const WindField& w) -> py::object {
                if (!w.turbulence.enabled) return py::str("none");
                const double v = w.turbulence.wind_speed_6m;
                if (v == dryden::light) return py::str("light");
                if (v == dryden::moderate) return py::str("moderate");
                if (v == dryden::severe) return py::str("severe");
                return py::float_(v);
              })
      .custom("altitude", "m in (0, 304.8], for the turbulence's scales (below 3.048 m: its 3.048 m values)",
              [](WindField& w, py::handle h) { w.turbulence.altitude = to_scalar("Wind.altitude", h); },
              [](const WindField& w) { return py::object(py::float_(w.turbulence.altitude)); })
      .custom("airspeed_floor", "m/s in [0.1, 100], the turbulence's advection speed near hover",
              [](WindField& w, py::handle h) { w.turbulence.airspeed_floor = to_scalar("Wind.airspeed_floor", h); },
              [](const WindField& w) { return py::object(py::float_(w.turbulence.airspeed_floor)); })
      .custom("sample_time", "s in [1e-5, 1]: the turbulence is advanced and held at this period in a run",
              [](WindField& w, py::handle h) { w.turbulence.sample_time = to_scalar("Wind.sample_time", h); },
              [](const WindField& w) { return py::object(py::float_(w.turbulence.sample_time)); })
      .custom("seed", "turbulence seed (integer >= 0)",
              [](WindField& w, py::handle h) {
                if (!py::isinstance<py::int_>(h) || py::isinstance<py::bool_>(h) || h.cast<py::int_>() < py::int_(0))
                  value_error("Wind.seed must be an integer in [0, 2**64)");
                w.turbulence.seed = h.cast<std::uint64_t>();
              },
              [](const WindField& w) { return py::object(py::int_(w.turbulence.seed)); })
      .custom("gust", "switch the discrete 1 - cos gust on", [](WindField& w, py::handle h) { w.gust.enabled = to_bool("Wind.gust", h); },
              [](const WindField& w) { return py::object(py::bool_(w.gust.enabled)); })
      .custom("gust_amplitude", "m/s per axis in [-100, 100]: the gust's size and direction",
              [](WindField& w, py::handle h) { w.gust.amplitude = to_vec3("Wind.gust_amplitude", h); },
              [](const WindField& w) { return py::object(to_array<3>(w.gust.amplitude)); })
      .custom("gust_length", "m in (0, 1e4], d_m", [](WindField& w, py::handle h) { w.gust.length = to_scalar("Wind.gust_length", h); },
              [](const WindField& w) { return py::object(py::float_(w.gust.length)); })
      .custom("gust_start", "s >= 0", [](WindField& w, py::handle h) { w.gust.start = to_scalar("Wind.gust_start", h); },
              [](const WindField& w) { return py::object(py::float_(w.gust.start)); })
      .custom("gust_speed", "m/s in (0, 100], the speed at which the vehicle flies into the gust",
              [](WindField& w, py::handle h) { w.gust.speed = to_scalar("Wind.gust_speed", h); },
              [](const WindField& w) { return py::object(py::float_(w.gust.speed)); });
  bind_value<WindField>(m, "Wind",
                        "The air's velocity (docs/theory.md#wind): steady wind, Dryden turbulence and a discrete gust; it acts "
                        "through the vehicle's air drag (QuadParams.air_drag_linear, air_drag_quadratic; theory.md#air-drag).",
                        wi, [](const WindField& w) { return validate(w); })
      .def("velocity", [](const WindField& w, py::handle t, py::handle speed) {
        // the air velocity along a run at a constant vehicle speed through the air, for plots and checks
        const std::vector<T> ts = to_vector("t", t);
        const T v = to_scalar("speed", speed);
        WindState state(w);
        py::array_t<T> out({static_cast<long long>(ts.size()), 3LL});
        auto o = out.mutable_unchecked<2>();
        double now = 0.0;
        for (std::size_t k = 0; k < ts.size(); ++k) {
          if (k > 0) {
            const double h = ts[k] - ts[k - 1];
            if (!(h > 0)) value_error("t must be increasing");
            state.advance(h, Vec3<T>(v, 0, 0) + w.steady, ts[k]);
          }
          now = ts[k];
          const Vec3<T> a = state.velocity(now) + Vec3<T>::Zero();
          for (int i = 0; i < 3; ++i) o(k, i) = a[i];
        }
        return out;
      }, py::arg("t"), py::arg("speed") = 0.0, "The air velocity (n, 3) at the increasing times t for a vehicle moving at `speed` through the air.");

  m.def("gaussian_sample", &gaussian_sample, py::arg("seed"), py::arg("stream"), py::arg("k"),
        "Standard normal sample k of stream `stream` for `seed` (counter-based, docs/theory.md#disturbances).");

  auto rf = std::make_shared<Fields<PyReference>>("Reference");
  rf->custom("kind", "'spiral', 'hover', 'circle', 'lemniscate' or 'sampled'",
             [](PyReference& r, py::handle h) { r.ref.kind = to_enum("Reference.kind", h, reference_names); },
             [](const PyReference& r) { return py::object(py::str(enum_name(r.ref.kind, reference_names))); })
      .custom("amplitude", "m, A", [](PyReference& r, py::handle h) { r.ref.amplitude = to_scalar("Reference.amplitude", h); },
              [](const PyReference& r) { return py::object(py::float_(r.ref.amplitude)); })
      .custom("angular_rate", "rad/s, omega", [](PyReference& r, py::handle h) { r.ref.angular_rate = to_scalar("Reference.angular_rate", h); },
              [](const PyReference& r) { return py::object(py::float_(r.ref.angular_rate)); })
      .custom("climb_rate", "m/s, v_z of the spiral", [](PyReference& r, py::handle h) { r.ref.climb_rate = to_scalar("Reference.climb_rate", h); },
              [](const PyReference& r) { return py::object(py::float_(r.ref.climb_rate)); })
      .custom("center", "m, (x, y, z) offset / hover point", [](PyReference& r, py::handle h) { r.ref.center = to_vec3("Reference.center", h); },
              [](const PyReference& r) { return py::object(to_array<3>(r.ref.center)); })
      .custom("yaw", "rad, psi_0", [](PyReference& r, py::handle h) { r.ref.yaw = to_scalar("Reference.yaw", h); },
              [](const PyReference& r) { return py::object(py::float_(r.ref.yaw)); })
      .custom("times", "s, sample times of the 'sampled' kind (strictly increasing)",
              [](PyReference& r, py::handle h) { r.times = to_vector("Reference.times", h); },
              [](const PyReference& r) { return py::object(py::array_t<T>(r.times.size(), r.times.data())); })
      .custom("positions", "m, (N, 3) sample positions of the 'sampled' kind",
              [](PyReference& r, py::handle h) {
                py::array_t<T, py::array::forcecast> a;
                try { a = py::array_t<T, py::array::forcecast>::ensure(h); } catch (const py::error_already_set&) {}
                if (!a || a.ndim() != 2 || a.shape(1) != 3) value_error("Reference.positions must be an array of shape (N, 3)");
                r.xs.clear(); r.ys.clear(); r.zs.clear();
                for (py::ssize_t i = 0; i < a.shape(0); ++i) { r.xs.push_back(a.at(i, 0)); r.ys.push_back(a.at(i, 1)); r.zs.push_back(a.at(i, 2)); }
              },
              [](const PyReference& r) {
                py::array_t<T> a({static_cast<py::ssize_t>(r.xs.size()), py::ssize_t(3)});
                for (std::size_t i = 0; i < r.xs.size(); ++i) { a.mutable_at(i, 0) = r.xs[i]; a.mutable_at(i, 1) = r.ys[i]; a.mutable_at(i, 2) = r.zs[i]; }
                return py::object(a);
              })
      .custom("yaw_samples", "rad, optional yaw per sample time of the 'sampled' kind",
              [](PyReference& r, py::handle h) { r.yaws = h.is_none() ? std::vector<T>{} : to_vector("Reference.yaw_samples", h); },
              [](const PyReference& r) { return py::object(py::array_t<T>(r.yaws.size(), r.yaws.data())); });
  bind_value<PyReference>(m, "Reference", "Reference trajectory (docs/theory.md#references).", rf, validate_reference)
      .def("evaluate", [](const PyReference& r, T t) {
        const ReferenceSample<T> s = r.ref.evaluate(t);
        py::dict d;
        d["position"] = to_array<3>(s.position);
        d["velocity"] = to_array<3>(s.velocity);
        d["acceleration"] = to_array<3>(s.acceleration);
        d["yaw"] = s.yaw;
        d["yaw_rate"] = s.yaw_rate;
        d["yaw_acceleration"] = s.yaw_acceleration;
        return d;
      }, py::arg("t"), "Position, velocity, acceleration (3,) and yaw with its rates at time t.");

  auto ms = std::make_shared<Fields<MetricSettings<T>>>("MetricSettings");
  ms->scalar("tol_position", &MetricSettings<T>::tol_position, "m, settling band of x, y, z")
      .scalar("tol_yaw", &MetricSettings<T>::tol_yaw, "rad, settling band of yaw")
      .scalar("error_window_start", &MetricSettings<T>::error_window_start, "s, RMSE/IAE/ITAE window start")
      .scalar("error_window_end", &MetricSettings<T>::error_window_end, "s, window end (inf: run end)")
      .scalar("variation_window_start", &MetricSettings<T>::variation_window_start, "s, control total-variation window start")
      .scalar("variation_window_end", &MetricSettings<T>::variation_window_end, "s, window end")
      .scalar("chatter_frequency", &MetricSettings<T>::chatter_frequency,
              "Hz, the high-frequency share counts the power of U2..U4 above it (docs/methods.md#chattering-metrics)")
      .added_later();
  bind_value<MetricSettings<T>>(m, "MetricSettings", "Metric tolerances and windows (docs/methods.md#metrics).", ms,
                                [](const MetricSettings<T>& s) { return validate(s, "MetricSettings"); });

  auto db = std::make_shared<Fields<DivergenceBounds<T>>>("DivergenceBounds");
  db->scalar("max_position", &DivergenceBounds<T>::max_position, "m")
      .scalar("max_speed", &DivergenceBounds<T>::max_speed, "m/s")
      .scalar("max_tilt", &DivergenceBounds<T>::max_tilt, "rad, |roll| and |pitch|")
      .scalar("max_rate", &DivergenceBounds<T>::max_rate, "rad/s");
  bind_value<DivergenceBounds<T>>(m, "DivergenceBounds", "State bounds beyond which a run stops as 'diverged' (docs/design.md#simulation).", db,
                                  [](const DivergenceBounds<T>& b) {
                                    Scenario<T> s;
                                    s.bounds = b;
                                    return validate(s);
                                  });

  // --- Scenario -----------------------------------------------------------------------------
  auto sc = std::make_shared<Fields<PyScenario>>("Scenario");
  sc->custom("vehicle", "QuadParams of the plant",
             [](PyScenario& s, py::handle h) {
               if (!py::isinstance<QuadParams<T>>(h)) value_error("Scenario.vehicle must be a QuadParams");
               s.sc.vehicle = h.cast<QuadParams<T>>();
             },
             [](const PyScenario& s) { return py::cast(s.sc.vehicle); })
      .custom("plant", "'paper' (eq. 6) or 'rigid_body' (Newton-Euler)",
              [](PyScenario& s, py::handle h) { s.sc.plant = to_enum("Scenario.plant", h, plant_names); },
              [](const PyScenario& s) { return py::object(py::str(enum_name(s.sc.plant, plant_names))); })
      .custom("actuators", "Actuators",
              [](PyScenario& s, py::handle h) {
                if (!py::isinstance<ActuatorParams<T>>(h)) value_error("Scenario.actuators must be an Actuators");
                s.sc.actuators = h.cast<ActuatorParams<T>>();
              },
              [](const PyScenario& s) { return py::cast(s.sc.actuators); })
      .custom("reference", "Reference",
              [](PyScenario& s, py::handle h) {
                if (!py::isinstance<PyReference>(h)) value_error("Scenario.reference must be a Reference");
                s.reference = h.cast<PyReference>();
              },
              [](const PyScenario& s) { return py::cast(s.reference); })
      .custom("disturbance", "Disturbance",
              [](PyScenario& s, py::handle h) {
                if (!py::isinstance<DisturbanceParams<T>>(h)) value_error("Scenario.disturbance must be a Disturbance");
                s.sc.disturbance = h.cast<DisturbanceParams<T>>();
              },
              [](const PyScenario& s) { return py::cast(s.sc.disturbance); })
      .custom("wind", "Wind: the air's velocity, through the vehicle's air drag (docs/theory.md#wind)",
              [](PyScenario& s, py::handle h) {
                if (!py::isinstance<WindField>(h)) value_error("Scenario.wind must be a Wind");
                s.sc.wind = h.cast<WindField>();
              },
              [](const PyScenario& s) { return py::cast(s.sc.wind); })
      .added_later()
      .custom("dt", "s, RK4 step", [](PyScenario& s, py::handle h) { s.sc.dt = to_scalar("Scenario.dt", h); },
              [](const PyScenario& s) { return py::object(py::float_(s.sc.dt)); })
      .custom("duration", "s, T", [](PyScenario& s, py::handle h) { s.sc.duration = to_scalar("Scenario.duration", h); },
              [](const PyScenario& s) { return py::object(py::float_(s.sc.duration)); })
      .custom("control_every", "run the controller every n-th step",
              [](PyScenario& s, py::handle h) {
                if (!py::isinstance<py::int_>(h) || py::isinstance<py::bool_>(h)) value_error("Scenario.control_every must be an integer >= 1");
                const long long v = h.cast<long long>();
                if (v < 1 || v > 1000000000) value_error("Scenario.control_every must be an integer in [1, 1e9]");
                s.sc.control_every = static_cast<int>(v);
              },
              [](const PyScenario& s) { return py::object(py::int_(s.sc.control_every)); })
      .custom("stack", "FlightStack: loop rates, delay, sensors and estimator (docs/theory.md#flight-loop); default: the ideal loop",
              [](PyScenario& s, py::handle h) {
                if (py::isinstance<py::str>(h)) {
                  s.sc.stack = stack_preset(h.cast<std::string>());
                  return;
                }
                if (!py::isinstance<FlightStack<T>>(h)) value_error("Scenario.stack must be a FlightStack or a preset's name");
                s.sc.stack = h.cast<FlightStack<T>>();
              },
              [](const PyScenario& s) { return py::cast(s.sc.stack); })
      .added_later()
      .custom("initial_state", "(12,) initial state [x y z phi theta psi vx vy vz r1 r2 r3]",
              [](PyScenario& s, py::handle h) { s.sc.initial_state = to_vec<12>("Scenario.initial_state", h); },
              [](const PyScenario& s) { return py::object(to_array<12>(s.sc.initial_state)); })
      .custom("metrics", "MetricSettings",
              [](PyScenario& s, py::handle h) {
                if (!py::isinstance<MetricSettings<T>>(h)) value_error("Scenario.metrics must be a MetricSettings");
                s.sc.metrics = h.cast<MetricSettings<T>>();
              },
              [](const PyScenario& s) { return py::cast(s.sc.metrics); })
      .custom("bounds", "DivergenceBounds",
              [](PyScenario& s, py::handle h) {
                if (!py::isinstance<DivergenceBounds<T>>(h)) value_error("Scenario.bounds must be a DivergenceBounds");
                s.sc.bounds = h.cast<DivergenceBounds<T>>();
              },
              [](const PyScenario& s) { return py::cast(s.sc.bounds); });
  bind_value<PyScenario>(m, "Scenario", "A complete simulation problem (docs/design.md#simulation); the defaults are the paper scenario.", sc,
                         [](PyScenario& s) {
                           Check c = validate_reference(s.reference);
                           if (!c) return c;
                           Scenario<T> full = s.sc;
                           full.reference = s.reference.ref;
                           return validate(full);
                         })
      .def_static("paper", [] { return PyScenario{}; }, "The paper scenario of docs/design.md#simulation (spiral, T = 10 s, wind from 5 s, seed 0).")
      .def_property_readonly("steps", [](const PyScenario& s) { return s.sc.steps(); }, "Number of RK4 steps, round(duration / dt).");

}

void bind_runs(py::module_& m) {
  m.def("_simulate", &run_simulation, py::arg("scenario"), py::arg("controller"), py::arg("log_every") = 1,
        py::arg("engine") = "auto");
  m.def("_simulate_python", &run_python_controller, py::arg("scenario"), py::arg("controller"), py::arg("model"),
        py::arg("log_every") = 1, "The closed loop with a Python controller (see quadsmc.simulate).");
  m.def("_run_batch", &run_batch, py::arg("scenarios"), py::arg("controllers"), py::arg("workers") = 1,
        py::arg("progress") = py::none(), py::arg("engine") = "auto",
        "Runs (scenario, controller) pairs on worker threads; metrics per run. engine: 'auto', 'scalar' or a batch path.");
  m.def("engines", &engines_info, "Study engines: the scalar one and each batch path, with whether this machine runs it.");
  m.def("engine", &engine_name, py::arg("requested") = "auto", py::arg("single_run") = false,
        "The engine a study with engine=`requested` uses here ('auto' honours QUADSMC_SIMD); with "
        "single_run=True, the one simulate() uses.");
}

}  // namespace quadsmc_py
