/* quadsmc C API (C99): the dual-loop controller of docs/theory.md#dual-loop for C flight code.
 *
 * A thin layer over the C++ headers (single precision, no heap, no exceptions): the caller owns
 * the controller's storage, fills a configuration (start from quadsmc_config_default), creates
 * the controller once, then calls quadsmc_update every control period with the flight stack's
 * state (quaternion and body rates, converted as in docs/design.md#flight-adapter) and the reference.
 *
 *     quadsmc_storage mem;                      // static or on the stack; no malloc
 *     quadsmc_config cfg;
 *     quadsmc_controller* ctl;
 *     char why[QUADSMC_ERROR_LEN];
 *     quadsmc_config_default(QUADSMC_GFTSMC, &cfg);
 *     cfg.vehicle.mass = 0.7f;
 *     if (quadsmc_create(&cfg, &mem, &ctl, why, sizeof why) != QUADSMC_OK) puts(why);
 *     ...
 *     quadsmc_status st = quadsmc_update(ctl, &state, &ref, omega_r, 1e-3f, &cmd);  // cmd.U[0..3]
 */
#ifndef QUADSMC_C_H
#define QUADSMC_C_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define QUADSMC_ERROR_LEN 160
/* Bytes of caller-provided storage for one controller (checked against the C++ object at build time). */
#define QUADSMC_STORAGE_BYTES 3072

typedef enum {
  QUADSMC_OK = 0,
  QUADSMC_INVALID_CONFIG = 1,      /* create: a parameter is out of range; the error text names it */
  QUADSMC_INVALID_ARGUMENT = 2,    /* a null pointer or an unknown law kind */
  QUADSMC_INVALID_INPUT = 3,       /* update: a non-finite or out-of-range measurement, reference or dt */
  QUADSMC_NOT_UNIT_QUATERNION = 4, /* update: | |q| - 1 | > 1e-3 */
  QUADSMC_NEAR_SINGULARITY = 5,    /* update: |pitch| beyond max_pitch, Euler rates undefined */
  QUADSMC_NON_FINITE_COMMAND = 6,  /* update: the command would not be finite (never for valid inputs) */
  QUADSMC_MEASUREMENT_REFUSED = 7, /* estimator_fuse: the innovation is beyond the gate; not fused */
  QUADSMC_ESTIMATOR_DIVERGED = 8   /* estimator: covariance no longer finite, or refused for too long */
} quadsmc_status;

/* 5 is the library's composite law, which the C API does not expose; 6 to 9 are the geometric laws
   (docs/theory.md#geometric), which run both loops. */
typedef enum {
  QUADSMC_GFTSMC = 0, QUADSMC_NTSMC = 1, QUADSMC_SMC = 2, QUADSMC_PID = 3, QUADSMC_STSMC = 4,
  QUADSMC_MELLINGER = 6, QUADSMC_SE3 = 7, QUADSMC_INDI = 8, QUADSMC_L1 = 9
} quadsmc_law_kind;
typedef enum { QUADSMC_REACHING_PAPER = 0, QUADSMC_REACHING_SATURATED = 1 } quadsmc_reaching;

/* Each gain is a triple: (x, y, z) for the position loop, (roll, pitch, yaw) for the attitude loop. */
typedef struct {
  float alpha[3], beta[3], gamma1[3], gamma2[3], k1[3], k2[3], rho1[3], rho2[3], eta[3], phi[3], eps[3];
  int reaching; /* quadsmc_reaching */
} quadsmc_gftsmc;
typedef struct { float beta[3], p[3], q[3], k[3], eta[3], phi[3]; } quadsmc_ntsmc;
typedef struct { float c[3], k[3], eta[3], phi[3]; } quadsmc_smc;
typedef struct { float kp[3], ki[3], kd[3], i_max[3]; } quadsmc_pid;
typedef struct { float c[3], k1[3], k2[3]; } quadsmc_stsmc; /* super-twisting */
typedef struct { float kp[3], kd[3], ki[3], i_max[3], kdd[3], limit[3]; } quadsmc_mellinger; /* limit: INFINITY for none */
typedef struct { float kp[3], kd[3]; } quadsmc_se3;
typedef struct { float kp[3], kd[3], cutoff[3], lag[3], rotor_feedback[3]; } quadsmc_indi; /* cutoff rad/s, lag s (0: none), rotor_feedback in [0, 1] */
typedef struct { float kp[3], kd[3], predictor[3], cutoff[3], lag[3]; } quadsmc_l1;

typedef struct {
  int kind; /* quadsmc_law_kind: which of the laws below this loop uses */
  quadsmc_gftsmc gftsmc;
  quadsmc_ntsmc ntsmc;
  quadsmc_smc smc;
  quadsmc_pid pid;
  quadsmc_stsmc stsmc;
  quadsmc_mellinger mellinger;
  quadsmc_se3 se3;
  quadsmc_indi indi;
  quadsmc_l1 l1;
} quadsmc_law;

typedef struct {
  float mass, gravity, arm_length, Ixx, Iyy, Izz, rotor_inertia, thrust_coeff, drag_coeff;
  int layout; /* 0: plus (the paper's), 1: x (the Crazyflie's); sets the moment arm, arm_length or arm_length/sqrt(2) */
} quadsmc_vehicle;

typedef struct {
  quadsmc_vehicle vehicle; /* the model the controller assumes */
  quadsmc_law position, attitude;
  float thrust_floor, max_tilt, max_thrust; /* max_thrust: INFINITY for none */
  int command_filter;
  float filter_natural_freq, filter_damping, pid_feedforward;
  float max_pitch; /* rad: beyond it update reports QUADSMC_NEAR_SINGULARITY (default 1.5) */
  /* rad/s, bandwidths of the loops' disturbance observers in [0, 1e4]; 0 (the default): none */
  float position_observer_bandwidth, attitude_observer_bandwidth;
} quadsmc_config;

/* The flight stack's estimate: inertial position and velocity (z up), body-to-inertial attitude
 * quaternion (w, x, y, z), body rates (p, q, r). */
typedef struct {
  float position[3], velocity[3], quaternion[4], body_rates[3];
} quadsmc_state;

typedef struct {
  float position[3], velocity[3], acceleration[3];
  float yaw, yaw_rate, yaw_acceleration;
} quadsmc_reference;

typedef struct {
  float U[4];                 /* U1 thrust (N), U2, U3 lift differences (N), U4 yaw torque (N m) */
  float attitude_command[3];  /* filtered (phi_c, theta_c, psi_c), rad */
  float euler[3];             /* the attitude the controller used (phi, theta, psi), rad */
} quadsmc_command;

typedef struct {
  union { double align; unsigned char bytes[QUADSMC_STORAGE_BYTES]; } u;
} quadsmc_storage;

typedef struct quadsmc_controller quadsmc_controller;

/* Fills `cfg` with the library's default controller of `kind` (both loops, the default vehicle): the
 * preset "paper_flight_robust", tuned in the paper vehicle's flight loop (docs/methods.md#flight-loop-study). */
quadsmc_status quadsmc_config_default(quadsmc_law_kind kind, quadsmc_config* cfg);
/* The same with the tuned set named `preset`: "paper_flight_robust", "crazyflie_flight_robust", "robust" (the
 * ideal loop's), "nominal", "crazyflie_robust" or "crazyflie_nominal"; QUADSMC_INVALID_ARGUMENT for another name. */
quadsmc_status quadsmc_config_preset(quadsmc_law_kind kind, const char* preset, quadsmc_config* cfg);

/* Checks `cfg` without creating anything; on failure `error` names the parameter and its range. */
quadsmc_status quadsmc_validate(const quadsmc_config* cfg, char* error, size_t error_len);

/* Validates `cfg` and builds the controller inside `storage`; `*out` points into it. */
quadsmc_status quadsmc_create(const quadsmc_config* cfg, quadsmc_storage* storage, quadsmc_controller** out,
                              char* error, size_t error_len);

/* Forgets the integrators and the command filter. */
void quadsmc_reset(quadsmc_controller* ctl);

/* One control update; `omega_r` is the net rotor speed of the previous command (rad/s), `dt` the
 * control period (s). On any status but QUADSMC_OK, `cmd` is left as it was; inputs are checked
 * before the update, so a refused input leaves the controller's state untouched too (after
 * QUADSMC_NON_FINITE_COMMAND, call quadsmc_reset). */
quadsmc_status quadsmc_update(quadsmc_controller* ctl, const quadsmc_state* state, const quadsmc_reference* ref,
                              float omega_r, float dt, quadsmc_command* cmd);

/* --- The state estimator (docs/theory.md#kalman-filter) ----------------------------------------------
 * The error-state Kalman filter a flight stack calls from its sensor callbacks: every IMU sample
 * into quadsmc_estimator_imu, every position sample into quadsmc_estimator_fuse once
 * latency_ticks IMU samples have followed it (it is fused at the instant it was taken), and
 * quadsmc_estimator_state gives the present estimate as the quadsmc_state quadsmc_update takes.
 *     quadsmc_estimator_config ec;
 *     quadsmc_estimator_config_default(&ec);    // BMI088 at 1 kHz, motion capture 10 ms
 *     quadsmc_estimator_create(&ec, &emem, &est, why, sizeof why);
 *     on IMU:    quadsmc_estimator_imu(est, gyro, accel);
 *     on mocap:  quadsmc_estimator_fuse(est, position, NULL, NULL, &nis);
 *     on control: quadsmc_estimator_state(est, &state); quadsmc_update(ctl, &state, ...);
 */
#define QUADSMC_ESTIMATOR_STORAGE_BYTES 8192

typedef enum { QUADSMC_SOURCE_MOTION_CAPTURE = 1, QUADSMC_SOURCE_GNSS = 2 } quadsmc_position_source;

typedef struct {
  float imu_rate;                                   /* Hz */
  float gyro_noise_density, gyro_bias_random_walk, gyro_turn_on_bias;      /* rad/s/sqrt(Hz), rad/s/sqrt(s), rad/s */
  float accel_noise_density, accel_bias_random_walk, accel_turn_on_bias;   /* m/s^2/sqrt(Hz), m/s^2/sqrt(s), m/s^2 */
  int source;                                       /* quadsmc_position_source */
  int source_attitude;                              /* motion capture also reports the attitude */
  float source_rate;                                /* Hz, of the position samples */
  float position_noise, velocity_noise, attitude_noise;  /* sigma per axis: m, m/s (GNSS), rad (with attitude) */
  int latency_ticks;                                /* IMU periods from a position sample to its fusion, 0..255 */
  float initial_position_sigma, initial_velocity_sigma, initial_attitude_sigma;
  float gate;                                       /* NIS beyond which a sample is refused (16.27) */
  float max_refused_time;                           /* s of refused samples in a row before it reports divergence */
  float gravity;                                    /* m/s^2 */
  float initial_position[3], initial_velocity[3], initial_quaternion[4];  /* the start (w, x, y, z) */
} quadsmc_estimator_config;

typedef struct {
  union { double align; unsigned char bytes[QUADSMC_ESTIMATOR_STORAGE_BYTES]; } u;
} quadsmc_estimator_storage;

typedef struct quadsmc_estimator quadsmc_estimator;

/* The Crazyflie 2.1's: a BMI088 at 1 kHz and motion capture at 100 Hz, 10 ms behind, at rest at the origin. */
quadsmc_status quadsmc_estimator_config_default(quadsmc_estimator_config* cfg);

/* Validates `cfg` (the error text names the field and its range) and builds the filter in `storage`. */
quadsmc_status quadsmc_estimator_create(const quadsmc_estimator_config* cfg, quadsmc_estimator_storage* storage,
                                        quadsmc_estimator** out, char* error, size_t error_len);

/* One IMU sample: the mean body rate (rad/s) and specific force (m/s^2, body axes) over the IMU
 * period that ends now. */
quadsmc_status quadsmc_estimator_imu(quadsmc_estimator* est, const float gyro[3], const float accel[3]);

/* The position sample taken latency_ticks IMU samples ago: position (m), and the velocity (GNSS)
 * or the attitude quaternion (motion capture with attitude), else NULL. `nis` (may be NULL) gets
 * its normalised innovation squared. QUADSMC_MEASUREMENT_REFUSED: beyond the gate, not fused. */
quadsmc_status quadsmc_estimator_fuse(quadsmc_estimator* est, const float position[3], const float* velocity,
                                      const float* quaternion, float* nis);

/* The present estimate: the filter's state predicted through the buffered IMU samples. */
quadsmc_status quadsmc_estimator_state(const quadsmc_estimator* est, quadsmc_state* out);

/* The two loops at their own rates (docs/theory.md#loop-rates), as a flight stack schedules them:
 * quadsmc_update_position at the position loop's rate (its period `dt`) computes the thrust and the
 * attitude the attitude loop then holds; quadsmc_update_attitude at the attitude loop's rate gives
 * the command. quadsmc_update is both at once. Before the first position update (or after
 * quadsmc_reset) quadsmc_update_attitude returns QUADSMC_INVALID_ARGUMENT. */
quadsmc_status quadsmc_update_position(quadsmc_controller* ctl, const quadsmc_state* state, const quadsmc_reference* ref,
                                       float dt);
quadsmc_status quadsmc_update_attitude(quadsmc_controller* ctl, const quadsmc_state* state, float omega_r, float dt,
                                       quadsmc_command* cmd);

/* The rotor speeds a vehicle with RPM sensing measures (rad/s, rotors 1..4), for the next update: INDI
 * takes its rotor_feedback share of the applied command from them (docs/theory.md#indi). Call it before
 * each update; without it INDI keeps its actuator model. Non-finite or negative speeds are refused
 * (QUADSMC_INVALID_INPUT) and the previous ones kept. */
quadsmc_status quadsmc_measure_rotor_speeds(quadsmc_controller* ctl, const float omega[4]);

/* A readable text for a status. */
const char* quadsmc_status_text(quadsmc_status status);

#ifdef __cplusplus
}
#endif

#endif /* QUADSMC_C_H */
