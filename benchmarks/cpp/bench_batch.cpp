// Cost per vehicle-step of the batch engine (quadsmc/batch.hpp) for each controller kind: one
// pack of paper-scenario runs (10 s, each lane its own noise seed), built for one instruction
// set (benchmarks/cpp/CMakeLists.txt). Run: bench_batch_avx512 --benchmark_format=json
#include <benchmark/benchmark.h>
#include <quadsmc/batch.hpp>
#include <quadsmc/defaults.hpp>

#include <vector>

namespace {

using namespace quadsmc;
using Pack = simd::Pack<QUADSMC_BENCH_WIDTH>;

void pack_of_runs(benchmark::State& state) {
  const auto kind = static_cast<LawKind>(state.range(0));
  constexpr int n = lanes::width<Pack>;
  std::vector<Scenario<double>> scenarios(n);
  std::vector<Controller<double>> controllers;
  std::vector<const Scenario<double>*> s;
  std::vector<const Controller<double>*> c;
  for (int i = 0; i < n; ++i) {
    scenarios[i].disturbance.seed = static_cast<std::uint64_t>(i);
    controllers.emplace_back(default_controller_config<double>(kind), QuadParams<double>{});
  }
  for (int i = 0; i < n; ++i) s.push_back(&scenarios[i]), c.push_back(&controllers[i]);
  std::vector<SimOutcome<double>> out(n);
  for (auto _ : state) {
    run_packed<Pack>(s.data(), c.data(), n, out.data());
    benchmark::DoNotOptimize(out.data());
  }
  const double vehicle_steps = double(n) * double(scenarios[0].steps() + 1);
  // time per vehicle-step, in the benchmark's time unit (ns) via an inverted rate counter
  state.counters["per_vehicle_step"] = benchmark::Counter(vehicle_steps, benchmark::Counter::kIsIterationInvariantRate |
                                                                             benchmark::Counter::kInvert);
  state.SetLabel(std::string(to_string(kind)) + " x" + std::to_string(n));
}

}  // namespace

BENCHMARK(pack_of_runs)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
