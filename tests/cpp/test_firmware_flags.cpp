// Built with -fno-exceptions -fno-rtti: the headers a flight controller uses compile and run,
// validation reports through Check, and one control update gives hover thrust at hover.
#include <quadsmc/controller.hpp>
#include <quadsmc/defaults.hpp>
#include <quadsmc/mixing.hpp>
#include <quadsmc/plant.hpp>
#include <quadsmc/simulation.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>

int main() {
  using namespace quadsmc;
  int passed = 0, failed = 0;
  const auto check = [&](bool ok, const char* what) {
    std::printf("%s: %s\n", ok ? "PASS" : "FAIL", what);
    ok ? ++passed : ++failed;
  };

  QuadParams<float> bad;
  bad.mass = -1.0f;
  const Check c = validate(bad);
  check(!c.ok && std::strstr(c.message, "vehicle.mass") != nullptr, "validation without exceptions names the parameter");

  QuadParams<float> p;
  Controller<float> controller(default_controller_config<float>(LawKind::gftsmc), p);
  check(controller.validate().ok, "default controller validates");
  ReferenceSample<float> hover;  // at the origin, yaw 0, the vehicle at rest there
  ControlOutput<float> out;
  const ControlStatus st = controller.update(Vec12<float>::Zero(), hover, 0.0f, 1e-3f, out);
  check(st == ControlStatus::ok && std::fabs(out.U[0] - p.mass * p.gravity) < 1e-4f && out.U.tail<3>().norm() < 1e-6f,
        "hover in equilibrium: U1 = m g, zero torques");

  Vec12<float> nan_state = Vec12<float>::Zero();
  nan_state[0] = std::nanf("");
  check(controller.update(nan_state, hover, 0.0f, 1e-3f, out) == ControlStatus::invalid_input, "non-finite input is a status");

  Scenario<float> sc;
  sc.duration = 1.0f;
  const SimOutcome<float> r = simulate(sc, controller, NoLog{});
  check(r.status == SimStatus::ok && r.samples == sc.steps() + 1, "one second of the paper scenario in float");

  std::printf("%d passed, %d failed\n", passed, failed);
  return failed == 0 ? 0 : 1;
}
