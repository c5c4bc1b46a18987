// The flight loop's parts of docs/theory.md#flight-loop: the loop rates and the computation delay, the
// sensors (a 3-axis gyroscope and accelerometer, a motion-capture or GNSS position source), the
// estimator's settings, presets of whole stacks named after the parts they come from, and the
// sensor models that turn the true state of either plant into samples.
#pragma once

#include <array>
#include <cstdint>
#include <cstdio>

#include "noise.hpp"
#include "parameters.hpp"
#include "plant.hpp"
#include "rotation.hpp"

namespace quadsmc {

/// A 3-axis MEMS IMU, in its datasheet's quantities (docs/theory.md#sensors). Rate 0: no IMU.
template <class T> struct ImuParams {
  T rate = T(0);                                           // Hz, output data rate
  T gyro_noise_density = T(0);                             // rad/s/√Hz, rate noise density
  T gyro_bias_random_walk = T(0);                          // rad/s/√s (rad/s²/√Hz)
  T gyro_turn_on_bias = T(0);                              // rad/s, σ of the zero-rate offset at power-on
  T gyro_range = std::numeric_limits<T>::infinity();       // rad/s, full scale: samples clip there
  T accel_noise_density = T(0);                            // m/s²/√Hz
  T accel_bias_random_walk = T(0);                         // m/s²/√s (m/s³/√Hz)
  T accel_turn_on_bias = T(0);                             // m/s², σ of the zero-g offset at power-on
  T accel_range = std::numeric_limits<T>::infinity();      // m/s², full scale

  static constexpr std::array<Setting<ImuParams, T>, 9> settings() {
    return {{{"rate", &ImuParams::rate, intervals::nonnegative, "Hz", "output data rate (0: no IMU)", true},
             {"gyro_noise_density", &ImuParams::gyro_noise_density, intervals::nonnegative, "rad/(s.Hz0.5)", "gyro noise density"},
             {"gyro_bias_random_walk", &ImuParams::gyro_bias_random_walk, intervals::nonnegative, "rad/s/s0.5", "gyro bias random walk"},
             {"gyro_turn_on_bias", &ImuParams::gyro_turn_on_bias, intervals::nonnegative, "rad/s",
              "sigma of the gyro's zero-rate offset at power-on"},
             {"gyro_range", &ImuParams::gyro_range, intervals::positive_or_inf, "rad/s", "gyro full scale: samples clip there (inf: none)"},
             {"accel_noise_density", &ImuParams::accel_noise_density, intervals::nonnegative, "m/(s2.Hz0.5)",
              "accelerometer noise density"},
             {"accel_bias_random_walk", &ImuParams::accel_bias_random_walk, intervals::nonnegative, "m/s2/s0.5",
              "accelerometer bias random walk"},
             {"accel_turn_on_bias", &ImuParams::accel_turn_on_bias, intervals::nonnegative, "m/s2",
              "sigma of the accelerometer's zero-g offset at power-on"},
             {"accel_range", &ImuParams::accel_range, intervals::positive_or_inf, "m/s2", "accelerometer full scale (inf: none)"}}};
  }
};

enum class PositionSource { none, motion_capture, gnss };

inline const char* to_string(PositionSource s) {
  return s == PositionSource::none ? "none" : (s == PositionSource::motion_capture ? "motion_capture" : "gnss");
}

/// The absolute position source the estimator corrects the IMU with (docs/theory.md#sensors).
template <class T> struct PositionSensorParams {
  PositionSource kind = PositionSource::none;
  T rate = T(0);               // Hz
  T latency = T(0);            // s, from the instant measured to the instant the estimator has it
  T position_noise = T(0);     // m, σ per axis (white)
  T velocity_noise = T(0);     // m/s, σ per axis; GNSS only
  T attitude_noise = T(0);     // rad, σ per axis; motion capture with `attitude` only
  bool attitude = false;       // motion capture also reports the attitude

  static constexpr std::array<Setting<PositionSensorParams, T>, 5> settings() {
    return {{{"rate", &PositionSensorParams::rate, intervals::nonnegative, "Hz", "position source rate"},
             {"latency", &PositionSensorParams::latency, intervals::nonnegative, "s", "from measurement to the estimator", true},
             {"position_noise", &PositionSensorParams::position_noise, intervals::nonnegative, "m", "position noise sigma per axis"},
             {"velocity_noise", &PositionSensorParams::velocity_noise, intervals::nonnegative, "m/s", "velocity noise sigma per axis (GNSS)"},
             {"attitude_noise", &PositionSensorParams::attitude_noise, intervals::nonnegative, "rad",
              "attitude noise sigma per axis (motion capture with attitude)"}}};
  }
};

enum class EstimatorKind { truth, eskf };

inline const char* to_string(EstimatorKind e) { return e == EstimatorKind::truth ? "truth" : "eskf"; }

/// What the controllers are fed (docs/theory.md#kalman-filter): the true state (today's loop) or the
/// error-state Kalman filter's estimate from the IMU and the position source.
template <class T> struct EstimatorParams {
  EstimatorKind kind = EstimatorKind::truth;
  T initial_position_sigma = T(0.01);   // m, σ of the initial position error
  T initial_velocity_sigma = T(0.01);   // m/s
  T initial_attitude_sigma = T(0.01);   // rad
  T gate = T(16.27);                    // NIS beyond which a measurement is refused (χ²₃ 99.9 %)
  T max_refused_time = T(1);            // s of refused measurements in a row before the run stops

  static constexpr std::array<Setting<EstimatorParams, T>, 5> settings() {
    return {{{"initial_position_sigma", &EstimatorParams::initial_position_sigma, intervals::positive, "m", "initial position sigma"},
             {"initial_velocity_sigma", &EstimatorParams::initial_velocity_sigma, intervals::positive, "m/s", "initial velocity sigma"},
             {"initial_attitude_sigma", &EstimatorParams::initial_attitude_sigma, intervals::positive, "rad", "initial attitude sigma"},
             {"gate", &EstimatorParams::gate, intervals::positive, "1",
              "NIS beyond which a measurement is refused (16.27: chi2(3) 99.9 %)"},
             {"max_refused_time", &EstimatorParams::max_refused_time, intervals::positive, "s",
              "refused measurements in a row before the run stops"}}};
  }
};

/// A whole flight stack: loop rates, delay, sensors and estimator (docs/theory.md#flight-loop).
/// All rates 0 and the true state: today's loop (the controller every control_every-th step).
template <class T> struct FlightStack {
  T position_rate = T(0);       // Hz, position loop; 0: every control_every-th plant step
  T attitude_rate = T(0);       // Hz, attitude loop; 0: every control_every-th plant step
  T computation_delay = T(0);   // s, from a control update's sample to its command reaching the motors
  ImuParams<T> imu;
  PositionSensorParams<T> position_sensor;
  EstimatorParams<T> estimator;
  std::uint64_t seed = 0;       // of every sensor's noise (counter-based, docs/theory.md#disturbances)

  bool ideal_loop() const { return position_rate == T(0) && attitude_rate == T(0) && computation_delay == T(0); }
  bool estimated() const { return estimator.kind == EstimatorKind::eskf; }
};

/// Capacities of the estimator's delay line and of the measurements in flight: a latency is at
/// most kMaxLatencyTicks IMU periods and kMaxInFlight position samples.
constexpr int kMaxLatencyTicks = 255;
constexpr int kMaxInFlight = 32;

/// The schedule of a stack on a plant step dt, all in plant steps or IMU ticks.
struct StackSchedule {
  long long position_every = 1, attitude_every = 1;  // plant steps between loop updates
  long long delay_steps = 0;                           // plant steps from a sample to its command
  long long imu_every = 0;                             // plant steps between IMU samples (0: no IMU)
  long long source_every_ticks = 0;                    // IMU ticks between position samples
  int latency_ticks = 0;                               // IMU ticks of the position source's latency
};

namespace detail {
/// n with rate · n · dt = 1 to 1e-6, or 0 when there is none.
template <class T> long long steps_of_rate(T rate, double dt) {
  const double n = 1.0 / (static_cast<double>(rate) * dt);
  const double r = std::round(n);
  return (r >= 1 && std::abs(n - r) <= 1e-6 * r) ? static_cast<long long>(r) : 0;
}
template <class T> long long steps_of_time(T time, double dt) {
  const double n = static_cast<double>(time) / dt;
  const double r = std::round(n);
  return std::abs(n - r) <= 1e-6 * (r > 1 ? r : 1) ? static_cast<long long>(r) : -1;
}
}  // namespace detail

/// Validates a stack for a run of `duration` s on plant step dt, with `control_every` as the
/// rate of a loop left at 0, and computes its schedule. Every message names the key and its range.
/// dt = 0 checks only what does not depend on the run (a stack on its own, before a scenario).
template <class T>
Check validate(const FlightStack<T>& s, double dt, double duration, int control_every, StackSchedule* out = nullptr,
               const char* prefix = "stack") {
  using detail::Name;
  Check c;
  const bool run = dt > 0;
  if (!run) dt = 1e-300, duration = std::numeric_limits<double>::infinity();
  StackSchedule sch;
  char range[120];  // with a 96-character name, the message fits Check::message
  const double max_rate = 1.0 / dt;
  std::snprintf(range, sizeof(range), "0 or a rate whose period is a whole number of plant steps dt = %g s (at most %g Hz)", dt, max_rate);
  const auto loop_rate = [&](const char* key, T rate, long long& every) {
    if (!c) return;
    if (!detail::finite(rate) || rate < T(0)) return c.fail(Name(prefix, key), range, static_cast<double>(rate));
    if (rate == T(0) || !run) { every = control_every; return; }
    every = detail::steps_of_rate(rate, dt);
    if (every == 0) c.fail(Name(prefix, key), range, static_cast<double>(rate));
  };
  loop_rate("position_rate", s.position_rate, sch.position_every);
  loop_rate("attitude_rate", s.attitude_rate, sch.attitude_every);
  if (c && run && sch.position_every % sch.attitude_every != 0)
    c.fail(Name(prefix, "position_rate"), "a whole fraction of attitude_rate (the position loop updates on attitude updates)",
           static_cast<double>(s.position_rate));
  if (c) {
    std::snprintf(range, sizeof(range), "a whole number of plant steps dt = %g s, >= 0 and below the run's duration %g s", dt, duration);
    const long long d = run ? detail::steps_of_time(s.computation_delay, dt) : 0;
    if (!detail::finite(s.computation_delay) || s.computation_delay < T(0) || (run && d < 0) ||
        static_cast<double>(s.computation_delay) >= duration)
      c.fail(Name(prefix, "computation_delay"), range, static_cast<double>(s.computation_delay));
    else if (run && d > 64 * sch.attitude_every)
      c.fail(Name(prefix, "computation_delay"), "at most 64 attitude periods", static_cast<double>(s.computation_delay));
    sch.delay_steps = d;
  }
  const ImuParams<T>& imu = s.imu;
  if (c) check_settings(c, imu, detail::Name(prefix, "imu").text);
  if (c && (!detail::finite(imu.rate) || imu.rate < T(0))) c.fail(Name(prefix, "imu.rate"), "finite and >= 0 (0: no IMU)", static_cast<double>(imu.rate));
  std::snprintf(range, sizeof(range), "0 (no IMU) or a rate whose period is a whole number of plant steps dt = %g s", dt);
  if (c && run && imu.rate > T(0) && (sch.imu_every = detail::steps_of_rate(imu.rate, dt)) == 0)
    c.fail(Name(prefix, "imu.rate"), range, static_cast<double>(imu.rate));
  const PositionSensorParams<T>& ps = s.position_sensor;
  if (c) check_settings(c, ps, detail::Name(prefix, "position_sensor").text);
  if (c && (!detail::finite(ps.latency) || ps.latency < T(0) || static_cast<double>(ps.latency) >= duration)) {
    std::snprintf(range, sizeof(range), "finite, >= 0 and below the run's duration %g s", duration);
    c.fail(Name(prefix, "position_sensor.latency"), range, static_cast<double>(ps.latency));
  }
  const EstimatorParams<T>& e = s.estimator;
  if (c) check_settings(c, e, detail::Name(prefix, "estimator").text);
  if (c && e.kind == EstimatorKind::eskf) {
    if (!(imu.rate > T(0))) c.fail_text("stack.estimator 'eskf' needs an IMU: set stack.imu.rate > 0 (the IMU is its process input)");
    else if (ps.kind == PositionSource::none)
      c.fail_text("stack.estimator 'eskf' needs a position source: set stack.position_sensor.kind to 'motion_capture' or 'gnss'");
    else if (!(ps.position_noise > T(0)))
      c.fail(Name(prefix, "position_sensor.position_noise"), "> 0 for the estimator (a measurement without noise has no covariance)",
             static_cast<double>(ps.position_noise));
    else if (ps.kind == PositionSource::gnss && !(ps.velocity_noise > T(0)))
      c.fail(Name(prefix, "position_sensor.velocity_noise"), "> 0 for a GNSS source", static_cast<double>(ps.velocity_noise));
    else if (ps.kind == PositionSource::motion_capture && ps.attitude && !(ps.attitude_noise > T(0)))
      c.fail(Name(prefix, "position_sensor.attitude_noise"), "> 0 when the motion capture reports the attitude",
             static_cast<double>(ps.attitude_noise));
    else if (!(imu.gyro_noise_density > T(0)) || !(imu.accel_noise_density > T(0)))
      c.fail_text("stack.imu.gyro_noise_density and accel_noise_density must be > 0 for the estimator (its process noise)");
  }
  if (c && run && ps.kind != PositionSource::none && sch.imu_every > 0) {
    const double imu_period = double(sch.imu_every) * dt;
    std::snprintf(range, sizeof(range), "a rate whose period is a whole number of IMU periods (%g s)", imu_period);
    const long long every = detail::steps_of_rate(ps.rate, imu_period);
    if (!(ps.rate > T(0)) || every == 0) c.fail(Name(prefix, "position_sensor.rate"), range, static_cast<double>(ps.rate));
    sch.source_every_ticks = every;
    const long long lat = detail::steps_of_time(ps.latency, imu_period);
    std::snprintf(range, sizeof(range), "a whole number of IMU periods (%g s), at most %d of them and %d position periods", imu_period,
                  kMaxLatencyTicks, kMaxInFlight - 1);
    if (c && (lat < 0 || lat > kMaxLatencyTicks || (every > 0 && lat / every >= kMaxInFlight - 1)))
      c.fail(Name(prefix, "position_sensor.latency"), range, static_cast<double>(ps.latency));
    sch.latency_ticks = static_cast<int>(lat);
  }
  if (c && run && s.estimated() && sch.attitude_every % sch.imu_every != 0 && sch.imu_every % sch.attitude_every != 0)
    c.fail(Name(prefix, "attitude_rate"), "a whole multiple or fraction of imu.rate", static_cast<double>(s.attitude_rate));
  if (out) *out = sch;
  return c;
}

/// Presets of whole stacks (docs/theory.md#stacks). Numbers are typical datasheet values of the
/// named parts; where a datasheet gives no figure (bias random walks), the value is ours and said so.
template <class T> struct Stacks {
  /// Today's loop: both loops every control_every-th plant step, on the true state, no delay.
  static FlightStack<T> ideal() { return FlightStack<T>{}; }

  /// Bosch BMI088 as on the Crazyflie 2.1, at the firmware's 1 kHz main loop.
  static ImuParams<T> bmi088() {
    ImuParams<T> i;
    const T deg = T(3.14159265358979323846 / 180), g = T(9.80665);
    i.rate = T(1000);
    i.gyro_noise_density = T(0.014) * deg;     // 0.014 °/s/√Hz
    i.gyro_turn_on_bias = T(1) * deg;          // zero-rate offset ±1 °/s
    i.gyro_range = T(2000) * deg;              // ±2000 °/s
    i.gyro_bias_random_walk = T(1e-4);         // ours: not on the datasheet
    i.accel_noise_density = T(175e-6) * g;     // 175 µg/√Hz
    i.accel_turn_on_bias = T(0.02) * g;        // zero-g offset ±20 mg
    i.accel_range = T(24) * g;                 // ±24 g
    i.accel_bias_random_walk = T(1e-3);        // ours
    return i;
  }
  /// TDK InvenSense ICM-42688-P, the IMU of Pixhawk 6-class autopilots, at 1 kHz.
  static ImuParams<T> icm42688p() {
    ImuParams<T> i;
    const T deg = T(3.14159265358979323846 / 180), g = T(9.80665);
    i.rate = T(1000);
    i.gyro_noise_density = T(0.0028) * deg;    // 0.0028 °/s/√Hz
    i.gyro_turn_on_bias = T(0.5) * deg;        // ±0.5 °/s
    i.gyro_range = T(2000) * deg;
    i.gyro_bias_random_walk = T(5e-5);         // ours
    i.accel_noise_density = T(70e-6) * g;      // 70 µg/√Hz
    i.accel_turn_on_bias = T(0.02) * g;        // ±20 mg
    i.accel_range = T(16) * g;                 // ±16 g
    i.accel_bias_random_walk = T(5e-4);        // ours
    return i;
  }
  /// Marker-based motion capture as flown with the Crazyflie: 100 Hz position, 0.5 mm, 10 ms.
  static PositionSensorParams<T> motion_capture() {
    PositionSensorParams<T> p;
    p.kind = PositionSource::motion_capture;
    p.rate = T(100), p.latency = T(0.01), p.position_noise = T(5e-4), p.attitude_noise = T(0.005);
    return p;
  }
  /// A u-blox M8N-class GNSS receiver: 10 Hz, 2.5 m CEP horizontal (σ ≈ 2.1 m per axis, taken for
  /// all three), 0.05 m/s velocity, about 100 ms from measurement to the autopilot.
  static PositionSensorParams<T> gnss() {
    PositionSensorParams<T> p;
    p.kind = PositionSource::gnss;
    p.rate = T(10), p.latency = T(0.1), p.position_noise = T(2.1), p.velocity_noise = T(0.05);
    return p;
  }
  /// A u-blox ZED-F9P-class receiver with an RTK fix: 20 Hz, 1 cm, 0.05 m/s, 50 ms.
  static PositionSensorParams<T> gnss_rtk() {
    PositionSensorParams<T> p;
    p.kind = PositionSource::gnss;
    p.rate = T(20), p.latency = T(0.05), p.position_noise = T(0.01), p.velocity_noise = T(0.05);
    return p;
  }
  /// The Crazyflie 2.1's loop: attitude at 500 Hz and position at 100 Hz (the firmware's rates),
  /// a BMI088, motion capture, the error-state filter.
  static FlightStack<T> crazyflie() {
    FlightStack<T> s;
    s.attitude_rate = T(500), s.position_rate = T(100), s.computation_delay = T(0.001);
    s.imu = bmi088(), s.position_sensor = motion_capture(), s.estimator.kind = EstimatorKind::eskf;
    return s;
  }
  /// A PX4-like loop: attitude at 250 Hz, position at 50 Hz, an ICM-42688-P and GNSS.
  static FlightStack<T> px4() {
    FlightStack<T> s;
    s.attitude_rate = T(250), s.position_rate = T(50), s.computation_delay = T(0.001);
    s.imu = icm42688p(), s.position_sensor = gnss(), s.estimator.kind = EstimatorKind::eskf;
    s.estimator.initial_position_sigma = T(2), s.estimator.initial_velocity_sigma = T(0.1);
    return s;
  }
  /// The same with an RTK fix.
  static FlightStack<T> px4_rtk() {
    FlightStack<T> s = px4();
    s.position_sensor = gnss_rtk();
    s.estimator.initial_position_sigma = T(0.02);
    return s;
  }
};

/// One IMU sample: the mean body rate (rad/s) and specific force (m/s², body axes) over the
/// IMU period that ends at its tick (docs/theory.md#sensors).
template <class T> struct ImuSample {
  Vec3<T> gyro = Vec3<T>::Zero(), accel = Vec3<T>::Zero();
};

/// One sample of the position source, taken at IMU tick `tick`.
template <class T> struct PositionSample {
  long long tick = 0;
  Vec3<T> position = Vec3<T>::Zero(), velocity = Vec3<T>::Zero();
  Vec4<T> attitude = Vec4<T>(T(1), T(0), T(0), T(0));
};

/// The true body rate and attitude of a state of either plant (docs/theory.md#frames).
template <class T> Vec3<T> true_body_rate(const Vec12<T>& x, PlantModel plant) {
  const Vec3<T> r = x.template segment<3>(9);
  return plant == PlantModel::rigid_body ? r : body_rates(x[idx::phi], x[idx::theta], r);
}

/// The sensors of one vehicle: turn-on biases drawn once, bias random walks, white noise, full
/// scale, all from counter-based noise (stream per sensor axis, counter per sample), so every
/// engine draws the same samples. Plain data, double or float.
template <class S> class SensorModels {
 public:
  SensorModels() = default;
  SensorModels(const FlightStack<S>& stack, const StackSchedule& sch, double dt) : stack_(stack), sch_(sch) {
    h_ = double(sch.imu_every) * dt;
    const ImuParams<S>& i = stack.imu;
    for (int a = 0; a < 3; ++a) {
      gyro_bias_[a] = double(i.gyro_turn_on_bias) * draw(kGyroTurnOn + a, 0);
      accel_bias_[a] = double(i.accel_turn_on_bias) * draw(kAccelTurnOn + a, 0);
    }
  }

  /// The first tick (t = 0): what the next sample averages from.
  void start(const Vec12<S>& x, PlantModel plant) { remember(x, plant); }

  /// IMU sample `tick` (≥ 1) at the true state x: the trapezoidal mean of the body rate and the
  /// specific force from the velocity change over the period, with the mean of the two attitudes.
  ImuSample<S> imu(long long tick, const Vec12<S>& x, PlantModel plant, double gravity) {
    const ImuParams<S>& i = stack_.imu;
    const Vec3<double> w = true_body_rate(x, plant).template cast<double>();
    const rot::Mat3<double> R = rot::matrix(rot::from_euler<double>(x[idx::phi], x[idx::theta], x[idx::psi]));
    const Vec3<double> v = x.template segment<3>(6).template cast<double>();
    Vec3<double> f = (v - v_prev_) / h_;
    f[2] += gravity;
    const Vec3<double> f_body = T_half(R) * f;
    const double gw = double(i.gyro_noise_density) / std::sqrt(h_), aw = double(i.accel_noise_density) / std::sqrt(h_);
    ImuSample<S> s;
    for (int a = 0; a < 3; ++a) {
      const double g = 0.5 * (w[a] + w_prev_[a]) + gyro_bias_[a] + gw * draw(kGyroWhite + a, tick);
      const double acc = f_body[a] + accel_bias_[a] + aw * draw(kAccelWhite + a, tick);
      s.gyro[a] = S(clip(g, double(i.gyro_range)));
      s.accel[a] = S(clip(acc, double(i.accel_range)));
      // the biases walk on after the sample (the sample used the bias over its period)
      gyro_bias_[a] += double(i.gyro_bias_random_walk) * std::sqrt(h_) * draw(kGyroWalk + a, tick);
      accel_bias_[a] += double(i.accel_bias_random_walk) * std::sqrt(h_) * draw(kAccelWalk + a, tick);
    }
    R_prev_ = R;
    w_prev_ = w;
    v_prev_ = v;
    return s;
  }

  /// Position sample taken at IMU tick `tick` from the true state x.
  PositionSample<S> position(long long tick, const Vec12<S>& x) const {
    const PositionSensorParams<S>& p = stack_.position_sensor;
    PositionSample<S> m;
    m.tick = tick;
    const unsigned long long n = static_cast<unsigned long long>(tick);
    for (int a = 0; a < 3; ++a) {
      m.position[a] = S(double(x[a]) + double(p.position_noise) * draw(kPosition + a, n));
      m.velocity[a] = S(double(x[6 + a]) + double(p.velocity_noise) * draw(kVelocity + a, n));
    }
    const Vec4<double> q = rot::from_euler<double>(x[idx::phi], x[idx::theta], x[idx::psi]);
    const Vec3<double> e(double(p.attitude_noise) * draw(kAttitude, n), double(p.attitude_noise) * draw(kAttitude + 1, n),
                         double(p.attitude_noise) * draw(kAttitude + 2, n));
    m.attitude = rot::multiply(q, rot::exp(e)).template cast<S>();
    return m;
  }

  /// The estimator's initial pose and velocity: the true ones with an error drawn from the
  /// stack's initial σ (docs/theory.md#kalman-filter), so that its initial covariance tells the truth.
  void initial_estimate(const Vec12<S>& x, Vec3<double>& p, Vec3<double>& v, Vec4<double>& q) const {
    const EstimatorParams<S>& e = stack_.estimator;
    Vec3<double> dth;
    for (int a = 0; a < 3; ++a) {
      p[a] = double(x[a]) + double(e.initial_position_sigma) * draw(kInitial + a, 0);
      v[a] = double(x[6 + a]) + double(e.initial_velocity_sigma) * draw(kInitial + 3 + a, 0);
      dth[a] = double(e.initial_attitude_sigma) * draw(kInitial + 6 + a, 0);
    }
    q = rot::multiply(rot::from_euler<double>(x[idx::phi], x[idx::theta], x[idx::psi]), rot::exp(dth));
  }

  /// The IMU's biases now (what the estimator should find), gyro then accelerometer.
  Vec3<double> gyro_bias() const { return Vec3<double>(gyro_bias_[0], gyro_bias_[1], gyro_bias_[2]); }
  Vec3<double> accel_bias() const { return Vec3<double>(accel_bias_[0], accel_bias_[1], accel_bias_[2]); }

 private:
  // noise streams of the stack's seed: one per sensor axis
  static constexpr std::uint64_t kGyroWhite = 0x100, kGyroWalk = 0x110, kGyroTurnOn = 0x120, kAccelWhite = 0x200,
                                 kAccelWalk = 0x210, kAccelTurnOn = 0x220, kPosition = 0x300, kVelocity = 0x310, kAttitude = 0x320,
                                 kInitial = 0x400;
  double draw(std::uint64_t stream, unsigned long long k) const { return gaussian_sample(stack_.seed, stream, k); }
  static double clip(double v, double range) { return v > range ? range : (v < -range ? -range : v); }
  /// ½ (R_prev + R)ᵀ: inertial to body over the period.
  rot::Mat3<double> T_half(const rot::Mat3<double>& R) const { return 0.5 * (R_prev_ + R).transpose(); }
  void remember(const Vec12<S>& x, PlantModel plant) {
    w_prev_ = true_body_rate(x, plant).template cast<double>();
    R_prev_ = rot::matrix(rot::from_euler<double>(x[idx::phi], x[idx::theta], x[idx::psi]));
    v_prev_ = x.template segment<3>(6).template cast<double>();
  }

  FlightStack<S> stack_;
  StackSchedule sch_;
  double h_ = 1e-3;
  double gyro_bias_[3] = {0, 0, 0}, accel_bias_[3] = {0, 0, 0};
  Vec3<double> w_prev_ = Vec3<double>::Zero(), v_prev_ = Vec3<double>::Zero();
  rot::Mat3<double> R_prev_ = rot::Mat3<double>::Identity();
};

}  // namespace quadsmc
