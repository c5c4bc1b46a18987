// The C API of quadsmc_c.h: conversions between the C structs and the C++ ones, nothing else.
// Every formula is the C++ headers' (controller.hpp, laws.hpp, flight_adapter.hpp).
#include <quadsmc/quadsmc_c.h>

#include <quadsmc/controller.hpp>
#include <quadsmc/defaults.hpp>
#include <quadsmc/estimator.hpp>
#include <quadsmc/flight_adapter.hpp>

#include <cmath>
#include <cstdio>
#include <array>
#include <cstring>
#include <memory>
#include <new>

using namespace quadsmc;
using F = float;

struct quadsmc_controller {
  Controller<F> controller;
  F max_pitch;
  // what the last position update left for the attitude loop (docs/theory.md#loop-rates): the
  // thrust, the desired attitude and the reference
  F held_thrust;
  Vec3<F> held_attitude;
  ReferenceSample<F> held_reference;
  bool has_position;
};

static_assert(sizeof(quadsmc_controller) <= QUADSMC_STORAGE_BYTES, "QUADSMC_STORAGE_BYTES is too small");

struct quadsmc_estimator {
  ErrorStateKalmanFilter<F> filter;
  PositionSource source;
  bool attitude;
  long long tick;
};

// the filter holds fixed-size vectors Eigen may align beyond a double: it is placed at the first
// suitably aligned byte of the storage, which has room for that offset
static_assert(sizeof(quadsmc_estimator) + alignof(quadsmc_estimator) <= QUADSMC_ESTIMATOR_STORAGE_BYTES,
              "QUADSMC_ESTIMATOR_STORAGE_BYTES is too small");
static_assert(alignof(quadsmc_controller) <= alignof(double), "quadsmc_storage is not aligned enough");

namespace {

void put(const Vec3<F>& v, float* out) {
  for (int i = 0; i < 3; ++i) out[i] = v[i];
}
Vec3<F> get(const float* in) { return Vec3<F>(in[0], in[1], in[2]); }

// The C structs' gain arrays, named, in the order of each law's one description (params(),
// parameters.hpp): the copies below walk the description, and a compile-time check fails the
// build when a C struct and its law's description disagree in names or order.
template <class C> struct CGain {
  const char* name;
  float (C::*member)[3];
};

constexpr bool same_text(const char* a, const char* b) { return *a == *b && (*a == '\0' || same_text(a + 1, b + 1)); }

template <class Law, class C, std::size_t N> constexpr bool matches(const std::array<CGain<C>, N>& gains) {
  constexpr auto described = Law::params();
  if (described.size() != N) return false;
  for (std::size_t k = 0; k < N; ++k)
    if (!same_text(described[k].name, gains[k].name)) return false;
  return true;
}

constexpr std::array<CGain<quadsmc_gftsmc>, 11> gftsmc_gains{{
    {"alpha", &quadsmc_gftsmc::alpha}, {"beta", &quadsmc_gftsmc::beta}, {"gamma1", &quadsmc_gftsmc::gamma1},
    {"gamma2", &quadsmc_gftsmc::gamma2}, {"k1", &quadsmc_gftsmc::k1}, {"k2", &quadsmc_gftsmc::k2},
    {"rho1", &quadsmc_gftsmc::rho1}, {"rho2", &quadsmc_gftsmc::rho2}, {"eta", &quadsmc_gftsmc::eta},
    {"phi", &quadsmc_gftsmc::phi}, {"eps", &quadsmc_gftsmc::eps}}};
constexpr std::array<CGain<quadsmc_ntsmc>, 6> ntsmc_gains{{
    {"beta", &quadsmc_ntsmc::beta}, {"p", &quadsmc_ntsmc::p}, {"q", &quadsmc_ntsmc::q}, {"k", &quadsmc_ntsmc::k},
    {"eta", &quadsmc_ntsmc::eta}, {"phi", &quadsmc_ntsmc::phi}}};
constexpr std::array<CGain<quadsmc_smc>, 4> smc_gains{{
    {"c", &quadsmc_smc::c}, {"k", &quadsmc_smc::k}, {"eta", &quadsmc_smc::eta}, {"phi", &quadsmc_smc::phi}}};
constexpr std::array<CGain<quadsmc_pid>, 4> pid_gains{{
    {"kp", &quadsmc_pid::kp}, {"ki", &quadsmc_pid::ki}, {"kd", &quadsmc_pid::kd}, {"i_max", &quadsmc_pid::i_max}}};
constexpr std::array<CGain<quadsmc_stsmc>, 3> stsmc_gains{{
    {"c", &quadsmc_stsmc::c}, {"k1", &quadsmc_stsmc::k1}, {"k2", &quadsmc_stsmc::k2}}};
constexpr std::array<CGain<quadsmc_mellinger>, 6> mellinger_gains{{
    {"kp", &quadsmc_mellinger::kp}, {"kd", &quadsmc_mellinger::kd}, {"ki", &quadsmc_mellinger::ki},
    {"i_max", &quadsmc_mellinger::i_max}, {"kdd", &quadsmc_mellinger::kdd}, {"limit", &quadsmc_mellinger::limit}}};
constexpr std::array<CGain<quadsmc_se3>, 2> se3_gains{{{"kp", &quadsmc_se3::kp}, {"kd", &quadsmc_se3::kd}}};
constexpr std::array<CGain<quadsmc_indi>, 5> indi_gains{{
    {"kp", &quadsmc_indi::kp}, {"kd", &quadsmc_indi::kd}, {"cutoff", &quadsmc_indi::cutoff}, {"lag", &quadsmc_indi::lag},
    {"rotor_feedback", &quadsmc_indi::rotor_feedback}}};
constexpr std::array<CGain<quadsmc_l1>, 5> l1_gains{{
    {"kp", &quadsmc_l1::kp}, {"kd", &quadsmc_l1::kd}, {"predictor", &quadsmc_l1::predictor}, {"cutoff", &quadsmc_l1::cutoff},
    {"lag", &quadsmc_l1::lag}}};
static_assert(matches<INDI<F>>(indi_gains), "quadsmc_indi's gains must be INDI's description, in its order");
static_assert(matches<L1<F>>(l1_gains), "quadsmc_l1's gains must be L1's description, in its order");
static_assert(int(LawKind::indi) == QUADSMC_INDI && int(LawKind::l1) == QUADSMC_L1, "the C law kinds are the library's LawKind values");
static_assert(matches<Mellinger<F>>(mellinger_gains), "quadsmc_mellinger's gains must be Mellinger's description, in its order");
static_assert(matches<SE3<F>>(se3_gains), "quadsmc_se3's gains must be SE3's description, in its order");
static_assert(int(LawKind::mellinger) == QUADSMC_MELLINGER && int(LawKind::se3) == QUADSMC_SE3 && int(LawKind::stsmc) == QUADSMC_STSMC,
              "the C law kinds are the library's LawKind values");
static_assert(matches<GFTSMC<F>>(gftsmc_gains), "quadsmc_gftsmc's gains must be GFTSMC's description, in its order");
static_assert(matches<NTSMC<F>>(ntsmc_gains), "quadsmc_ntsmc's gains must be NTSMC's description, in its order");
static_assert(matches<SMC<F>>(smc_gains), "quadsmc_smc's gains must be SMC's description, in its order");
static_assert(matches<PID<F>>(pid_gains), "quadsmc_pid's gains must be PID's description, in its order");
static_assert(matches<STSMC<F>>(stsmc_gains), "quadsmc_stsmc's gains must be STSMC's description, in its order");

template <class Law, class C, std::size_t N> void put_gains(const Law& law, C& c, const std::array<CGain<C>, N>& gains) {
  constexpr auto described = Law::params();
  for (std::size_t k = 0; k < N; ++k) put(law.*(described[k].member), c.*(gains[k].member));
}
template <class Law, class C, std::size_t N> void get_gains(const C& c, Law& law, const std::array<CGain<C>, N>& gains) {
  constexpr auto described = Law::params();
  for (std::size_t k = 0; k < N; ++k) law.*(described[k].member) = get(c.*(gains[k].member));
}

void to_c(const ChannelLaw<F>& law, quadsmc_law& c) {
  c.kind = static_cast<int>(law.kind);
  put_gains(law.gftsmc, c.gftsmc, gftsmc_gains);
  c.gftsmc.reaching = law.gftsmc.form == Reaching::paper ? QUADSMC_REACHING_PAPER : QUADSMC_REACHING_SATURATED;
  put_gains(law.ntsmc, c.ntsmc, ntsmc_gains);
  put_gains(law.smc, c.smc, smc_gains);
  put_gains(law.pid, c.pid, pid_gains);
  put_gains(law.stsmc, c.stsmc, stsmc_gains);
  put_gains(law.mellinger, c.mellinger, mellinger_gains);
  put_gains(law.se3, c.se3, se3_gains);
  put_gains(law.indi, c.indi, indi_gains);
  put_gains(law.l1, c.l1, l1_gains);
}

/// The law kinds the C API has (the composite law is not one); validation then refuses, with its
/// message, one that this build leaves out (QUADSMC_LAWS).
bool known_kind(int kind) { return (kind >= QUADSMC_GFTSMC && kind <= QUADSMC_STSMC) || (kind >= QUADSMC_MELLINGER && kind <= QUADSMC_L1); }

bool from_c(const quadsmc_law& c, ChannelLaw<F>& law) {
  if (!known_kind(c.kind)) return false;
  if (c.gftsmc.reaching != QUADSMC_REACHING_PAPER && c.gftsmc.reaching != QUADSMC_REACHING_SATURATED) return false;
  law.kind = static_cast<LawKind>(c.kind);
  get_gains(c.gftsmc, law.gftsmc, gftsmc_gains);
  law.gftsmc.form = c.gftsmc.reaching == QUADSMC_REACHING_PAPER ? Reaching::paper : Reaching::saturated;
  get_gains(c.ntsmc, law.ntsmc, ntsmc_gains);
  get_gains(c.smc, law.smc, smc_gains);
  get_gains(c.pid, law.pid, pid_gains);
  get_gains(c.stsmc, law.stsmc, stsmc_gains);
  get_gains(c.mellinger, law.mellinger, mellinger_gains);
  get_gains(c.se3, law.se3, se3_gains);
  get_gains(c.indi, law.indi, indi_gains);
  get_gains(c.l1, law.l1, l1_gains);
  return true;
}

void copy_text(char* out, size_t len, const char* text) {
  if (out && len > 0) std::snprintf(out, len, "%s", text);
}

/// A validation message with the library's name of a parameter replaced by the caller's: the
/// first of `renames` ({library prefix, C spelling}) that starts `message`, else the message as it is.
template <std::size_t N>
void copy_renamed(char* out, size_t len, const char* message, const char* const (&renames)[N][2]) {
  for (const auto& r : renames) {
    const std::size_t n = std::strlen(r[0]);
    if (std::strncmp(message, r[0], n) == 0) {
      if (out && len > 0) std::snprintf(out, len, "%s%s", r[1], message + n);
      return;
    }
  }
  copy_text(out, len, message);
}

/// The C++ configuration of a C one; false (with the reason in `error`) if it cannot be one.
bool build(const quadsmc_config* cfg, ControllerConfig<F>& c, QuadParams<F>& model, char* error, size_t error_len) {
  if (!from_c(cfg->position, c.position) || !from_c(cfg->attitude, c.attitude)) {
    copy_text(error, error_len, "position.kind or attitude.kind (or gftsmc.reaching) is not one of the enumerated values");
    return false;
  }
  const quadsmc_vehicle& v = cfg->vehicle;
  model.mass = v.mass; model.gravity = v.gravity; model.arm_length = v.arm_length; model.Ixx = v.Ixx; model.Iyy = v.Iyy;
  model.Izz = v.Izz; model.rotor_inertia = v.rotor_inertia; model.thrust_coeff = v.thrust_coeff; model.drag_coeff = v.drag_coeff;
  if (v.layout != 0 && v.layout != 1) {
    copy_text(error, error_len, "vehicle.layout must be 0 (plus) or 1 (x)");
    return false;
  }
  model.layout = v.layout == 0 ? RotorLayout::plus : RotorLayout::x;
  c.thrust_floor = cfg->thrust_floor; c.max_tilt = cfg->max_tilt; c.max_thrust = cfg->max_thrust;
  c.command_filter = cfg->command_filter != 0; c.filter_natural_freq = cfg->filter_natural_freq;
  c.filter_damping = cfg->filter_damping; c.pid_feedforward = cfg->pid_feedforward;
  c.position_observer_bandwidth = cfg->position_observer_bandwidth;
  c.attitude_observer_bandwidth = cfg->attitude_observer_bandwidth;
  return true;
}

}  // namespace

extern "C" {

quadsmc_status quadsmc_config_default(quadsmc_law_kind kind, quadsmc_config* cfg) {
  return quadsmc_config_preset(kind, preset_names[static_cast<int>(default_preset)], cfg);
}

quadsmc_status quadsmc_config_preset(quadsmc_law_kind kind, const char* preset, quadsmc_config* cfg) {
  Preset chosen = default_preset;
  if (!cfg || !preset || !preset_from_name(preset, chosen) || !known_kind(kind) || !compiled(static_cast<LawKind>(kind)))
    return QUADSMC_INVALID_ARGUMENT;
  const ControllerConfig<F> c = default_controller_config<F>(static_cast<LawKind>(kind), chosen);
  const QuadParams<F> p;
  cfg->vehicle = {p.mass, p.gravity, p.arm_length, p.Ixx, p.Iyy, p.Izz, p.rotor_inertia, p.thrust_coeff, p.drag_coeff,
                  static_cast<int>(p.layout)};
  to_c(c.position, cfg->position);
  to_c(c.attitude, cfg->attitude);
  cfg->thrust_floor = c.thrust_floor; cfg->max_tilt = c.max_tilt; cfg->max_thrust = c.max_thrust;
  cfg->command_filter = c.command_filter ? 1 : 0; cfg->filter_natural_freq = c.filter_natural_freq;
  cfg->filter_damping = c.filter_damping; cfg->pid_feedforward = c.pid_feedforward;
  cfg->max_pitch = F(1.5);
  cfg->position_observer_bandwidth = c.position_observer_bandwidth;
  cfg->attitude_observer_bandwidth = c.attitude_observer_bandwidth;
  return QUADSMC_OK;
}

quadsmc_status quadsmc_validate(const quadsmc_config* cfg, char* error, size_t error_len) {
  if (!cfg) {
    copy_text(error, error_len, "cfg is a null pointer");
    return QUADSMC_INVALID_ARGUMENT;
  }
  ControllerConfig<F> c;
  QuadParams<F> model;
  if (!build(cfg, c, model, error, error_len)) return QUADSMC_INVALID_ARGUMENT;
  Check check = Controller<F>::validate(c, model);
  if (check && !(std::isfinite(cfg->max_pitch) && cfg->max_pitch > F(0) && cfg->max_pitch < F(1.5707))) {
    check.fail("max_pitch", "in (0, 1.5707) rad", static_cast<double>(cfg->max_pitch));
  }
  if (!check) {
    // the library says controller.model.mass and controller.max_tilt; quadsmc_config spells them
    // vehicle.mass and max_tilt
    static const char* const renames[][2] = {{"controller.model.", "vehicle."}, {"controller.", ""}};
    copy_renamed(error, error_len, check.message, renames);
    return QUADSMC_INVALID_CONFIG;
  }
  copy_text(error, error_len, "");
  return QUADSMC_OK;
}

quadsmc_status quadsmc_create(const quadsmc_config* cfg, quadsmc_storage* storage, quadsmc_controller** out,
                              char* error, size_t error_len) {
  if (!storage || !out) {
    copy_text(error, error_len, "storage and out must not be null");
    return QUADSMC_INVALID_ARGUMENT;
  }
  const quadsmc_status st = quadsmc_validate(cfg, error, error_len);
  if (st != QUADSMC_OK) return st;
  ControllerConfig<F> c;
  QuadParams<F> model;
  build(cfg, c, model, error, error_len);
  *out = new (storage->u.bytes) quadsmc_controller{Controller<F>(c, model), cfg->max_pitch, F(0), Vec3<F>::Zero(), ReferenceSample<F>{},
                                                       false};
  return QUADSMC_OK;
}

void quadsmc_reset(quadsmc_controller* ctl) {
  if (!ctl) return;
  ctl->controller.reset();
  ctl->has_position = false;
}

namespace {
/// The controller's 12-state of a flight stack's state (docs/design.md#flight-adapter), or the status why not.
quadsmc_status controller_state_of(const quadsmc_controller* ctl, const quadsmc_state* state, Vec12<F>& x) {
  FlightState<F> fs;
  fs.position = get(state->position);
  fs.velocity = get(state->velocity);
  fs.quaternion = Vec4<F>(state->quaternion[0], state->quaternion[1], state->quaternion[2], state->quaternion[3]);
  fs.body_rates = get(state->body_rates);
  switch (to_controller_state(fs, x, ctl->max_pitch)) {
    case AdapterStatus::ok: return QUADSMC_OK;
    case AdapterStatus::non_finite: return QUADSMC_INVALID_INPUT;
    case AdapterStatus::not_unit_quaternion: return QUADSMC_NOT_UNIT_QUATERNION;
    case AdapterStatus::near_singularity: return QUADSMC_NEAR_SINGULARITY;
  }
  return QUADSMC_INVALID_INPUT;
}

/// The reference as the C++ sample; false if any of it (or omega_r, dt) is not finite or dt <= 0.
bool reference_of(const quadsmc_reference* ref, float omega_r, float dt, ReferenceSample<F>& r) {
  r.position = get(ref->position);
  r.velocity = get(ref->velocity);
  r.acceleration = get(ref->acceleration);
  r.yaw = ref->yaw;
  r.yaw_rate = ref->yaw_rate;
  r.yaw_acceleration = ref->yaw_acceleration;
  return r.position.allFinite() && r.velocity.allFinite() && r.acceleration.allFinite() && std::isfinite(r.yaw) &&
         std::isfinite(r.yaw_rate) && std::isfinite(r.yaw_acceleration) && std::isfinite(omega_r) && std::isfinite(dt) &&
         dt > F(0);
}

void command_of(const ControlOutput<F>& o, const Vec12<F>& x, quadsmc_command* cmd) {
  for (int i = 0; i < 4; ++i) cmd->U[i] = o.U[i];
  put(o.attitude_command, cmd->attitude_command);
  put(x.segment<3>(3), cmd->euler);
}
}  // namespace

quadsmc_status quadsmc_update(quadsmc_controller* ctl, const quadsmc_state* state, const quadsmc_reference* ref,
                              float omega_r, float dt, quadsmc_command* cmd) {
  if (!ctl || !state || !ref || !cmd) return QUADSMC_INVALID_ARGUMENT;
  Vec12<F> x;
  const quadsmc_status st = controller_state_of(ctl, state, x);
  if (st != QUADSMC_OK) return st;
  ReferenceSample<F> r;
  // refused before the update: the controller's state is untouched
  if (!reference_of(ref, omega_r, dt, r)) return QUADSMC_INVALID_INPUT;
  ControlOutput<F> o;
  if (ctl->controller.update(x, r, omega_r, dt, o) != ControlStatus::ok) return QUADSMC_INVALID_INPUT;
  if (!o.U.allFinite() || !o.attitude_command.allFinite()) return QUADSMC_NON_FINITE_COMMAND;
  command_of(o, x, cmd);
  ctl->held_thrust = o.U[0], ctl->held_attitude = o.attitude_desired, ctl->held_reference = r, ctl->has_position = true;
  return QUADSMC_OK;
}

quadsmc_status quadsmc_measure_rotor_speeds(quadsmc_controller* ctl, const float omega[4]) {
  if (!ctl || !omega) return QUADSMC_INVALID_ARGUMENT;
  for (int i = 0; i < 4; ++i)
    if (!std::isfinite(omega[i]) || omega[i] < 0) return QUADSMC_INVALID_INPUT;
  ctl->controller.measure_rotor_speeds(Vec4<F>(omega[0], omega[1], omega[2], omega[3]));
  return QUADSMC_OK;
}

quadsmc_status quadsmc_update_position(quadsmc_controller* ctl, const quadsmc_state* state, const quadsmc_reference* ref, float dt) {
  if (!ctl || !state || !ref) return QUADSMC_INVALID_ARGUMENT;
  Vec12<F> x;
  const quadsmc_status st = controller_state_of(ctl, state, x);
  if (st != QUADSMC_OK) return st;
  ReferenceSample<F> r;
  if (!reference_of(ref, F(0), dt, r)) return QUADSMC_INVALID_INPUT;
  ControlOutput<F> o;
  if (ctl->controller.update_position(x, r, dt, o) != ControlStatus::ok) return QUADSMC_INVALID_INPUT;
  if (!std::isfinite(o.U[0]) || !o.attitude_desired.allFinite()) return QUADSMC_NON_FINITE_COMMAND;
  ctl->held_thrust = o.U[0], ctl->held_attitude = o.attitude_desired, ctl->held_reference = r, ctl->has_position = true;
  return QUADSMC_OK;
}

quadsmc_status quadsmc_update_attitude(quadsmc_controller* ctl, const quadsmc_state* state, float omega_r, float dt,
                                       quadsmc_command* cmd) {
  if (!ctl || !state || !cmd || !ctl->has_position) return QUADSMC_INVALID_ARGUMENT;
  Vec12<F> x;
  const quadsmc_status st = controller_state_of(ctl, state, x);
  if (st != QUADSMC_OK) return st;
  ReferenceSample<F> unused;
  quadsmc_reference none = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, 0, 0, 0};
  if (!reference_of(&none, omega_r, dt, unused)) return QUADSMC_INVALID_INPUT;
  ControlOutput<F> o;
  o.U[0] = ctl->held_thrust, o.attitude_desired = ctl->held_attitude;
  if (ctl->controller.update_attitude(x, ctl->held_reference, omega_r, dt, o) != ControlStatus::ok) return QUADSMC_INVALID_INPUT;
  if (!o.U.allFinite() || !o.attitude_command.allFinite()) return QUADSMC_NON_FINITE_COMMAND;
  command_of(o, x, cmd);
  return QUADSMC_OK;
}

quadsmc_status quadsmc_estimator_config_default(quadsmc_estimator_config* cfg) {
  if (!cfg) return QUADSMC_INVALID_ARGUMENT;
  const ImuParams<F> i = Stacks<F>::bmi088();
  const PositionSensorParams<F> p = Stacks<F>::motion_capture();
  const EstimatorParams<F> e;
  *cfg = quadsmc_estimator_config{};
  cfg->imu_rate = i.rate;
  cfg->gyro_noise_density = i.gyro_noise_density, cfg->gyro_bias_random_walk = i.gyro_bias_random_walk;
  cfg->gyro_turn_on_bias = i.gyro_turn_on_bias;
  cfg->accel_noise_density = i.accel_noise_density, cfg->accel_bias_random_walk = i.accel_bias_random_walk;
  cfg->accel_turn_on_bias = i.accel_turn_on_bias;
  cfg->source = QUADSMC_SOURCE_MOTION_CAPTURE;
  cfg->source_attitude = 0;
  cfg->source_rate = p.rate;
  cfg->position_noise = p.position_noise, cfg->velocity_noise = p.velocity_noise, cfg->attitude_noise = p.attitude_noise;
  cfg->latency_ticks = static_cast<int>(std::lround(p.latency * i.rate));
  cfg->initial_position_sigma = e.initial_position_sigma, cfg->initial_velocity_sigma = e.initial_velocity_sigma;
  cfg->initial_attitude_sigma = e.initial_attitude_sigma;
  cfg->gate = e.gate, cfg->max_refused_time = e.max_refused_time;
  cfg->gravity = F(9.81);
  cfg->initial_quaternion[0] = F(1);
  return QUADSMC_OK;
}

quadsmc_status quadsmc_estimator_create(const quadsmc_estimator_config* cfg, quadsmc_estimator_storage* storage,
                                        quadsmc_estimator** out, char* error, size_t error_len) {
  if (!cfg || !storage || !out) {
    copy_text(error, error_len, "cfg, storage and out must not be null");
    return QUADSMC_INVALID_ARGUMENT;
  }
  if (cfg->source != QUADSMC_SOURCE_MOTION_CAPTURE && cfg->source != QUADSMC_SOURCE_GNSS) {
    copy_text(error, error_len, "source must be QUADSMC_SOURCE_MOTION_CAPTURE (1) or QUADSMC_SOURCE_GNSS (2)");
    return QUADSMC_INVALID_ARGUMENT;
  }
  // the library's checks of docs/theory.md#flight-loop, on the stack these fields describe
  FlightStack<F> s;
  s.imu.rate = cfg->imu_rate;
  s.imu.gyro_noise_density = cfg->gyro_noise_density, s.imu.gyro_bias_random_walk = cfg->gyro_bias_random_walk;
  s.imu.gyro_turn_on_bias = cfg->gyro_turn_on_bias;
  s.imu.accel_noise_density = cfg->accel_noise_density, s.imu.accel_bias_random_walk = cfg->accel_bias_random_walk;
  s.imu.accel_turn_on_bias = cfg->accel_turn_on_bias;
  PositionSensorParams<F>& p = s.position_sensor;
  p.kind = cfg->source == QUADSMC_SOURCE_GNSS ? PositionSource::gnss : PositionSource::motion_capture;
  p.attitude = cfg->source_attitude != 0;
  p.rate = cfg->source_rate;
  p.position_noise = cfg->position_noise, p.velocity_noise = cfg->velocity_noise, p.attitude_noise = cfg->attitude_noise;
  s.estimator.kind = EstimatorKind::eskf;
  s.estimator.initial_position_sigma = cfg->initial_position_sigma, s.estimator.initial_velocity_sigma = cfg->initial_velocity_sigma;
  s.estimator.initial_attitude_sigma = cfg->initial_attitude_sigma;
  s.estimator.gate = cfg->gate, s.estimator.max_refused_time = cfg->max_refused_time;
  Check c = validate(s, 0.0, 0.0, 1, nullptr, "estimator");
  if (c && !(cfg->latency_ticks >= 0 && cfg->latency_ticks <= kMaxLatencyTicks))
    c.fail("estimator.latency_ticks", "an integer in [0, 255] (IMU periods)", cfg->latency_ticks);
  if (c && !(std::isfinite(cfg->gravity) && cfg->gravity > F(0))) c.fail("estimator.gravity", "finite and > 0", cfg->gravity);
  const Vec3<F> p0 = get(cfg->initial_position), v0 = get(cfg->initial_velocity);
  const Vec4<F> q0(cfg->initial_quaternion[0], cfg->initial_quaternion[1], cfg->initial_quaternion[2], cfg->initial_quaternion[3]);
  if (c && !(p0.allFinite() && v0.allFinite() && q0.allFinite()))
    c.fail_text("estimator.initial_position, initial_velocity and initial_quaternion must be finite");
  if (c && !(std::abs(q0.norm() - F(1)) <= F(1e-3))) c.fail("estimator.initial_quaternion", "of unit norm", q0.norm());
  if (!c) {
    // the library names the stack's parts; the caller wrote the flat fields of its struct
    static const char* const renames[][2] = {{"estimator.position_sensor.rate", "quadsmc_estimator_config.source_rate"},
                                             {"estimator.imu.", "quadsmc_estimator_config."},
                                             {"estimator.position_sensor.", "quadsmc_estimator_config."},
                                             {"estimator.estimator.", "quadsmc_estimator_config."},
                                             {"estimator.", "quadsmc_estimator_config."}};
    copy_renamed(error, error_len, c.message, renames);
    return QUADSMC_INVALID_CONFIG;
  }
  void* at = storage->u.bytes;
  std::size_t room = sizeof(storage->u.bytes);
  at = std::align(alignof(quadsmc_estimator), sizeof(quadsmc_estimator), at, room);
  quadsmc_estimator* e = new (at) quadsmc_estimator{ErrorStateKalmanFilter<F>(), p.kind, p.attitude, 0};
  e->filter.reset(s.estimator, s.imu, p, F(1) / cfg->imu_rate, cfg->latency_ticks, p0, v0, rot::normalized(q0), cfg->gravity,
                  cfg->max_refused_time * cfg->source_rate);
  *out = e;
  copy_text(error, error_len, "");
  return QUADSMC_OK;
}

quadsmc_status quadsmc_estimator_imu(quadsmc_estimator* est, const float gyro[3], const float accel[3]) {
  if (!est || !gyro || !accel) return QUADSMC_INVALID_ARGUMENT;
  ImuSample<F> smp;
  smp.gyro = get(gyro), smp.accel = get(accel);
  if (!smp.gyro.allFinite() || !smp.accel.allFinite()) return QUADSMC_INVALID_INPUT;
  est->filter.push(++est->tick, smp);
  return est->filter.covariance_finite() ? QUADSMC_OK : QUADSMC_ESTIMATOR_DIVERGED;
}

quadsmc_status quadsmc_estimator_fuse(quadsmc_estimator* est, const float position[3], const float* velocity,
                                      const float* quaternion, float* nis) {
  if (!est || !position) return QUADSMC_INVALID_ARGUMENT;
  if ((est->source == PositionSource::gnss && !velocity) || (est->attitude && !quaternion)) return QUADSMC_INVALID_ARGUMENT;
  PositionSample<F> m;
  m.tick = est->filter.horizon();
  m.position = get(position);
  if (velocity) m.velocity = get(velocity);
  if (quaternion) m.attitude = Vec4<F>(quaternion[0], quaternion[1], quaternion[2], quaternion[3]);
  if (!m.position.allFinite() || !m.velocity.allFinite() || !m.attitude.allFinite()) return QUADSMC_INVALID_INPUT;
  est->filter.fuse(m);
  if (nis) *nis = est->filter.last_nis();
  if (!est->filter.covariance_finite() || est->filter.refused_too_long()) return QUADSMC_ESTIMATOR_DIVERGED;
  return est->filter.refused_last() ? QUADSMC_MEASUREMENT_REFUSED : QUADSMC_OK;
}

quadsmc_status quadsmc_estimator_state(const quadsmc_estimator* est, quadsmc_state* out) {
  if (!est || !out) return QUADSMC_INVALID_ARGUMENT;
  Vec3<F> p, v, w;
  Vec4<F> q;
  est->filter.present(p, v, q, w);
  put(p, out->position), put(v, out->velocity), put(w, out->body_rates);
  for (int i = 0; i < 4; ++i) out->quaternion[i] = q[i];
  return est->filter.covariance_finite() ? QUADSMC_OK : QUADSMC_ESTIMATOR_DIVERGED;
}

const char* quadsmc_status_text(quadsmc_status status) {
  switch (status) {
    case QUADSMC_OK: return "ok";
    case QUADSMC_INVALID_CONFIG: return "invalid configuration";
    case QUADSMC_INVALID_ARGUMENT: return "invalid argument (null pointer or unknown enumerated value)";
    case QUADSMC_INVALID_INPUT: return "invalid input (non-finite measurement or reference, or dt <= 0)";
    case QUADSMC_NOT_UNIT_QUATERNION: return "attitude quaternion is not of unit norm";
    case QUADSMC_NEAR_SINGULARITY: return "pitch beyond max_pitch: Euler rates undefined";
    case QUADSMC_NON_FINITE_COMMAND: return "the command would not be finite";
    case QUADSMC_MEASUREMENT_REFUSED: return "measurement refused: its innovation is beyond the estimator's gate";
    case QUADSMC_ESTIMATOR_DIVERGED: return "the estimator diverged (covariance not finite, or measurements refused too long)";
  }
  return "unknown status";
}

}  // extern "C"
