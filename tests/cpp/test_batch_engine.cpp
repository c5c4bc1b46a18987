// The batch engine (quadsmc/batch.hpp) at one pack width, built for that width's instruction set
// (tests/cpp/CMakeLists.txt builds it for 2, 4 and 8 lanes), against the scalar engine lane by
// lane, on the cases that exercise its bookkeeping: every law kind, both plants, lagged rotors,
// a lane that diverges, a lane that stops early and a pack that is not full. The sanitizer
// build (.ci/sanitizers.sh) runs the same program under ASan and UBSan.
//
// Expected, from docs/design.md#batch-agreement: status, reason, stop time and sample count equal; settling
// times equal; tracking metrics (RMSE, IAE, ITAE, disturbance error) within 1e-9 relative.
#include <quadsmc/batch.hpp>
#include <quadsmc/defaults.hpp>

#include <cmath>
#include <cstdio>
#include <vector>

#ifndef QUADSMC_TEST_WIDTH
#error "QUADSMC_TEST_WIDTH (2, 4 or 8) must be defined"
#endif

using namespace quadsmc;
using Pack = simd::Pack<QUADSMC_TEST_WIDTH>;

namespace {
int passed = 0, failed = 0;
double worst = 0;

double rel(double a, double b) {
  if (a == b || (std::isnan(a) && std::isnan(b))) return 0.0;
  return std::fabs(a - b) / std::fmax(std::fabs(b), 1e-12);
}

void compare(const char* what, int lane, const SimOutcome<double>& batch, const SimOutcome<double>& scalar) {
  bool ok = batch.status == scalar.status && batch.reason == scalar.reason && batch.stop_time == scalar.stop_time &&
            batch.samples == scalar.samples;
  double w = 0;
  for (int i = 0; i < 4; ++i) {
    const Metrics<double>& a = batch.metrics;
    const Metrics<double>& b = scalar.metrics;
    ok = ok && (a.settling_time[i] == b.settling_time[i] || (std::isnan(a.settling_time[i]) && std::isnan(b.settling_time[i])));
    for (double r : {rel(a.rmse[i], b.rmse[i]), rel(a.iae[i], b.iae[i]), rel(a.itae[i], b.itae[i]),
                     rel(a.max_disturbance_error[i], b.max_disturbance_error[i])})
      w = std::fmax(w, r);
  }
  worst = std::fmax(worst, w);
  if (ok && w <= 1e-9) {
    ++passed;
  } else {
    ++failed;
    std::printf("FAIL %s lane %d: status %d/%d reason %d/%d stop %.6g/%.6g samples %lld/%lld, metrics %.3g relative\n", what, lane,
                int(batch.status), int(scalar.status), int(batch.reason), int(scalar.reason), batch.stop_time, scalar.stop_time,
                batch.samples, scalar.samples, w);
  }
}

/// Runs `scenarios` with `controllers` as packs and one by one, compares every run and returns
/// the scalar engine's outcomes.
std::vector<SimOutcome<double>> check_group(const char* what, const std::vector<Scenario<double>>& scenarios, const std::vector<Controller<double>>& controllers) {
  std::vector<const Scenario<double>*> s;
  std::vector<const Controller<double>*> c;
  for (std::size_t i = 0; i < scenarios.size(); ++i) s.push_back(&scenarios[i]), c.push_back(&controllers[i]);
  std::vector<SimOutcome<double>> batch(scenarios.size());
  run_packed<Pack>(s.data(), c.data(), s.size(), batch.data());
  std::vector<SimOutcome<double>> scalar;
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    Controller<double> ctl = controllers[i];
    scalar.push_back(simulate(scenarios[i], ctl, NoLog{}));
    compare(what, int(i), batch[i], scalar.back());
  }
  return scalar;
}

void expect(bool ok, const char* what, const char* case_) {
  if (ok) ++passed;
  else ++failed, std::printf("FAIL %s: the case '%s' did not happen\n", what, case_);
}

Scenario<double> short_paper(double duration, std::uint64_t seed) {
  Scenario<double> sc;
  sc.duration = duration;
  sc.disturbance.t_on = 0.4 * duration;  // the wind starts inside the run
  sc.disturbance.seed = seed;
  return sc;
}
}  // namespace

int main() {
  const int width = QUADSMC_TEST_WIDTH;
  for (LawKind kind : {LawKind::gftsmc, LawKind::ntsmc, LawKind::smc, LawKind::pid}) {
    for (PlantModel plant : {PlantModel::paper, PlantModel::rigid_body}) {
      std::vector<Scenario<double>> scs;
      std::vector<Controller<double>> ctls;
      // width + 1 runs (at least 5): full packs and one with a single lane; the last diverges
      const int n = width + 1 < 5 ? 5 : width + 1;
      for (int i = 0; i < n; ++i) {
        Scenario<double> sc = short_paper(1.0, std::uint64_t(i));
        sc.plant = plant;
        if (i == 1) sc.duration = 0.37;                  // stops early
        if (i == 2) sc.bounds.max_position = 0.15;       // leaves the bounds on the spiral
        if (i == 3) sc.vehicle.mass = 0.7;                // its own vehicle
        scs.push_back(sc);
        ControllerConfig<double> cfg = default_controller_config<double>(kind);
        if (i == n - 1) {                                 // diverges: a violently high attitude gain
          if (kind == LawKind::smc) cfg.attitude.smc.k = Vec3<double>::Constant(1e6), cfg.attitude.smc.c = Vec3<double>::Constant(1e6);
          if (kind == LawKind::pid) cfg.attitude.pid.kp = Vec3<double>::Constant(1e6);
          if (kind == LawKind::gftsmc) cfg.attitude.gftsmc.k1 = Vec3<double>::Constant(1e6);
          if (kind == LawKind::ntsmc) cfg.attitude.ntsmc.k = Vec3<double>::Constant(1e6);
        }
        ctls.emplace_back(cfg, QuadParams<double>{});
      }
      char what[64];
      std::snprintf(what, sizeof(what), "%s/%s", to_string(kind), to_string(plant));
      const std::vector<SimOutcome<double>> r = check_group(what, scs, ctls);
      // the cases the lanes were set up for really happen (in the scalar engine)
      expect(r[0].status == SimStatus::ok && r[0].samples == scs[0].steps() + 1, what, "a full run");
      expect(r[1].status == SimStatus::ok && r[1].samples == scs[1].steps() + 1 && r[1].samples < r[0].samples, what, "an early end");
      expect(r[2].status == SimStatus::diverged && r[2].reason == DivergenceReason::position, what, "leaving the bounds");
      expect(r.back().status == SimStatus::diverged, what, "divergence");
    }
  }
  // Rotors with a first-order lag and clipping, every kind in its own pack.
  for (LawKind kind : {LawKind::gftsmc, LawKind::pid}) {
    std::vector<Scenario<double>> scs;
    std::vector<Controller<double>> ctls;
    for (int i = 0; i < width; ++i) {
      Scenario<double> sc = short_paper(1.0, std::uint64_t(10 + i));
      sc.actuators.model = ActuatorModel::rotors;
      sc.actuators.motor_time_constant = 0.02 + 0.005 * i;
      sc.actuators.omega_max = 280.0;  // clips on the climb
      scs.push_back(sc);
      ctls.emplace_back(default_controller_config<double>(kind), QuadParams<double>{});
    }
    check_group(kind == LawKind::gftsmc ? "gftsmc/lagged rotors" : "pid/lagged rotors", scs, ctls);
  }
  std::printf("batch engine, %d lanes: worst tracking metric %.3g relative; %d passed, %d failed\n", width, worst, passed, failed);
  return failed ? 1 : 0;
}
