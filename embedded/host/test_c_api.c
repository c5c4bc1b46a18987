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

/* A standard normal sample from a fixed linear congruential sequence (Box-Muller), so the test
 * is the same on every machine. */
static unsigned long long lcg = 12345u;
static float uniform01(void) {
  lcg = lcg * 6364136223846793005ull + 1442695040888963407ull;
  return ((float)(lcg >> 40) + 0.5f) / 16777216.0f;
}
static float normal(void) { return sqrtf(-2.0f * logf(uniform01())) * cosf(6.2831853f * uniform01()); }

/* The state estimator (docs/theory.md#kalman-filter) from C: defaults, errors naming the struct's field,
 * a hover with the BMI088's noise and motion capture 10 ms late, a wild sample refused, and the
 * estimate feeding the controller. */
static void estimator_checks(void) {
  quadsmc_estimator_config ec;
  static quadsmc_estimator_storage es;
  quadsmc_estimator* est = NULL;
  char why[QUADSMC_ERROR_LEN];
  quadsmc_estimator_config_default(&ec);
  check(quadsmc_estimator_create(&ec, &es, &est, why, sizeof why) == QUADSMC_OK && est != NULL, "estimator: the default creates");
  ec.gyro_noise_density = -1.0f;
  check(quadsmc_estimator_create(&ec, &es, &est, why, sizeof why) == QUADSMC_INVALID_CONFIG &&
            strstr(why, "quadsmc_estimator_config.gyro_noise_density must be finite and >= 0") != NULL,
        "estimator: a negative noise density is refused, naming the field");
  printf("  message: %s\n", why);
  quadsmc_estimator_config_default(&ec);
  ec.latency_ticks = 300;
  check(quadsmc_estimator_create(&ec, &es, &est, why, sizeof why) == QUADSMC_INVALID_CONFIG &&
            strstr(why, "quadsmc_estimator_config.latency_ticks") != NULL,
        "estimator: a latency beyond the delay line is refused");
  quadsmc_estimator_config_default(&ec);
  ec.source = 5;
  check(quadsmc_estimator_create(&ec, &es, &est, why, sizeof why) == QUADSMC_INVALID_ARGUMENT, "estimator: an unknown source");

  quadsmc_estimator_config_default(&ec);
  quadsmc_estimator_create(&ec, &es, &est, why, sizeof why);
  {
    const float h = 1.0f / ec.imu_rate, sg = ec.gyro_noise_density / sqrtf(h), sa = ec.accel_noise_density / sqrtf(h);
    const float bias[3] = {0.004f, -0.003f, 0.002f}; /* a gyro offset the filter must find */
    float worst = 0.0f, nis = 0.0f, nis_sum = 0.0f;
    int tick, fused = 0, bad = 0, i;
    quadsmc_state s;
    for (tick = 1; tick <= 4000; ++tick) {
      float g[3], a[3];
      for (i = 0; i < 3; ++i) g[i] = bias[i] + sg * normal(), a[i] = sa * normal();
      a[2] += 9.81f;
      bad += quadsmc_estimator_imu(est, g, a) != QUADSMC_OK;
      /* a motion-capture sample every 10 ticks, handed over 10 ticks (its latency) after it was taken */
      if (tick > ec.latency_ticks && (tick - ec.latency_ticks) % 10 == 0) {
        float p[3];
        for (i = 0; i < 3; ++i) p[i] = ec.position_noise * normal();
        bad += quadsmc_estimator_fuse(est, p, NULL, NULL, &nis) != QUADSMC_OK;
        nis_sum += nis, ++fused;
      }
      if (tick > 1000) {
        quadsmc_estimator_state(est, &s);
        for (i = 0; i < 3; ++i) worst = fabsf(s.position[i]) > worst ? fabsf(s.position[i]) : worst;
      }
    }
    check(bad == 0 && worst < 2e-3f, "estimator: a noisy hover is held within 2 mm");
    check(nis_sum / fused > 1.5f && nis_sum / fused < 5.0f, "estimator: the mean NIS is near its 3 degrees of freedom");
    printf("  worst %.3g m, mean NIS %.3g over %d samples, gyro rate %.3g %.3g %.3g\n", worst, nis_sum / fused, fused, s.body_rates[0],
           s.body_rates[1], s.body_rates[2]);
    check(fabsf(s.body_rates[0]) < 0.05f && fabsf(s.body_rates[1]) < 0.05f, "estimator: the body rate has its bias removed");
    {
      float far[3] = {0.5f, 0.0f, 0.0f};
      quadsmc_state before, after;
      quadsmc_estimator_state(est, &before);
      check(quadsmc_estimator_fuse(est, far, NULL, NULL, &nis) == QUADSMC_MEASUREMENT_REFUSED && nis > 16.0f,
            "estimator: a sample half a metre off is refused");
      quadsmc_estimator_state(est, &after);
      check(memcmp(&before, &after, sizeof before) == 0, "estimator: a refused sample leaves the estimate as it was");
    }
    {
      quadsmc_config cfg;
      quadsmc_controller* ctl = NULL;
      static quadsmc_storage storage;
      quadsmc_reference r = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, 0, 0, 0};
      quadsmc_command cmd;
      quadsmc_config_default(QUADSMC_PID, &cfg);
      quadsmc_create(&cfg, &storage, &ctl, why, sizeof why);
      quadsmc_estimator_state(est, &s);
      check(quadsmc_update(ctl, &s, &r, 0.0f, 2e-3f, &cmd) == QUADSMC_OK &&
                fabsf(cmd.U[0] - cfg.vehicle.mass * cfg.vehicle.gravity) < 0.05f * cfg.vehicle.mass * cfg.vehicle.gravity,
            "estimator: its state feeds quadsmc_update, which holds the hover");
    }
  }
  quadsmc_estimator_config_default(&ec);
  ec.source = QUADSMC_SOURCE_GNSS;
  ec.velocity_noise = 0.05f;
  quadsmc_estimator_create(&ec, &es, &est, why, sizeof why);
  {
    float p[3] = {0, 0, 0};
    check(quadsmc_estimator_fuse(est, p, NULL, NULL, NULL) == QUADSMC_INVALID_ARGUMENT, "estimator: a GNSS sample needs its velocity");
  }
}

int main(void) {
  quadsmc_config cfg;
  char error[QUADSMC_ERROR_LEN];
  static quadsmc_storage storage;
  quadsmc_controller* ctl = NULL;
  static const int kinds[] = {QUADSMC_GFTSMC, QUADSMC_NTSMC, QUADSMC_SMC, QUADSMC_PID, QUADSMC_STSMC, QUADSMC_MELLINGER, QUADSMC_SE3,
                              QUADSMC_INDI, QUADSMC_L1};
  const int n_kinds = (int)(sizeof kinds / sizeof kinds[0]);
  int k, kind;
  for (k = 0; k < n_kinds; ++k) {
    kind = kinds[k];
    check(quadsmc_config_default((quadsmc_law_kind)kind, &cfg) == QUADSMC_OK && cfg.position.kind == kind &&
              quadsmc_validate(&cfg, error, sizeof error) == QUADSMC_OK,
          "every default configuration validates");
  }
  check(quadsmc_config_default((quadsmc_law_kind)5, &cfg) == QUADSMC_INVALID_ARGUMENT &&
            quadsmc_config_default((quadsmc_law_kind)10, &cfg) == QUADSMC_INVALID_ARGUMENT,
        "unknown law kinds refused (5, the composite law, is not in the C API)");
  quadsmc_config_default(QUADSMC_MELLINGER, &cfg);
  cfg.attitude.kind = QUADSMC_GFTSMC;
  check(quadsmc_validate(&cfg, error, sizeof error) == QUADSMC_INVALID_CONFIG && strstr(error, "runs both loops") != NULL,
        "a geometric law in one loop only is refused, with the reason");
  printf("  message: %s\n", error);

  quadsmc_config_default(QUADSMC_GFTSMC, &cfg);
  cfg.vehicle.mass = -1.0f;
  check(quadsmc_validate(&cfg, error, sizeof error) == QUADSMC_INVALID_CONFIG && strncmp(error, "vehicle.mass ", 13) == 0 &&
            strstr(error, "> 0") != NULL,
        "a negative mass is refused, named as the struct spells it (vehicle.mass), with its range");
  printf("  message: %s\n", error);
  quadsmc_config_default(QUADSMC_GFTSMC, &cfg);
  cfg.attitude.gftsmc.gamma2[2] = 1.2f;
  check(quadsmc_create(&cfg, &storage, &ctl, error, sizeof error) == QUADSMC_INVALID_CONFIG &&
            strstr(error, "attitude.gftsmc.gamma2[2] must be in (0, 1)") != NULL,
        "an exponent out of range is refused by create, naming loop, parameter and axis");
  printf("  message: %s\n", error);
  quadsmc_config_default(QUADSMC_GFTSMC, &cfg);
  cfg.max_tilt = 2.0f;
  check(quadsmc_validate(&cfg, error, sizeof error) == QUADSMC_INVALID_CONFIG && strncmp(error, "max_tilt must be", 16) == 0,
        "a controller option is named as the struct spells it (max_tilt)");
  quadsmc_config_default(QUADSMC_SMC, &cfg);
  cfg.max_pitch = 2.0f;
  check(quadsmc_validate(&cfg, error, sizeof error) == QUADSMC_INVALID_CONFIG && strstr(error, "max_pitch") != NULL,
        "max_pitch beyond pi/2 is refused");
  cfg.max_pitch = 1.5f;
  cfg.position.kind = 10;
  check(quadsmc_validate(&cfg, error, sizeof error) == QUADSMC_INVALID_ARGUMENT, "an unknown loop kind is refused");
  check(quadsmc_create(NULL, &storage, &ctl, error, sizeof error) == QUADSMC_INVALID_ARGUMENT &&
            quadsmc_create(&cfg, NULL, &ctl, error, sizeof error) == QUADSMC_INVALID_ARGUMENT,
        "null pointers are refused");

  for (k = 0; k < n_kinds; ++k) {
    kind = kinds[k];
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
  {
    /* the two loops called apart, at one rate, give quadsmc_update's command bit for bit */
    static quadsmc_storage a_mem, b_mem;
    quadsmc_controller *a = NULL, *b = NULL;
    quadsmc_state s = {{0.01f, -0.02f, 0.0f}, {0.1f, 0, 0}, {1, 0, 0, 0}, {0.05f, 0, 0}};
    quadsmc_reference r = {{0.5f, 0, 1}, {0.2f, 0.1f, 0}, {0, 0, 0}, 0.1f, 0, 0};
    quadsmc_command ca, cb;
    int k, same = 1;
    quadsmc_config_default(QUADSMC_GFTSMC, &cfg);
    quadsmc_create(&cfg, &a_mem, &a, error, sizeof error);
    quadsmc_create(&cfg, &b_mem, &b, error, sizeof error);
    check(quadsmc_update_attitude(b, &s, 0.0f, 2e-3f, &cb) == QUADSMC_INVALID_ARGUMENT,
          "the attitude loop alone before any position update is refused");
    for (k = 0; k < 20; ++k) {
      s.position[0] += 1e-3f;
      quadsmc_update(a, &s, &r, 0.0f, 2e-3f, &ca);
      quadsmc_update_position(b, &s, &r, 2e-3f);
      quadsmc_update_attitude(b, &s, 0.0f, 2e-3f, &cb);
      same = same && memcmp(ca.U, cb.U, sizeof ca.U) == 0;
    }
    check(same, "update_position + update_attitude at one rate equal quadsmc_update bit for bit");
    /* at two rates the attitude loop runs on between position updates, on the held thrust */
    quadsmc_update_position(b, &s, &r, 1e-2f);
    quadsmc_update_attitude(b, &s, 0.0f, 2e-3f, &cb);
    ca = cb;
    s.body_rates[0] = 0.3f;
    check(quadsmc_update_attitude(b, &s, 0.0f, 2e-3f, &cb) == QUADSMC_OK && cb.U[0] == ca.U[0] && cb.U[1] != ca.U[1],
          "between position updates the thrust is held and the attitude command moves");
  }
  {
    /* INDI's motor-speed feedback: measured rotor speeds replace the actuator model's applied thrust; at
       hover speeds the next update holds hover, faster rotors that do not accelerate the vehicle call for more */
    static quadsmc_storage a_mem, b_mem;
    quadsmc_controller *a = NULL, *b = NULL;
    quadsmc_state s = {{0, 0, 0}, {0, 0, 0}, {1, 0, 0, 0}, {0, 0, 0}};
    quadsmc_reference r = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, 0, 0, 0};
    quadsmc_command ca, cb;
    const float hover = sqrtf(cfg.vehicle.mass * cfg.vehicle.gravity / (4.0f * cfg.vehicle.thrust_coeff));
    const float at_hover[4] = {hover, hover, hover, hover}, faster[4] = {1.1f * hover, 1.1f * hover, 1.1f * hover, 1.1f * hover};
    const float negative[4] = {hover, -1.0f, hover, hover};
    int j;
    quadsmc_config_default(QUADSMC_INDI, &cfg);
    for (j = 0; j < 3; ++j) cfg.position.indi.rotor_feedback[j] = cfg.attitude.indi.rotor_feedback[j] = 1.0f;
    check(quadsmc_create(&cfg, &a_mem, &a, error, sizeof error) == QUADSMC_OK &&
              quadsmc_create(&cfg, &b_mem, &b, error, sizeof error) == QUADSMC_OK,
          "INDI with rotor feedback is created");
    quadsmc_update(a, &s, &r, 0.0f, 1e-3f, &ca);
    quadsmc_update(b, &s, &r, 0.0f, 1e-3f, &cb);
    check(quadsmc_measure_rotor_speeds(a, at_hover) == QUADSMC_OK && quadsmc_measure_rotor_speeds(b, faster) == QUADSMC_OK,
          "measured rotor speeds are taken");
    quadsmc_update(a, &s, &r, 0.0f, 1e-3f, &ca);
    quadsmc_update(b, &s, &r, 0.0f, 1e-3f, &cb);
    check(fabsf(ca.U[0] - cfg.vehicle.mass * cfg.vehicle.gravity) < 1e-4f && cb.U[0] > ca.U[0],
          "rotors at hover speed hold hover; rotors 10 % faster with no acceleration measured mean a force pushing "
          "down, and the next command is larger");
    check(quadsmc_measure_rotor_speeds(a, negative) == QUADSMC_INVALID_INPUT &&
              quadsmc_measure_rotor_speeds(NULL, at_hover) == QUADSMC_INVALID_ARGUMENT,
          "a negative speed and a null controller are refused");
    cfg.position.indi.rotor_feedback[1] = 1.5f;
    check(quadsmc_validate(&cfg, error, sizeof error) == QUADSMC_INVALID_CONFIG &&
              strstr(error, "position.indi.rotor_feedback[1] must be in [0, 1]") != NULL,
          "a feedback share above 1 is refused, named");
    printf("  message: %s\n", error);
  }
  estimator_checks();
  printf("%d passed, %d failed\n", passed, failed);
  return failed == 0 ? 0 : 1;
}
