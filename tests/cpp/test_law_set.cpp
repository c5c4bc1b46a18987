// Built with QUADSMC_LAWS=1 (GFTSMC alone, docs/embedding.md#law-set) and the firmware's flags: the
// compiled-in law flies as in every build, a kind left out is refused by validation with a message
// that says so, and its default configuration still exists to be refused.
#include <quadsmc/controller.hpp>
#include <quadsmc/defaults.hpp>
#include <quadsmc/simulation.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>

static_assert(QUADSMC_LAWS == 1, "this test is built with GFTSMC alone");

int main() {
  using namespace quadsmc;
  int passed = 0, failed = 0;
  const auto check = [&](bool ok, const char* what) {
    std::printf("%s: %s\n", ok ? "PASS" : "FAIL", what);
    ok ? ++passed : ++failed;
  };
  static_assert(compiled(LawKind::gftsmc) && !compiled(LawKind::smc) && !compiled(LawKind::indi) && !geometric_compiled());

  QuadParams<double> p;
  Controller<double> gftsmc(default_controller_config<double>(LawKind::gftsmc), p);
  check(gftsmc.validate().ok, "the compiled-in law validates");
  ReferenceSample<double> hover;
  ControlOutput<double> out;
  check(gftsmc.update(Vec12<double>::Zero(), hover, 0.0, 1e-3, out) == ControlStatus::ok &&
            std::fabs(out.U[0] - p.mass * p.gravity) < 1e-9 && out.U.tail<3>().norm() < 1e-12,
        "hover in equilibrium: U1 = m g, zero torques");

  for (LawKind k : {LawKind::smc, LawKind::pid, LawKind::indi, LawKind::se3}) {
    const Check c = Controller<double>(default_controller_config<double>(k), p).validate();
    char expected[128];
    std::snprintf(expected, sizeof expected, "position law %s is not compiled into this build (QUADSMC_LAWS = 0x1)", to_string(k));
    std::printf("  %s: %s\n", to_string(k), c.message);
    check(!c.ok && std::strstr(c.message, expected) != nullptr, "a kind left out is refused, naming QUADSMC_LAWS");
  }

  Scenario<double> sc;
  sc.duration = 7.0;
  const SimOutcome<double> r = simulate(sc, gftsmc, NoLog{});
  // the default set is tuned for the flight loop (docs/methods.md#flight-loop-study): in the ideal
  // loop it holds the paper's spiral to about 28 mm after the wind (README, quadsmc compare)
  check(r.status == SimStatus::ok && r.metrics.max_disturbance_error.head<3>().maxCoeff() < 0.04,
        "the paper scenario tracks within 4 cm after the wind");
  std::printf("%d passed, %d failed\n", passed, failed);
  return failed == 0 ? 0 : 1;
}
