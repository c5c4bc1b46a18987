/* The C API (quadsmc/quadsmc_c.h) from a C99 program built against an installed quadsmc
 * (target quadsmc::c_api): create the default GFTSMC controller, reject a bad configuration by
 * name, and run one update from a flight stack's view of a hovering vehicle.
 *   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH="$(python -m quadsmc --cmake-prefix)"
 *   cmake --build build-examples && build-examples/02_c_api */
#include <stdio.h>

#include <quadsmc/quadsmc_c.h>

int main(void) {
  static quadsmc_storage mem;
  quadsmc_controller* ctl = 0;
  quadsmc_config cfg;
  char why[QUADSMC_ERROR_LEN];

  quadsmc_config_default(QUADSMC_GFTSMC, &cfg);
  cfg.position.gftsmc.gamma2[1] = 1.5f; /* outside (0, 1): refused with its name */
  if (quadsmc_create(&cfg, &mem, &ctl, why, sizeof why) != QUADSMC_INVALID_CONFIG) return 1;
  printf("refused: %s\n", why);

  /* a tuned set by name: the ideal loop's robust one; a name no preset has is refused */
  if (quadsmc_config_preset(QUADSMC_GFTSMC, "fast", &cfg) != QUADSMC_INVALID_ARGUMENT) return 1;
  if (quadsmc_config_preset(QUADSMC_GFTSMC, "robust", &cfg) != QUADSMC_OK) return 1;
  printf("robust preset: position alpha %.6g, observer %.6g rad/s\n", cfg.position.gftsmc.alpha[0], cfg.position_observer_bandwidth);

  quadsmc_config_default(QUADSMC_GFTSMC, &cfg);
  printf("default preset: position alpha %.6g, observer %.6g rad/s\n", cfg.position.gftsmc.alpha[0], cfg.position_observer_bandwidth);
  if (quadsmc_create(&cfg, &mem, &ctl, why, sizeof why) != QUADSMC_OK) {
    printf("%s\n", why);
    return 1;
  }
  /* hovering 0.1 m below the set point, level, at rest */
  const quadsmc_state s = {{0.0f, 0.0f, -0.1f}, {0.0f, 0.0f, 0.0f}, {1.0f, 0.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.0f}};
  const quadsmc_reference ref = {{0.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.0f}, 0.0f, 0.0f, 0.0f};
  quadsmc_command cmd;
  const quadsmc_status st = quadsmc_update(ctl, &s, &ref, 0.0f, 1e-3f, &cmd);
  printf("status %d: U = %.6g %.6g %.6g %.6g\n", (int)st, cmd.U[0], cmd.U[1], cmd.U[2], cmd.U[3]);
  return st == QUADSMC_OK ? 0 : 1;
}
