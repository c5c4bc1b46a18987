// Bindings of the flight loop's parts (docs/theory.md#flight-loop): the IMU, the position sensor, the
// estimator's settings and the whole stack, with the presets of cpp/include/quadsmc/sensing.hpp.
#include <cstring>

#include "common.hpp"

namespace quadsmc_py {

namespace {
const std::vector<std::pair<const char*, PositionSource>> source_names = {
    {"none", PositionSource::none}, {"motion_capture", PositionSource::motion_capture}, {"gnss", PositionSource::gnss}};
const std::vector<std::pair<const char*, EstimatorKind>> estimator_names = {{"truth", EstimatorKind::truth}, {"eskf", EstimatorKind::eskf}};

/// A stack's part checked on its own: what does not depend on the run (the rates' fit to dt is
/// checked with the scenario).
template <class Part> Check check_part(const Part& part, const char* owner) {
  FlightStack<T> s;
  if constexpr (std::is_same_v<Part, ImuParams<T>>) s.imu = part;
  if constexpr (std::is_same_v<Part, PositionSensorParams<T>>) s.position_sensor = part;
  if constexpr (std::is_same_v<Part, EstimatorParams<T>>) s.estimator.gate = part.gate, s.estimator.max_refused_time = part.max_refused_time,
                                                           s.estimator.initial_position_sigma = part.initial_position_sigma,
                                                           s.estimator.initial_velocity_sigma = part.initial_velocity_sigma,
                                                           s.estimator.initial_attitude_sigma = part.initial_attitude_sigma;
  Check c = validate(s, 0.0, 0.0, 1);
  if (!c) {
    // "stack.imu.x" → "Imu.x": the message names the class the caller built
    std::string m = c.message;
    for (const char* prefix : {"stack.imu.", "stack.position_sensor.", "stack.estimator."})
      if (m.rfind(prefix, 0) == 0) m = std::string(owner) + "." + m.substr(std::strlen(prefix));
    Check r;
    r.fail_text(m.c_str());
    return r;
  }
  return c;
}

std::vector<std::pair<std::string, FlightStack<T>>> stack_presets() {
  return {{"ideal", Stacks<T>::ideal()}, {"crazyflie", Stacks<T>::crazyflie()}, {"px4", Stacks<T>::px4()}, {"px4_rtk", Stacks<T>::px4_rtk()}};
}
}  // namespace

FlightStack<T> stack_preset(const std::string& name) {
  std::string names;
  for (const auto& [n, s] : stack_presets()) {
    if (n == name) return s;
    names += (names.empty() ? "'" : ", '") + n + "'";
  }
  value_error("unknown stack preset '" + name + "' (presets: " + names + ")");
}

/// The estimator on its own, for a loop of the caller's (a flight stack's sensor callbacks, a
/// replay of logged data): ticks are IMU samples, the first imu() call is tick 1.
struct PyStateEstimator {
  ErrorStateKalmanFilter<T> filter;
  FlightStack<T> stack;
  long long tick = 0;
};

/// The sensor models of a stack on their own (docs/theory.md#sensors): the samples simulate() feeds
/// its estimator, for a loop of the caller's (the firmware in the loop, a replay).
struct PySensors {
  SensorModels<T> models;
  PlantModel plant = PlantModel::paper;
  T gravity = T(9.81);
};

/// A struct's settings (sensing.hpp's one description) as its Python fields, each doc with its unit.
template <class S> void add_settings(Fields<S>& f) {
  for (const auto& s : S::settings())
    f.scalar(s.name, s.member, (std::string(s.doc) + " (" + s.unit + ")").c_str());
}

void bind_stack(py::module_& m) {
  auto imu = std::make_shared<Fields<ImuParams<T>>>("Imu");
  add_settings(*imu);
  bind_value<ImuParams<T>>(m, "Imu", "A 3-axis gyroscope and accelerometer in datasheet quantities (docs/theory.md#sensors).", imu,
                           [](const ImuParams<T>& i) { return check_part(i, "Imu"); })
      .def_static("bmi088", &Stacks<T>::bmi088, "Bosch BMI088 (Crazyflie 2.1) at 1 kHz: its data sheet's typical values.")
      .def_static("icm42688p", &Stacks<T>::icm42688p, "TDK InvenSense ICM-42688-P (Pixhawk 6-class) at 1 kHz.");

  auto ps = std::make_shared<Fields<PositionSensorParams<T>>>("PositionSensor");
  ps->custom("kind", "'none', 'motion_capture' or 'gnss'",
             [](PositionSensorParams<T>& p, py::handle h) { p.kind = to_enum("PositionSensor.kind", h, source_names); },
             [](const PositionSensorParams<T>& p) { return py::object(py::str(enum_name(p.kind, source_names))); });
  add_settings(*ps);
  ps->custom("attitude", "motion capture also reports the attitude",
              [](PositionSensorParams<T>& p, py::handle h) { p.attitude = to_bool("PositionSensor.attitude", h); },
              [](const PositionSensorParams<T>& p) { return py::object(py::bool_(p.attitude)); });
  bind_value<PositionSensorParams<T>>(m, "PositionSensor", "The position source the estimator fuses (docs/theory.md#sensors).", ps,
                                      [](const PositionSensorParams<T>& p) { return check_part(p, "PositionSensor"); })
      .def_static("motion_capture", &Stacks<T>::motion_capture, "Motion capture: 100 Hz, 0.5 mm, 10 ms (position only).")
      .def_static("gnss", &Stacks<T>::gnss, "u-blox M8N-class GNSS: 10 Hz, 2.1 m, 0.05 m/s, 100 ms.")
      .def_static("gnss_rtk", &Stacks<T>::gnss_rtk, "u-blox ZED-F9P-class GNSS with RTK: 20 Hz, 1 cm, 0.05 m/s, 50 ms.");

  auto es = std::make_shared<Fields<EstimatorParams<T>>>("Estimator");
  es->custom("kind", "'truth' (the true state) or 'eskf' (error-state Kalman filter)",
             [](EstimatorParams<T>& e, py::handle h) { e.kind = to_enum("Estimator.kind", h, estimator_names); },
             [](const EstimatorParams<T>& e) { return py::object(py::str(enum_name(e.kind, estimator_names))); });
  add_settings(*es);
  bind_value<EstimatorParams<T>>(m, "Estimator", "What the controllers are fed (docs/theory.md#kalman-filter).", es,
                                 [](const EstimatorParams<T>& e) { return check_part(e, "Estimator"); });

  auto st = std::make_shared<Fields<FlightStack<T>>>("FlightStack");
  st->scalar("position_rate", &FlightStack<T>::position_rate, "Hz, position loop (0: every control_every-th step)")
      .scalar("attitude_rate", &FlightStack<T>::attitude_rate, "Hz, attitude loop (0: every control_every-th step)")
      .scalar("computation_delay", &FlightStack<T>::computation_delay, "s, from a control sample to its command at the motors")
      .custom("imu", "Imu",
              [](FlightStack<T>& s, py::handle h) {
                if (!py::isinstance<ImuParams<T>>(h)) value_error("FlightStack.imu must be an Imu");
                s.imu = h.cast<ImuParams<T>>();
              },
              [](const FlightStack<T>& s) { return py::cast(s.imu); })
      .custom("position_sensor", "PositionSensor",
              [](FlightStack<T>& s, py::handle h) {
                if (!py::isinstance<PositionSensorParams<T>>(h)) value_error("FlightStack.position_sensor must be a PositionSensor");
                s.position_sensor = h.cast<PositionSensorParams<T>>();
              },
              [](const FlightStack<T>& s) { return py::cast(s.position_sensor); })
      .custom("estimator", "Estimator",
              [](FlightStack<T>& s, py::handle h) {
                if (!py::isinstance<EstimatorParams<T>>(h)) value_error("FlightStack.estimator must be an Estimator");
                s.estimator = h.cast<EstimatorParams<T>>();
              },
              [](const FlightStack<T>& s) { return py::cast(s.estimator); })
      .custom("seed", "sensor noise seed (integer >= 0)",
              [](FlightStack<T>& s, py::handle h) {
                if (!py::isinstance<py::int_>(h) || py::isinstance<py::bool_>(h)) value_error("FlightStack.seed must be an integer in [0, 2**64)");
                try { s.seed = h.cast<std::uint64_t>(); } catch (const py::cast_error&) { value_error("FlightStack.seed must be an integer in [0, 2**64)"); }
              },
              [](const FlightStack<T>& s) { return py::object(py::int_(s.seed)); });
  bind_value<FlightStack<T>>(m, "FlightStack",
                             "A flight stack: loop rates, computation delay, sensors and estimator (docs/theory.md#flight-loop).\n"
                             "The default is the ideal loop: both loops every control_every-th step on the true state.",
                             st, [](const FlightStack<T>& s) { return validate(s, 0.0, 0.0, 1); })
      .def_static("preset", &stack_preset, py::arg("name"),
                  "A whole stack by name: 'ideal', 'crazyflie' (500/100 Hz, BMI088, motion capture, ESKF), 'px4' (250/50 Hz,\n"
                  "ICM-42688-P, GNSS, ESKF) or 'px4_rtk' (the same with an RTK fix); docs/theory.md#stacks gives the sources.")
      .def_static("presets", [] {
        py::list names;
        for (const auto& [n, s] : stack_presets()) names.append(n);
        return names;
      }, "The names FlightStack.preset takes.")
      .def_property_readonly("ideal_loop", &FlightStack<T>::ideal_loop, "Both loops at control_every, no delay.")
      .def_property_readonly("estimated", &FlightStack<T>::estimated, "The controllers are fed the estimator's state.");

  py::class_<PySensors>(m, "Sensors",
                        "The sensor models of a FlightStack (docs/theory.md#sensors) on their own: the IMU and position samples\n"
                        "simulate() feeds its estimator, drawn from the stack's seed, for a loop of your own. start() at\n"
                        "tick 0, then imu(tick, state) at every IMU tick and position(tick, state) when a sample is due.")
      .def(py::init([](const FlightStack<T>& st, T dt, py::handle plant, T gravity) {
             if (!(dt > T(0)) || !std::isfinite(dt)) value_error("dt must be finite and > 0 (s, the plant step)");
             if (!(gravity > T(0)) || !std::isfinite(gravity)) value_error("gravity must be finite and > 0 (m/s^2)");
             StackSchedule sch;
             raise_if(validate(st, static_cast<double>(dt), 1e9 * static_cast<double>(dt), 1, &sch));
             if (sch.imu_every == 0) value_error("FlightStack.imu.rate must be > 0 for Sensors (the IMU is sampled)");
             PySensors p;
             p.models = SensorModels<T>(st, sch, static_cast<double>(dt));
             p.plant = to_enum("plant", plant, plant_names);
             p.gravity = gravity;
             return p;
           }),
           py::arg("stack"), py::arg("dt") = 1e-4, py::arg("plant") = "paper", py::arg("gravity") = 9.81)
      .def("start", [](PySensors& p, py::handle x) { p.models.start(to_vec<12>("state", x), p.plant); }, py::arg("state"),
           "Tick 0: the state the first IMU sample averages from.")
      .def("imu", [](PySensors& p, long long tick, py::handle x) {
             if (tick < 1) value_error("tick must be >= 1 (tick 0 is start())");
             const ImuSample<T> smp = p.models.imu(tick, to_vec<12>("state", x), p.plant, static_cast<double>(p.gravity));
             return py::make_tuple(to_array<3>(smp.gyro), to_array<3>(smp.accel));
           }, py::arg("tick"), py::arg("state"), "IMU sample `tick` at the true 12-state: (gyro rad/s, specific force m/s^2).")
      .def("position", [](const PySensors& p, long long tick, py::handle x) {
             const PositionSample<T> smp = p.models.position(tick, to_vec<12>("state", x));
             py::dict d;
             d["position"] = to_array<3>(smp.position), d["velocity"] = to_array<3>(smp.velocity);
             d["quaternion"] = to_array<4>(smp.attitude);
             return d;
           }, py::arg("tick"), py::arg("state"), "The position source's sample taken at IMU tick `tick` (noise of that tick).")
      .def("initial_estimate", [](const PySensors& p, py::handle x) {
             Vec3<double> pos, vel;
             Vec4<double> q;
             p.models.initial_estimate(to_vec<12>("state", x), pos, vel, q);
             py::dict d;
             d["position"] = to_array<3>(pos), d["velocity"] = to_array<3>(vel), d["quaternion"] = to_array<4>(q);
             return d;
           }, py::arg("state"), "The estimator's start simulate() uses: the true pose with an error drawn from its initial sigma.")
      .def_property_readonly("gyro_bias", [](const PySensors& p) { return to_array<3>(p.models.gyro_bias()); }, "rad/s, now")
      .def_property_readonly("accel_bias", [](const PySensors& p) { return to_array<3>(p.models.accel_bias()); }, "m/s^2, now");

  py::class_<PyStateEstimator>(m, "StateEstimator",
                               "The error-state Kalman filter of docs/theory.md#kalman-filter on its own: feed it IMU samples with imu()\n"
                               "and position samples with fuse(); present() is the estimate now, horizon the filter's state\n"
                               "latency IMU periods back, where measurements are fused at the instant they were taken.")
      .def(py::init([](const FlightStack<T>& st, py::handle position, py::handle velocity, py::handle quaternion, T gravity) {
             if (!(gravity > T(0)) || !std::isfinite(gravity)) value_error("gravity must be finite and > 0 (m/s^2)");
             FlightStack<T> s = st;
             s.estimator.kind = EstimatorKind::eskf;
             raise_if(validate(s, 0.0, 0.0, 1));
             const T period = T(1) / s.imu.rate;
             const long long lat = detail::steps_of_time(s.position_sensor.latency, static_cast<double>(period));
             if (lat < 0 || lat > kMaxLatencyTicks)
               value_error("FlightStack.position_sensor.latency must be a whole number of IMU periods (" + std::to_string(period) +
                           " s), at most " + std::to_string(kMaxLatencyTicks) + " of them");
             const Vec4<T> q = to_vec<4>("quaternion", quaternion);
             if (!(std::abs(q.norm() - T(1)) <= T(1e-6))) value_error("quaternion must be of unit norm (w, x, y, z)");
             PyStateEstimator e;
             e.stack = s;
             e.filter.reset(s.estimator, s.imu, s.position_sensor, period, static_cast<int>(lat), to_vec<3>("position", position),
                            to_vec<3>("velocity", velocity), q, gravity, s.estimator.max_refused_time * s.position_sensor.rate);
             return e;
           }),
           py::arg("stack"), py::arg("position") = to_array<3>(Vec3<T>::Zero()), py::arg("velocity") = to_array<3>(Vec3<T>::Zero()),
           py::arg("quaternion") = to_array<4>(Vec4<T>(1, 0, 0, 0)), py::arg("gravity") = 9.81,
           "A filter for `stack`'s IMU and position sensor, starting at this pose (its initial sigmas are the stack's).")
      .def("imu", [](PyStateEstimator& e, py::handle gyro, py::handle accel) {
             ImuSample<T> smp;
             smp.gyro = to_vec<3>("gyro", gyro), smp.accel = to_vec<3>("accel", accel);
             e.filter.push(++e.tick, smp);
             return e.tick;
           }, py::arg("gyro"), py::arg("accel"),
           "The next IMU sample: mean body rate (rad/s) and specific force (m/s^2, body axes) over the period\n"
           "that ends now. Returns its tick.")
      .def("fuse", [](PyStateEstimator& e, py::handle position, py::handle velocity, py::handle quaternion) {
             if (e.filter.horizon() != e.tick - e.filter.latency())
               value_error("fuse: a measurement can be fused only once latency IMU periods have passed since the first tick");
             PositionSample<T> smp;
             smp.tick = e.filter.horizon();
             smp.position = to_vec<3>("position", position);
             if (!velocity.is_none()) smp.velocity = to_vec<3>("velocity", velocity);
             else if (e.stack.position_sensor.kind == PositionSource::gnss) value_error("fuse: a GNSS sample needs its velocity");
             if (!quaternion.is_none()) smp.attitude = to_vec<4>("quaternion", quaternion);
             else if (e.stack.position_sensor.attitude) value_error("fuse: this motion capture reports the attitude: give its quaternion");
             e.filter.fuse(smp);
             if (!e.filter.covariance_finite()) value_error("fuse: the covariance is no longer finite");
             return e.filter.last_nis();
           }, py::arg("position"), py::arg("velocity") = py::none(), py::arg("quaternion") = py::none(),
           "Fuses the position sample taken latency IMU periods ago (the filter's horizon). Returns its NIS\n"
           "(a sample beyond stack.estimator.gate is refused).")
      .def("present", [](const PyStateEstimator& e) {
             Vec3<T> p, v, w;
             Vec4<T> q;
             e.filter.present(p, v, q, w);
             py::dict d;
             d["position"] = to_array<3>(p), d["velocity"] = to_array<3>(v), d["quaternion"] = to_array<4>(q);
             d["body_rate"] = to_array<3>(w), d["tick"] = e.tick;
             return d;
           }, "The estimate at the newest tick: the horizon predicted through the buffered IMU samples.")
      .def_property_readonly("horizon", [](const PyStateEstimator& e) {
             const ErrorStateKalmanFilter<T>& f = e.filter;
             py::dict d;
             d["position"] = to_array<3>(f.position()), d["velocity"] = to_array<3>(f.velocity());
             d["quaternion"] = to_array<4>(f.attitude()), d["gyro_bias"] = to_array<3>(f.gyro_bias());
             d["accel_bias"] = to_array<3>(f.accel_bias()), d["tick"] = f.horizon();
             py::array_t<T> P({15, 15});
             for (int i = 0; i < 15; ++i)
               for (int j = 0; j < 15; ++j) P.mutable_at(i, j) = f.covariance()(i, j);
             d["covariance"] = P;
             return d;
           }, "The filter's state at its horizon with the error covariance (15 x 15: dp, dv, dtheta, db_g, db_a).")
      .def_property_readonly("refused_too_long", [](const PyStateEstimator& e) { return bool(e.filter.refused_too_long()); },
                             "Measurements were refused for longer than stack.estimator.max_refused_time.");
}

}  // namespace quadsmc_py
