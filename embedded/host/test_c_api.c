/* The C API from plain C99: defaults, validation messages naming the parameter, the hover
 * equilibrium through the quaternion adapter, statuses for bad input, and a command that a
 * refused update leaves untouched. Prints "N passed, M failed". */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <quadsmc/quadsmc_c.h>

static int passed, failed;
static void check(int ok, const char* what) {
  printf("%s: %s\n", ok ? "PASS" : "FAIL", what);
  if (ok) ++passed; else ++failed;
}

int main(void) {
  quadsmc_config cfg;
  char error[QUADSMC_ERROR_LEN];
  static quadsmc_storage storage;
  quadsmc_controller* ctl = NULL;
  int kind;
  for (kind = 0; kind <= QUADSMC_STSMC; ++kind) {
    check(quadsmc_config_default((quadsmc_law_kind)kind, &cfg) == QUADSMC_OK && cfg.position.kind == kind &&
              quadsmc_validate(&cfg, error, sizeof error) == QUADSMC_OK,
          "every default configuration validates");
  }
  check(quadsmc_config_default((quadsmc_law_kind)7, &cfg) == QUADSMC_INVALID_ARGUMENT, "unknown law kind refused");

  quadsmc_config_default(QUADSMC_GFTSMC, &cfg);
  cfg.vehicle.mass = -1.0f;
  check(quadsmc_validate(&cfg, error, sizeof error) == QUADSMC_INVALID_CONFIG && strstr(error, "mass") != NULL &&
            strstr(error, "> 0") != NULL,
        "a negative mass is refused with the parameter and its range");
  printf("  message: %s\n", error);
  quadsmc_config_default(QUADSMC_GFTSMC, &cfg);
  cfg.attitude.gftsmc.gamma2[2] = 1.2f;
  check(quadsmc_create(&cfg, &storage, &ctl, error, sizeof error) == QUADSMC_INVALID_CONFIG &&
            strstr(error, "attitude.gftsmc.gamma2[2] must be in (0, 1)") != NULL,
        "an exponent out of range is refused by create, naming loop, parameter and axis");
  printf("  message: %s\n", error);
  quadsmc_config_default(QUADSMC_SMC, &cfg);
  cfg.max_pitch = 2.0f;
  check(quadsmc_validate(&cfg, error, sizeof error) == QUADSMC_INVALID_CONFIG && strstr(error, "max_pitch") != NULL,
        "max_pitch beyond pi/2 is refused");
  cfg.max_pitch = 1.5f;
  cfg.position.kind = 9;
  check(quadsmc_validate(&cfg, error, sizeof error) == QUADSMC_INVALID_ARGUMENT, "an unknown loop kind is refused");
  check(quadsmc_create(NULL, &storage, &ctl, error, sizeof error) == QUADSMC_INVALID_ARGUMENT &&
            quadsmc_create(&cfg, NULL, &ctl, error, sizeof error) == QUADSMC_INVALID_ARGUMENT,
        "null pointers are refused");

  for (kind = 0; kind <= QUADSMC_STSMC; ++kind) {
    quadsmc_config_default((quadsmc_law_kind)kind, &cfg);
    check(quadsmc_create(&cfg, &storage, &ctl, error, sizeof error) == QUADSMC_OK && ctl != NULL, "create");
    quadsmc_state s = {{0, 0, 0}, {0, 0, 0}, {1, 0, 0, 0}, {0, 0, 0}};
    quadsmc_reference r = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, 0, 0, 0};
    quadsmc_command cmd;
    check(quadsmc_update(ctl, &s, &r, 0.0f, 1e-3f, &cmd) == QUADSMC_OK &&
              fabsf(cmd.U[0] - cfg.vehicle.mass * cfg.vehicle.gravity) < 1e-4f && fabsf(cmd.U[1]) < 1e-6f &&
              fabsf(cmd.U[2]) < 1e-6f && fabsf(cmd.U[3]) < 1e-6f,
          "hover in equilibrium through the quaternion adapter: U1 = m g, no torques");
    /* yaw 0.5 rad as a quaternion about z: the controller sees psi = 0.5 */
    s.quaternion[0] = cosf(0.25f);
    s.quaternion[3] = sinf(0.25f);
    r.yaw = 0.5f;
    check(quadsmc_update(ctl, &s, &r, 0.0f, 1e-3f, &cmd) == QUADSMC_OK && fabsf(cmd.euler[2] - 0.5f) < 1e-6f &&
              fabsf(cmd.U[3]) < 1e-5f,
          "a yawed quaternion is read as psi, and matching the reference needs no yaw torque");
    const quadsmc_command before = cmd;
    quadsmc_state bad = s;
    bad.quaternion[0] = 2.0f;
    check(quadsmc_update(ctl, &bad, &r, 0.0f, 1e-3f, &cmd) == QUADSMC_NOT_UNIT_QUATERNION, "non-unit quaternion");
    bad = s;
    bad.velocity[1] = NAN;
    check(quadsmc_update(ctl, &bad, &r, 0.0f, 1e-3f, &cmd) == QUADSMC_INVALID_INPUT, "NaN measurement");
    check(quadsmc_update(ctl, &s, &r, INFINITY, 1e-3f, &cmd) == QUADSMC_INVALID_INPUT &&
              quadsmc_update(ctl, &s, &r, 0.0f, 0.0f, &cmd) == QUADSMC_INVALID_INPUT,
          "non-finite rotor speed and zero dt");
    bad = s; /* pitch 1.55 rad about y */
    bad.quaternion[0] = cosf(0.775f);
    bad.quaternion[1] = 0;
    bad.quaternion[2] = sinf(0.775f);
    bad.quaternion[3] = 0;
    check(quadsmc_update(ctl, &bad, &r, 0.0f, 1e-3f, &cmd) == QUADSMC_NEAR_SINGULARITY, "near the Euler singularity");
    check(memcmp(&before, &cmd, sizeof cmd) == 0, "a refused update leaves the command as it was");
  }
  check(sizeof(quadsmc_storage) == QUADSMC_STORAGE_BYTES, "storage size is the documented one");
  check(strcmp(quadsmc_status_text(QUADSMC_NEAR_SINGULARITY), "pitch beyond max_pitch: Euler rates undefined") == 0,
        "readable status text");
  printf("%d passed, %d failed\n", passed, failed);
  return failed == 0 ? 0 : 1;
}
