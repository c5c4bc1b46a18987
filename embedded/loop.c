/* See loop.h. Requests (every float as 8 hex digits of its IEEE-754 bits, so nothing is lost in
 * the text, and no float parser is needed on the target):
 *   C <law>                    create the law's default controller (0 gftsmc .. 3 pid); "OK" or
 *                              "ERR <text>"
  *   S <27 floats>              one update: position[3] velocity[3] quaternion[4] (w, x, y, z)
 *                              body_rates[3], reference position[3] velocity[3] acceleration[3]
 *                              yaw yaw_rate yaw_acceleration, omega_r, dt; answers
 *                              "R <status> <U1> <U2> <U3> <U4> <ticks>" (status: quadsmc_status)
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

int loop_serve(void) {
  char line[512], out[160];
  quadsmc_controller* ctl = 0;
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
        quadsmc_command cmd;
        memcpy(s.position, v, 3 * sizeof(float));
        memcpy(s.velocity, v + 3, 3 * sizeof(float));
        memcpy(s.quaternion, v + 6, 4 * sizeof(float));
        memcpy(s.body_rates, v + 10, 3 * sizeof(float));
        memcpy(r.position, v + 13, 3 * sizeof(float));
        memcpy(r.velocity, v + 16, 3 * sizeof(float));
        memcpy(r.acceleration, v + 19, 3 * sizeof(float));
        r.yaw = v[22];
        r.yaw_rate = v[23];
        r.yaw_acceleration = v[24];
        memset(&cmd, 0, sizeof cmd);
        const uint32_t t0 = platform_ticks();
        const quadsmc_status st = quadsmc_update(ctl, &s, &r, v[25], v[26], &cmd);
        const uint32_t ticks = (platform_ticks() - t0) & 0xFFFFFFu;
        if (ticks > ticks_max) ticks_max = ticks;
        ++updates;
        o = text_str(o, "R ");
        o = text_uint(o, (unsigned long)st);
        for (int i = 0; i < 4; ++i) {
          uint32_t u;
          memcpy(&u, &cmd.U[i], sizeof u);
          *o++ = ' ';
          o = text_hex32(o, u);
        }
        *o++ = ' ';
        o = text_uint(o, ticks);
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
