// The library instantiated on float: the paper scenario tracks as with double.
#include <quadsmc/quadsmc.hpp>

#include <cmath>
#include <cstdio>

template <class T> quadsmc::SimOutcome<T> run(quadsmc::LawKind kind) {
  quadsmc::Scenario<T> sc;
  quadsmc::Controller<T> controller(quadsmc::default_controller_config<T>(kind), sc.vehicle);
  if (!quadsmc::validate(sc) || !controller.validate()) std::printf("invalid set-up\n");
  return quadsmc::simulate(sc, controller, quadsmc::NoLog{});
}

int main() {
  using namespace quadsmc;
  int passed = 0, failed = 0;
  for (LawKind kind : {LawKind::gftsmc, LawKind::ntsmc, LawKind::smc, LawKind::pid}) {
    const SimOutcome<double> d = run<double>(kind);
    const SimOutcome<float> f = run<float>(kind);
    bool ok = d.status == SimStatus::ok && f.status == SimStatus::ok;
    double worst_settle = 0, worst_err = 0;
    for (int i = 0; i < 4; ++i) {
      const double sd = d.metrics.settling_time[i], sf = f.metrics.settling_time[i];
      // Settling times agree to 20 ms (float rounding moves the band crossing a little);
      // both infinite counts as agreement.
      if (std::isfinite(sd) || std::isfinite(sf)) worst_settle = std::fmax(worst_settle, std::fabs(sd - sf));
      if (i < 3) {
        const double ed = d.metrics.max_disturbance_error[i], ef = f.metrics.max_disturbance_error[i];
        worst_err = std::fmax(worst_err, std::fabs(ed - ef) / ed);
      }
    }
    ok = ok && worst_settle <= 0.02 && worst_err <= 0.02;
    std::printf("%s: float vs double, %s: settling differs by %.3g s, disturbance error by %.3g %%\n", ok ? "PASS" : "FAIL",
                to_string(kind), worst_settle, 100 * worst_err);
    ok ? ++passed : ++failed;
  }
  std::printf("%d passed, %d failed\n", passed, failed);
  return failed == 0 ? 0 : 1;
}
