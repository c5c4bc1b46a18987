// Footprint programs: each links the start-up code and one piece of the controller, fed with
// volatile inputs so nothing is optimised away. `size` of each minus `size` of the baseline
// (FOOTPRINT_LAW_none) is what that piece costs in .text, .data and .bss.
//   FOOTPRINT_LAW_gftsmc / ntsmc / smc / pid / stsmc   one law's evaluate() on three channels
//   FOOTPRINT_LAW_all                          Controller<float>::update: the dual loop, every law,
//                                              the composite and the geometric laws (chosen at run
//                                              time), inversion, filter, disturbance observers
//   FOOTPRINT_LAW_gftsmc_only                  the same built with QUADSMC_LAWS=1: GFTSMC alone
//   FOOTPRINT_LAW_c_api                        the whole C API: create/validate (messages) + update
//   FOOTPRINT_LAW_estimator                    the C API's state estimator: create + IMU + fusion + state
#include <stdint.h>

#if defined(FOOTPRINT_LAW_c_api) || defined(FOOTPRINT_LAW_estimator)
#include <quadsmc/quadsmc_c.h>
#elif !defined(FOOTPRINT_LAW_none)
#include <quadsmc/controller.hpp>
#include <quadsmc/defaults.hpp>
#endif

volatile float sink;
volatile float source = 0.01f;

extern "C" int main() {
#if defined(FOOTPRINT_LAW_none)
  sink = source;
#elif defined(FOOTPRINT_LAW_all) || defined(FOOTPRINT_LAW_gftsmc_only)
  using namespace quadsmc;
  const float in = source;  // the kind from a volatile, so that no law's code can be proven unused
  static Controller<float> ctl(default_controller_config<float>(static_cast<LawKind>(static_cast<int>(in) % 10)),
                               QuadParams<float>());
  Vec12<float> x = Vec12<float>::Constant(in);
  ReferenceSample<float> r;
  r.position.setConstant(in);
  ControlOutput<float> out;
  ctl.update(x, r, in, 1e-3f, out);
  sink = out.U.sum();
#elif defined(FOOTPRINT_LAW_c_api)
  static quadsmc_storage storage;
  quadsmc_config cfg;
  quadsmc_config_default(static_cast<quadsmc_law_kind>(static_cast<int>(source) & 3), &cfg);
  quadsmc_controller* ctl = nullptr;
  char error[QUADSMC_ERROR_LEN];
  if (quadsmc_create(&cfg, &storage, &ctl, error, sizeof error) != QUADSMC_OK) return 1;
  quadsmc_state s = {{source, 0, 0}, {0, 0, 0}, {1, 0, 0, 0}, {0, 0, 0}};
  quadsmc_reference r = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, 0, 0, 0};
  quadsmc_command cmd;
  quadsmc_update(ctl, &s, &r, 0.0f, 1e-3f, &cmd);
  sink = cmd.U[0];
#elif defined(FOOTPRINT_LAW_estimator)
  static quadsmc_estimator_storage storage;
  quadsmc_estimator_config cfg;
  quadsmc_estimator_config_default(&cfg);
  cfg.latency_ticks = static_cast<int>(source);
  quadsmc_estimator* est = nullptr;
  char error[QUADSMC_ERROR_LEN];
  if (quadsmc_estimator_create(&cfg, &storage, &est, error, sizeof error) != QUADSMC_OK) return 1;
  const float g[3] = {source, 0, 0}, a[3] = {0, 0, 9.81f}, p[3] = {source, 0, 0};
  quadsmc_estimator_imu(est, g, a);
  quadsmc_estimator_fuse(est, p, nullptr, nullptr, nullptr);
  quadsmc_state s;
  quadsmc_estimator_state(est, &s);
  sink = s.position[0];
#else
  using namespace quadsmc;
  const float in = source;
  Vec3<float> e = Vec3<float>::Constant(in), de = Vec3<float>::Constant(in), v, s;
#if defined(FOOTPRINT_LAW_gftsmc)
  static GFTSMC<float> law;
  law.evaluate(e, de, v, s);
#elif defined(FOOTPRINT_LAW_ntsmc)
  static NTSMC<float> law;
  law.evaluate(e, de, v, s);
#elif defined(FOOTPRINT_LAW_smc)
  static SMC<float> law;
  law.evaluate(e, de, v, s);
#elif defined(FOOTPRINT_LAW_pid)
  static PID<float> law;
  Vec3<float> integral = Vec3<float>::Zero();
  law.evaluate(e, de, 1e-3f, integral, v);
#elif defined(FOOTPRINT_LAW_stsmc)
  static STSMC<float> law;
  static Vec3<float> twist = Vec3<float>::Zero();
  law.evaluate(e, de, 1e-3f, twist, v, s);
#endif
  sink = v.sum();
#endif
  return 0;
}
