/* See replay.h. Output lines (parsed by embedded/run.py):
 *   U <law> <sample> <U1> <U2> <U3> <U4>   the command, each float as 0x<IEEE bits>
 *   STATS <law> updates=<n> failed=<n> ticks=<sum> ticks_max=<max> stack=<bytes> heap=<bytes>
 *   CONFIG_ERROR <text>                     the error of a deliberately invalid configuration
 *   ESTIMATOR imu=<n> imu_ticks=<sum> imu_ticks_max=<max> fuse=<n> fuse_ticks=<sum> fuse_ticks_max=<max>
 *             refused=<n> stack=<bytes> heap=<bytes> x=<bits> y=<bits> z=<bits>   the state estimator's cost */
#include "replay.h"

#include <quadsmc/quadsmc_c.h>

#include <string.h>

#include "inputs.h"
#include "text.h"

char* replay_put_uint(char* out, unsigned long v) { return text_uint(out, v); }

static uint32_t float_bits(float f) {
  uint32_t u;
  memcpy(&u, &f, sizeof u);
  return u;
}

/* One update, kept out of line so that the stack it uses can be measured around it. */
__attribute__((noinline)) static quadsmc_status timed_update(quadsmc_controller* ctl, const quadsmc_state* s,
                                                             const quadsmc_reference* r, float omega_r,
                                                             quadsmc_command* cmd, uint32_t* ticks) {
  const uint32_t t0 = platform_ticks();
  const quadsmc_status st = quadsmc_update(ctl, s, r, omega_r, QUADSMC_INPUT_DT, cmd);
  *ticks = (platform_ticks() - t0) & 0xFFFFFFu; /* the target's counter is 24 bits wide */
  return st;
}

static int replay_law(quadsmc_law_kind kind, const char* name) {
  static quadsmc_storage storage; /* the caller's memory for the controller: no heap */
  quadsmc_config cfg;
  quadsmc_controller* ctl = 0;
  char error[QUADSMC_ERROR_LEN];
  char line[160];
  if (quadsmc_config_default(kind, &cfg) != QUADSMC_OK || quadsmc_create(&cfg, &storage, &ctl, error, sizeof error) != QUADSMC_OK) {
    platform_print("CREATE_FAILED ");
    platform_print(error);
    platform_print("\n");
    return QUADSMC_INPUT_ROWS;
  }
  const unsigned long heap0 = platform_heap_bytes();
  unsigned long ticks_sum = 0;
  uint32_t ticks_max = 0, stack = 0;
  int failed = 0;
  for (int i = 0; i < QUADSMC_INPUT_ROWS; ++i) {
    const float* in = quadsmc_inputs[i];
    quadsmc_state s;
    quadsmc_reference r;
    memcpy(s.position, in + 0, sizeof s.position);
    memcpy(s.velocity, in + 3, sizeof s.velocity);
    memcpy(s.quaternion, in + 6, sizeof s.quaternion);
    memcpy(s.body_rates, in + 10, sizeof s.body_rates);
    memcpy(r.position, in + 13, sizeof r.position);
    memcpy(r.velocity, in + 16, sizeof r.velocity);
    memcpy(r.acceleration, in + 19, sizeof r.acceleration);
    r.yaw = in[22];
    r.yaw_rate = in[23];
    r.yaw_acceleration = in[24];
    quadsmc_command cmd;
    uint32_t ticks;
    if (i == 0) platform_stack_paint();
    if (timed_update(ctl, &s, &r, in[25], &cmd, &ticks) != QUADSMC_OK) {
      ++failed;
      continue;
    }
    if (i == 0) stack = platform_stack_used();
    ticks_sum += ticks;
    if (ticks > ticks_max) ticks_max = ticks;
    char* p = text_str(line, "U ");
    p = text_str(p, name);
    *p++ = ' ';
    p = replay_put_uint(p, (unsigned long)i);
    for (int k = 0; k < 4; ++k) {
      *p++ = ' ';
      p = text_hex32(text_str(p, "0x"), float_bits(cmd.U[k]));
    }
    *p++ = '\n';
    *p = 0;
    platform_print(line);
  }
  char* p = text_str(line, "STATS ");
  p = text_str(p, name);
  p = text_str(p, " updates=");
  p = replay_put_uint(p, QUADSMC_INPUT_ROWS);
  p = text_str(p, " failed=");
  p = replay_put_uint(p, (unsigned long)failed);
  p = text_str(p, " ticks=");
  p = replay_put_uint(p, ticks_sum);
  p = text_str(p, " ticks_max=");
  p = replay_put_uint(p, ticks_max);
  p = text_str(p, " stack=");
  p = replay_put_uint(p, stack);
  p = text_str(p, " heap=");
  p = replay_put_uint(p, platform_heap_bytes() - heap0);
  *p++ = '\n';
  *p = 0;
  platform_print(line);
  return failed;
}

/* A deterministic pseudo-random offset in [-1, 1) from integer arithmetic alone, so the target and
 * the host feed the estimator the same samples bit for bit. */
static uint32_t noise_state = 2463534242u;
static float wobble(void) {
  noise_state ^= noise_state << 13, noise_state ^= noise_state >> 17, noise_state ^= noise_state << 5;
  return (float)(noise_state >> 8) * (2.0f / 16777216.0f) - 1.0f;
}

__attribute__((noinline)) static quadsmc_status timed_imu(quadsmc_estimator* est, const float* g, const float* a, uint32_t* ticks) {
  const uint32_t t0 = platform_ticks();
  const quadsmc_status st = quadsmc_estimator_imu(est, g, a);
  *ticks = (platform_ticks() - t0) & 0xFFFFFFu;
  return st;
}
__attribute__((noinline)) static quadsmc_status timed_fuse(quadsmc_estimator* est, const float* p, uint32_t* ticks) {
  const uint32_t t0 = platform_ticks();
  const quadsmc_status st = quadsmc_estimator_fuse(est, p, 0, 0, 0);
  *ticks = (platform_ticks() - t0) & 0xFFFFFFu;
  return st;
}

/* The error-state filter of the C API (docs/theory.md#kalman-filter) as a Crazyflie 2.1 would run it: a
 * BMI088 sample every tick (1 kHz) and a motion-capture sample 10 ticks late every 10 ticks, at
 * hover, for 2 s. Reports the cost of an IMU update and of a fusion, and the final position. */
static int replay_estimator(void) {
  static quadsmc_estimator_storage storage;
  quadsmc_estimator_config ec;
  quadsmc_estimator* est = 0;
  char error[QUADSMC_ERROR_LEN];
  char line[260];
  quadsmc_estimator_config_default(&ec);
  if (quadsmc_estimator_create(&ec, &storage, &est, error, sizeof error) != QUADSMC_OK) {
    platform_print("ESTIMATOR_FAILED ");
    platform_print(error);
    platform_print("\n");
    return 1;
  }
  const unsigned long heap0 = platform_heap_bytes();
  unsigned long imu_sum = 0, fuse_sum = 0;
  uint32_t imu_max = 0, fuse_max = 0, stack = 0, ticks;
  int failed = 0, refused = 0, fused = 0;
  const int n = 2000;
  for (int k = 1; k <= n; ++k) {
    const float g[3] = {0.01f * wobble(), 0.01f * wobble(), 0.01f * wobble()};
    const float a[3] = {0.05f * wobble(), 0.05f * wobble(), 9.81f + 0.05f * wobble()};
    if (k == 1) platform_stack_paint();
    failed += timed_imu(est, g, a, &ticks) != QUADSMC_OK;
    imu_sum += ticks;
    if (ticks > imu_max) imu_max = ticks;
    if (k > ec.latency_ticks && (k - ec.latency_ticks) % 10 == 0) {
      const float p[3] = {5e-4f * wobble(), 5e-4f * wobble(), 5e-4f * wobble()};
      const quadsmc_status st = timed_fuse(est, p, &ticks);
      if (fused == 0) stack = platform_stack_used();
      refused += st == QUADSMC_MEASUREMENT_REFUSED;
      failed += st != QUADSMC_OK && st != QUADSMC_MEASUREMENT_REFUSED;
      fuse_sum += ticks, ++fused;
      if (ticks > fuse_max) fuse_max = ticks;
    }
  }
  quadsmc_state s;
  failed += quadsmc_estimator_state(est, &s) != QUADSMC_OK;
  char* p = text_str(line, "ESTIMATOR imu=");
  p = replay_put_uint(p, (unsigned long)n);
  p = replay_put_uint(text_str(p, " imu_ticks="), imu_sum);
  p = replay_put_uint(text_str(p, " imu_ticks_max="), imu_max);
  p = replay_put_uint(text_str(p, " fuse="), (unsigned long)fused);
  p = replay_put_uint(text_str(p, " fuse_ticks="), fuse_sum);
  p = replay_put_uint(text_str(p, " fuse_ticks_max="), fuse_max);
  p = replay_put_uint(text_str(p, " refused="), (unsigned long)refused);
  p = replay_put_uint(text_str(p, " stack="), stack);
  p = replay_put_uint(text_str(p, " heap="), platform_heap_bytes() - heap0);
  p = text_hex32(text_str(p, " x=0x"), float_bits(s.position[0]));
  p = text_hex32(text_str(p, " y=0x"), float_bits(s.position[1]));
  p = text_hex32(text_str(p, " z=0x"), float_bits(s.position[2]));
  *p++ = '\n';
  *p = 0;
  platform_print(line);
  return failed;
}

int replay_all(void) {
  int failed = replay_law(QUADSMC_GFTSMC, "gftsmc") + replay_law(QUADSMC_NTSMC, "ntsmc") +
               replay_law(QUADSMC_SMC, "smc") + replay_law(QUADSMC_PID, "pid") +
               replay_law(QUADSMC_STSMC, "stsmc") + replay_law(QUADSMC_MELLINGER, "mellinger") +
               replay_law(QUADSMC_SE3, "se3") + replay_law(QUADSMC_INDI, "indi") + replay_law(QUADSMC_L1, "l1");
  /* an invalid configuration is refused with the parameter's name */
  quadsmc_config cfg;
  quadsmc_config_default(QUADSMC_GFTSMC, &cfg);
  cfg.position.gftsmc.gamma2[1] = 1.5f;
  char error[QUADSMC_ERROR_LEN];
  static quadsmc_storage storage;
  quadsmc_controller* ctl = 0;
  const quadsmc_status st = quadsmc_create(&cfg, &storage, &ctl, error, sizeof error);
  platform_print(st == QUADSMC_INVALID_CONFIG ? "CONFIG_ERROR " : "CONFIG_ACCEPTED ");
  platform_print(error);
  platform_print("\n");
  return failed + (st == QUADSMC_INVALID_CONFIG ? 0 : 1) + replay_estimator();
}
