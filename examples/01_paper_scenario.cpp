// Runs the paper scenario (docs/design.md#simulation) with one controller kind and prints its metrics.
// Usage: 01_paper_scenario [gftsmc|ntsmc|smc|pid] [paper|rigid_body] [duration_s]
#include <quadsmc/quadsmc.hpp>

#include <cstdio>
#include <cstdlib>
#include <cstring>

int main(int argc, char** argv) {
  using namespace quadsmc;
  LawKind kind = LawKind::gftsmc;
  const char* kind_name = argc > 1 ? argv[1] : "gftsmc";
  if (!std::strcmp(kind_name, "ntsmc")) kind = LawKind::ntsmc;
  else if (!std::strcmp(kind_name, "smc")) kind = LawKind::smc;
  else if (!std::strcmp(kind_name, "pid")) kind = LawKind::pid;
  else if (std::strcmp(kind_name, "gftsmc") != 0) {
    std::fprintf(stderr, "unknown controller '%s' (gftsmc, ntsmc, smc, pid)\n", kind_name);
    return 2;
  }

  Scenario<double> scenario;  // the defaults are the paper scenario
  if (argc > 2 && !std::strcmp(argv[2], "rigid_body")) scenario.plant = PlantModel::rigid_body;
  if (argc > 3) scenario.duration = std::strtod(argv[3], nullptr);  // validated below
  Controller<double> controller(default_controller_config<double>(kind), scenario.vehicle);

  // Validate once at set-up; the time loop itself never fails by exception.
  for (const Check& c : {validate(scenario), controller.validate()}) {
    if (!c) {
      std::fprintf(stderr, "invalid configuration: %s\n", c.message);
      return 2;
    }
  }

  const SimOutcome<double> r = simulate(scenario, controller, NoLog{});
  const Metrics<double>& m = r.metrics;
  std::printf("controller %s plant %s status %s stop_time %.17g\n", to_string(kind), to_string(scenario.plant),
              r.status == SimStatus::ok ? "ok" : "diverged", r.stop_time);
  const char* channel[4] = {"x", "y", "z", "yaw"};
  for (int i = 0; i < 4; ++i)
    std::printf("%s settling_time %.17g max_disturbance_error %.17g rmse %.17g\n", channel[i], m.settling_time[i],
                m.max_disturbance_error[i], m.rmse[i]);
  for (int i = 0; i < 4; ++i) std::printf("U%d control_variation %.17g peak %.17g\n", i + 1, m.control_variation[i], m.peak_abs_U[i]);
  std::printf("peak_rotor_speed %.17g\n", m.peak_rotor_speed);
  return r.status == SimStatus::ok ? 0 : 1;
}
