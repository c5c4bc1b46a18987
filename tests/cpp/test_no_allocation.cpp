// Counts every global operator new while the controller and the RK4 loop run: must stay zero.
#include <quadsmc/quadsmc.hpp>

#include <cstdio>
#include <cstdlib>
#include <new>

static long long g_allocations = 0;

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

int main() {
  using namespace quadsmc;
  int failed = 0, passed = 0;
  const auto check = [&](bool ok, const char* what, long long count) {
    std::printf("%s: %s (%lld allocations)\n", ok ? "PASS" : "FAIL", what, count);
    ok ? ++passed : ++failed;
  };
  for (LawKind kind : {LawKind::gftsmc, LawKind::ntsmc, LawKind::smc, LawKind::pid}) {
    for (PlantModel plant : {PlantModel::paper, PlantModel::rigid_body}) {
      for (ActuatorModel act : {ActuatorModel::ideal, ActuatorModel::rotors}) {
        Scenario<double> sc;  // set-up may allocate; what follows must not
        sc.plant = plant;
        sc.actuators.model = act;
        sc.actuators.motor_time_constant = act == ActuatorModel::rotors ? 0.02 : 0.0;
        sc.duration = 6.0;  // covers the disturbance onset at 5 s
        Controller<double> controller(default_controller_config<double>(kind), sc.vehicle);
        long long logged = 0;
        auto sink = [&logged](const LogSample<double>& s) { logged += s.t >= 0; };

        const long long before = g_allocations;
        const SimOutcome<double> out = simulate(sc, controller, sink, 10);
        const long long during = g_allocations - before;

        char what[160];
        std::snprintf(what, sizeof(what), "simulate %s/%s/%s, %lld samples, status %s", to_string(kind), to_string(plant),
                      to_string(act), out.samples, out.status == SimStatus::ok ? "ok" : "diverged");
        // The allocation count is what is checked here; a run that diverges still exercised the
        // loop up to its stop (the status is printed for the reader).
        check(during == 0 && out.samples > 1000 && logged > 0, what, during);

        // One control update on its own.
        ControlOutput<double> cmd;
        const ReferenceSample<double> ref = sc.reference.evaluate(0.3);
        const long long b2 = g_allocations;
        controller.update(Vec12<double>::Zero(), ref, 0.0, 1e-4, cmd);
        check(g_allocations - b2 == 0, "Controller::update", g_allocations - b2);
      }
    }
  }
  // The sampled reference allocates when built (set-up), never when evaluated.
  SampledTrajectory<double> samples;
  const Check built = samples.build({0, 1, 2, 3}, {0, 1, 0, -1}, {0, 0, 1, 1}, {0, 1, 2, 3}, {});
  Reference<double> ref;
  ref.kind = ReferenceKind::sampled;
  ref.samples = &samples;
  const long long b3 = g_allocations;
  double sum = 0;
  for (int i = 0; i < 1000; ++i) sum += ref.evaluate(0.003 * i).position[0];
  check(built.ok && g_allocations - b3 == 0 && sum == sum, "sampled Reference::evaluate", g_allocations - b3);

  std::printf("%d passed, %d failed\n", passed, failed);
  return failed == 0 ? 0 : 1;
}
