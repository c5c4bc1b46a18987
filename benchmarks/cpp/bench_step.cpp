// Cost of one closed-loop step (control update + RK4 plant step) per controller, plant and
// scalar type, and of the control laws alone. Run: bench_step --benchmark_format=json
#include <benchmark/benchmark.h>
#include <quadsmc/quadsmc.hpp>

namespace {

using namespace quadsmc;

template <class T> void closed_loop_step(benchmark::State& state) {
  const auto kind = static_cast<LawKind>(state.range(0));
  Scenario<T> sc;
  sc.plant = state.range(1) == 0 ? PlantModel::paper : PlantModel::rigid_body;
  sc.duration = T(1e6);  // never reached: the benchmark decides how many steps
  ClosedLoop<T> loop(sc, Controller<T>(default_controller_config<T>(kind), sc.vehicle));
  loop.sample();
  for (auto _ : state) {
    // one step: integrate, then the next sample's control update (what simulate() does per step)
    if (!loop.advance() || !loop.sample()) {
      state.PauseTiming();
      loop.reset();
      loop.sample();
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(loop.state().data());
  }
  state.SetLabel(std::string(to_string(kind)) + "/" + to_string(sc.plant));
}

template <class T> void law_alone(benchmark::State& state) {
  const auto kind = static_cast<LawKind>(state.range(0));
  const ChannelLaw<T> law = default_position_law<T>(kind);
  const typename ChannelLaw<T>::Constants constants = law.constants();  // made once, as a Controller does
  Vec3<T> e(T(0.02), T(-0.3), T(0.004)), de(T(0.1), T(-0.05), T(0.2)), v, s;
  LawState<T> law_state;
  for (auto _ : state) {
    law.evaluate(e, de, T(1e-4), constants, law_state, v, s);
    benchmark::DoNotOptimize(v.data());
    benchmark::DoNotOptimize(s.data());
    e[0] += T(1e-9);  // keep the inputs changing
  }
  state.SetLabel(to_string(kind));
}

void args(benchmark::internal::Benchmark* b) {
  for (int k = 0; k < 4; ++k)
    for (int p = 0; p < 2; ++p) b->Args({k, p});
}

}  // namespace

BENCHMARK(closed_loop_step<double>)->Apply(args);
BENCHMARK(closed_loop_step<float>)->Apply(args);
BENCHMARK(law_alone<double>)->DenseRange(0, 3);
BENCHMARK(law_alone<float>)->DenseRange(0, 3);
BENCHMARK_MAIN();
