/* See replay.h. Output lines (parsed by embedded/run.py):
 *   U <law> <sample> <U1> <U2> <U3> <U4>   the command, each float as 0x<IEEE bits>
 *   STATS <law> updates=<n> failed=<n> ticks=<sum> ticks_max=<max> stack=<bytes> heap=<bytes>
 *   CONFIG_ERROR <text>                     the error of a deliberately invalid configuration */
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

int replay_all(void) {
  int failed = replay_law(QUADSMC_GFTSMC, "gftsmc") + replay_law(QUADSMC_NTSMC, "ntsmc") +
               replay_law(QUADSMC_SMC, "smc") + replay_law(QUADSMC_PID, "pid") +
               replay_law(QUADSMC_STSMC, "stsmc");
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
  return failed + (st == QUADSMC_INVALID_CONFIG ? 0 : 1);
}
