/* See loop.h. Requests (every float as 8 hex digits of its IEEE-754 bits, so nothing is lost in
 * the text, and no float parser is needed on the target):
 *   C <law>                    create the law's default controller (0 gftsmc .. 3 pid); "OK" or
 *                              "ERR <text>"
  *   S <27 floats>              one update: position[3] velocity[3] quaternion[4] (w, x, y, z)
 *                              body_rates[3], reference position[3] velocity[3] acceleration[3]
 *                              yaw yaw_rate yaw_acceleration, omega_r, dt; answers
 *                              "R <status> <U1> <U2> <U3> <U4> <ticks>" (status: quadsmc_status)
 *   K <10 floats>              create the state estimator (docs/theory.md#kalman-filter) of
 *                              quadsmc_estimator_config_default, starting at position[3] velocity[3]
 *                              quaternion[4]; "OK" or "ERR <text>"
 *   I <6 floats>               one IMU sample, gyro[3] accel[3]; answers "I <status> <ticks>"
 *   M <3 floats>               a motion-capture position taken latency IMU samples ago; "M <status> <nis>"
 *   P <14 floats>              one update on the estimator's state: the reference and omega_r, dt of S;
 *                              answers as S (the ticks cover reading the estimate and the update)
 *   Q                          "E updates=<n> ticks_max=<t> stack=<bytes> heap=<bytes>", then stop */
#include "loop.h"

#include <quadsmc/quadsmc_c.h>

#include <string.h>

#include "text.h"

/* Reads 8 hex digits (after spaces) into a float; returns the position after them, or 0. */
static const char* get_float(const char* p, float* f) {
  while (*p == ' ') ++p;
  uint32_t v = 0;
  for (int i = 0; i < 8; ++i, ++p) {
    const char c = *p;
    const int d = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1;
    if (d < 0) return 0;
    v = (v << 4) | (uint32_t)d;
  }
  memcpy(f, &v, sizeof v);
  return p;
}

static quadsmc_storage storage;
static quadsmc_estimator_storage estimator_storage;

/* "R <status> <U1> <U2> <U3> <U4> <ticks>" */
static char* put_answer(char* o, quadsmc_status st, const quadsmc_command* cmd, uint32_t ticks) {
  o = text_str(o, "R ");
  o = text_uint(o, (unsigned long)st);
  for (int i = 0; i < 4; ++i) {
    uint32_t u;
    memcpy(&u, &cmd->U[i], sizeof u);
    *o++ = ' ';
    o = text_hex32(o, u);
  }
  *o++ = ' ';
  return text_uint(o, ticks);
}

static void reference_of(const float* v, quadsmc_reference* r) {
  memcpy(r->position, v, 3 * sizeof(float));
  memcpy(r->velocity, v + 3, 3 * sizeof(float));
  memcpy(r->acceleration, v + 6, 3 * sizeof(float));
  r->yaw = v[9];
  r->yaw_rate = v[10];
  r->yaw_acceleration = v[11];
}

/* One control update, timed (reading the estimate first when `est` is given), answered "R ...". */
static char* timed_update(char* o, quadsmc_controller* ctl, const quadsmc_estimator* est, quadsmc_state* s,
                          const quadsmc_reference* r, float omega_r, float dt, uint32_t* ticks_max, unsigned long* updates) {
  quadsmc_command cmd;
  memset(&cmd, 0, sizeof cmd);
  const uint32_t t0 = platform_ticks();
  quadsmc_status st = est ? quadsmc_estimator_state(est, s) : QUADSMC_OK;
  if (st == QUADSMC_OK) st = quadsmc_update(ctl, s, r, omega_r, dt, &cmd);
  const uint32_t ticks = (platform_ticks() - t0) & 0xFFFFFFu;
  if (ticks > *ticks_max) *ticks_max = ticks;
  ++*updates;
  return put_answer(o, st, &cmd, ticks);
}

/* Reads n floats after the request letter; returns 0 if the line is malformed. */
static int get_floats(const char* line, float* v, int n) {
  const char* p = line + 1;
  for (int i = 0; i < n && p; ++i) p = get_float(p, &v[i]);
  return p != 0;
}

int loop_serve(void) {
  char line[512], out[240]; /* an answer holds at most "ERR " and a QUADSMC_ERROR_LEN text */
  quadsmc_controller* ctl = 0;
  quadsmc_estimator* est = 0;
  unsigned long updates = 0;
  uint32_t ticks_max = 0;
  int bad = 0;
  platform_stack_paint();
  for (;;) {
    if (loop_read_line(line, (int)sizeof line) < 0) return bad || 1; /* the host went away */
    char* o = out;
    if (line[0] == 'C') {
      quadsmc_config cfg;
      char why[QUADSMC_ERROR_LEN];
      const int kind = line[1] == ' ' ? line[2] - '0' : -1;
      if (quadsmc_config_default((quadsmc_law_kind)kind, &cfg) != QUADSMC_OK ||
          quadsmc_create(&cfg, &storage, &ctl, why, sizeof why) != QUADSMC_OK) {
        ctl = 0;
        o = text_str(o, "ERR cannot create law ");
        *o++ = line[2];
      } else {
        o = text_str(o, "OK");
      }
    } else if (line[0] == 'K') {
      float v[10];
      quadsmc_estimator_config ec;
      char why[QUADSMC_ERROR_LEN];
      quadsmc_estimator_config_default(&ec);
      if (!get_floats(line, v, 10)) {
        o = text_str(o, "ERR malformed K");
        ++bad;
      } else {
        memcpy(ec.initial_position, v, 3 * sizeof(float));
        memcpy(ec.initial_velocity, v + 3, 3 * sizeof(float));
        memcpy(ec.initial_quaternion, v + 6, 4 * sizeof(float));
        if (quadsmc_estimator_create(&ec, &estimator_storage, &est, why, sizeof why) != QUADSMC_OK) {
          est = 0;
          o = text_str(text_str(o, "ERR "), why);
        } else {
          o = text_str(o, "OK");
        }
      }
    } else if ((line[0] == 'I' || line[0] == 'M' || line[0] == 'P') && !est) {
      o = text_str(o, "ERR no estimator: send K first");
      ++bad;
    } else if (line[0] == 'I') {
      float v[6];
      if (!get_floats(line, v, 6)) {
        o = text_str(o, "ERR malformed I");
        ++bad;
      } else {
        const uint32_t t0 = platform_ticks();
        const quadsmc_status st = quadsmc_estimator_imu(est, v, v + 3);
        const uint32_t ticks = (platform_ticks() - t0) & 0xFFFFFFu;
        o = text_uint(text_str(o, "I "), (unsigned long)st);
        *o++ = ' ';
        o = text_uint(o, ticks);
      }
    } else if (line[0] == 'M') {
      float v[3], nis = 0.0f;
      if (!get_floats(line, v, 3)) {
        o = text_str(o, "ERR malformed M");
        ++bad;
      } else {
        const quadsmc_status st = quadsmc_estimator_fuse(est, v, 0, 0, &nis);
        uint32_t u;
        memcpy(&u, &nis, sizeof u);
        o = text_uint(text_str(o, "M "), (unsigned long)st);
        *o++ = ' ';
        o = text_hex32(o, u);
      }
    } else if (line[0] == 'P' && ctl) {
      float v[14];
      if (!get_floats(line, v, 14)) {
        o = text_str(o, "ERR malformed P");
        ++bad;
      } else {
        quadsmc_state s;
        quadsmc_reference r;
        reference_of(v, &r);
        o = timed_update(o, ctl, est, &s, &r, v[12], v[13], &ticks_max, &updates);
      }
    } else if (line[0] == 'S' && ctl) {
      float v[27];
      const char* p = line + 1;
      for (int i = 0; i < 27 && p; ++i) p = get_float(p, &v[i]);
      if (!p) {
        o = text_str(o, "ERR malformed S");
        ++bad;
      } else {
        quadsmc_state s;
        quadsmc_reference r;
        memcpy(s.position, v, 3 * sizeof(float));
        memcpy(s.velocity, v + 3, 3 * sizeof(float));
        memcpy(s.quaternion, v + 6, 4 * sizeof(float));
        memcpy(s.body_rates, v + 10, 3 * sizeof(float));
        reference_of(v + 13, &r);
        o = timed_update(o, ctl, 0, &s, &r, v[25], v[26], &ticks_max, &updates);
      }
    } else if (line[0] == 'Q') {
      o = text_str(o, "E updates=");
      o = text_uint(o, updates);
      o = text_str(o, " ticks_max=");
      o = text_uint(o, ticks_max);
      o = text_str(o, " stack=");
      o = text_uint(o, platform_stack_used());
      o = text_str(o, " heap=");
      o = text_uint(o, platform_heap_bytes());
      *o++ = '\n';
      *o = 0;
      loop_write(out);
      return bad;
    } else {
      o = text_str(o, ctl ? "ERR unknown request" : "ERR no controller: send C <law> first");
      ++bad;
    }
    *o++ = '\n';
    *o = 0;
    loop_write(out);
  }
}
