// A user's law (examples/my_law.hpp) in the library's dual loop: the paper scenario with the
// position and attitude loops on TanhSMC, in the scalar closed loop, and four vehicles of
// different masses in one pack of the batch engine, each lane checked against its scalar run.
// Prints one line per run and exits 1 if a lane and its scalar run differ by more than 1e-9.
#include <quadsmc/batch.hpp>

#include <cmath>
#include <cstdio>

#include "my_law.hpp"

int main() {
  using namespace quadsmc;
  using Law = mylaws::TanhSMC<double>;
  using Ctl = Controller<double, Law>;

  ControllerConfig<double, Law> cfg;  // the library's inversion and command filter, the user's law
  cfg.position.c = Vec3<double>::Constant(3.0), cfg.position.k = Vec3<double>::Constant(2.0);
  cfg.position.eta = Vec3<double>::Constant(2.0), cfg.position.phi = Vec3<double>::Constant(0.05);
  cfg.attitude.c = Vec3<double>::Constant(12.0), cfg.attitude.k = Vec3<double>::Constant(20.0);
  cfg.attitude.eta = Vec3<double>::Constant(5.0), cfg.attitude.phi = Vec3<double>::Constant(0.05);

  Scenario<double> paper;  // the defaults are the paper scenario
  Ctl controller(cfg, paper.vehicle);  // the controller keeps the nominal vehicle model
  for (const Check& c : {validate(paper), controller.validate()}) {
    if (!c) {
      std::fprintf(stderr, "invalid configuration: %s\n", c.message);
      return 2;
    }
  }
  ControllerConfig<double, Law> bad = cfg;
  bad.attitude.phi[2] = 0.0;
  std::printf("a bad gain is refused by name: %s\n", Ctl(bad, paper.vehicle).validate().message);

  // Four plants, 10 % lighter to 20 % heavier than the model, in the scalar loop and in one pack.
  const double factors[4] = {0.9, 1.0, 1.1, 1.2};
  Scenario<double> scenarios[4];
  const Scenario<double>* sp[4];
  const Ctl* cp[4];
  SimOutcome<double> scalar[4], packed[4];
  for (int i = 0; i < 4; ++i) {
    scenarios[i] = paper;
    scenarios[i].vehicle.mass = factors[i] * paper.vehicle.mass;
    sp[i] = &scenarios[i];
    cp[i] = &controller;
    Ctl c = controller;
    scalar[i] = simulate(scenarios[i], c, NoLog{});
  }
  run_packed<simd::Pack<2>, mylaws::TanhSMC>(sp, cp, 4, packed);  // two packs of two lanes

  int failed = 0;
  for (int i = 0; i < 4; ++i) {
    const Metrics<double>& m = scalar[i].metrics;
    double worst = 0;
    for (int ch = 0; ch < 3; ++ch) {
      const double a = m.max_disturbance_error[ch], b = packed[i].metrics.max_disturbance_error[ch];
      worst = std::fmax(worst, std::fabs(a - b) / std::fmax(std::fabs(a), 1e-12));
    }
    const bool ok = scalar[i].status == SimStatus::ok && packed[i].status == SimStatus::ok && worst <= 1e-9;
    failed += ok ? 0 : 1;
    std::printf("mass x%.1f: %s, max error after the wind x %.3f y %.3f z %.3f mm; batch lane vs scalar %.2g relative %s\n",
                factors[i], scalar[i].status == SimStatus::ok ? "ok" : "diverged", 1e3 * m.max_disturbance_error[0],
                1e3 * m.max_disturbance_error[1], 1e3 * m.max_disturbance_error[2], worst, ok ? "ok" : "FAIL");
  }
  return failed ? 1 : 0;
}
